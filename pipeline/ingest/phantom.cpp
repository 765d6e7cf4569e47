#include "ingest/phantom.hpp"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "errors.hpp"
#include "formats/staged_output.hpp"
#include "geometry/angles.hpp"
#include "geometry/frames.hpp"
#include "ingest/image_io.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;

namespace {

// Body and lung shapes, RAS mm.
constexpr double kBodyA = 125.0, kBodyB = 95.0, kBodyY = -10.0;
struct Ellipsoid {
  Eigen::Vector3d centre;
  Eigen::Vector3d semi;
  double rho(const Eigen::Vector3d& p) const { return (p - centre).cwiseQuotient(semi).norm(); }
};
const Ellipsoid kLungs[2] = {{{60.0, -10.0, -5.0}, {45.0, 65.0, 90.0}},
                             {{-60.0, -10.0, -5.0}, {45.0, 65.0, 90.0}}};

int lungOf(const Eigen::Vector3d& p) {
  for (int l = 0; l < 2; ++l) {
    if (kLungs[l].rho(p) <= 1.0)
      return l;
  }
  return -1;
}

// The fissures of a lung: the oblique plane dz + 0.9 dy = 0 about the lung's centre
// (the lower lobe below and behind it), and on the right the horizontal plane 15 mm
// above the centre in front of it (the middle lobe below). Signed distances, mm.
constexpr double kObliqueSlope = 0.9;
constexpr double kHorizontalRiseMm = 15.0;
constexpr double kLobeSeamMm = 0.8;

double obliqueDistance(const Eigen::Vector3d& p, int lung) {
  const Eigen::Vector3d d = p - kLungs[lung].centre;
  return (d.z() + kObliqueSlope * d.y()) / std::hypot(1.0, kObliqueSlope);
}

double horizontalDistance(const Eigen::Vector3d& p, int lung) {
  return p.z() - kLungs[lung].centre.z() - kHorizontalRiseMm;
}

// Lobe 1..5 (kPhantomLobes); lung 0 is the right lung (RAS +x).
int lobeOf(const Eigen::Vector3d& p, int lung) {
  if (obliqueDistance(p, lung) < 0.0)
    return lung == 0 ? 3 : 5;
  if (lung == 1)
    return 4;
  return horizontalDistance(p, lung) < 0.0 ? 2 : 1;
}

// Within the seam a lobe mask leaves out about its fissures.
bool inLobeSeam(const Eigen::Vector3d& p, int lung) {
  const double oblique = obliqueDistance(p, lung);
  if (std::abs(oblique) < kLobeSeamMm)
    return true;
  return lung == 0 && oblique > 0.0 && std::abs(horizontalDistance(p, lung)) < kLobeSeamMm;
}

double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Distance between segments [p1, q1] and [p2, q2] (closest points, clamped).
double segmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                       const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= 1e-12 && e <= 1e-12)
    return r.norm();
  if (a <= 1e-12) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-12) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 1e-12 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

double airwayWall(double radius) {
  return std::max(1.0, 0.2 * radius);
}

class TreeGrower {
 public:
  explicit TreeGrower(std::mt19937_64& rng) : rng_(rng) {}

  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }

  // Airways: two children per branch, turned 30-60 degrees from the parent on
  // opposite sides of a plane that turns about 90 degrees each generation. A child
  // that would leave its lung or touch another branch is retried with a random
  // plane and, later, a shorter length, and dropped after 12 tries.
  void growAirway(std::vector<PhantomBranch>& out, const Eigen::Vector3d& start,
                  const Eigen::Vector3d& dir, double length, double radius, int generation,
                  int max_generation, int lung, const Eigen::Vector3d& plane_normal) {
    const Eigen::Vector3d end = start + length * dir;
    const std::size_t self = out.size();
    out.push_back({start, end, radius, generation});
    if (generation >= max_generation)
      return;
    const Eigen::Vector3d next_plane =
        Eigen::AngleAxisd(0.5 * kPi + uniform(-0.3, 0.3), dir) * plane_normal;
    for (int side = 0; side < 2; ++side) {
      const double sign = side == 0 ? 1.0 : -1.0;
      for (int attempt = 0; attempt < 12; ++attempt) {
        const Eigen::Vector3d plane =
            attempt == 0 ? plane_normal
                         : Eigen::AngleAxisd(uniform(0.0, 2.0 * kPi), dir) * plane_normal;
        const double angle = sign * uniform(30.0, 60.0) * kPi / 180.0;
        const Eigen::Vector3d child = (Eigen::AngleAxisd(angle, plane) * dir).normalized();
        const double child_length = length * uniform(0.75, 0.9) * (attempt >= 6 ? 0.7 : 1.0);
        const double child_radius = 0.8 * radius;
        const Eigen::Vector3d child_end = end + child_length * child;
        if (kLungs[lung].rho(child_end) > 0.88 || child_length < 2.5 * child_radius)
          continue;
        bool clear = true;
        for (std::size_t b = 0; b < out.size() && clear; ++b) {
          if (b == self || out[b].start == end)
            continue;  // the parent, the sibling
          const double needed = child_radius + airwayWall(child_radius) + out[b].radius_mm +
                                airwayWall(out[b].radius_mm) + 1.0;
          if (segmentDistance(end + 0.5 * child_radius * child, child_end, out[b].start,
                              out[b].end) < needed) {
            clear = false;
          }
        }
        if (!clear)
          continue;
        growAirway(out, end, child, child_length, child_radius, generation + 1, max_generation,
                   lung, next_plane);
        break;
      }
    }
  }

  // Vessels: like airways, but every segment must keep clear of every airway (lumen
  // + wall + 2 mm) and stay in its lung; a few random tries per child.
  void growVessel(std::vector<PhantomBranch>& out, const std::vector<PhantomBranch>& airways,
                  const Eigen::Vector3d& start, const Eigen::Vector3d& dir, double length,
                  double radius, int generation, int max_generation, int lung) {
    Eigen::Vector3d end = start + length * dir;
    if (!clearOfAirways(airways, start, end, radius))
      return;
    if (generation >= 1 && kLungs[lung].rho(end) > 0.9)
      return;
    out.push_back({start, end, radius, generation});
    if (generation >= max_generation)
      return;
    for (int side = 0; side < 2; ++side) {
      for (int attempt = 0; attempt < 8; ++attempt) {
        const Eigen::Vector3d axis =
            Eigen::AngleAxisd(uniform(0.0, 2.0 * kPi), dir) * anyPerpendicular(dir);
        const Eigen::Vector3d child =
            (Eigen::AngleAxisd(uniform(25.0, 55.0) * kPi / 180.0, axis) * dir).normalized();
        const double child_length = length * uniform(0.75, 0.95);
        const std::size_t before = out.size();
        const Eigen::Vector3d child_end = end + child_length * child;
        if (!clearOfAirways(airways, end, child_end, 0.8 * radius) ||
            kLungs[lung].rho(child_end) > 0.9)
          continue;
        growVessel(out, airways, end, child, child_length, 0.8 * radius, generation + 1,
                   max_generation, lung);
        if (out.size() > before)
          break;
      }
    }
  }

 private:
  static bool clearOfAirways(const std::vector<PhantomBranch>& airways, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, double radius) {
    for (const auto& w : airways) {
      const double needed = radius + w.radius_mm + airwayWall(w.radius_mm) + 2.0;
      if (segmentDistance(a, b, w.start, w.end) < needed)
        return false;
    }
    return true;
  }

  std::mt19937_64& rng_;
};

// Calls f(i, j, k, distance) for every voxel whose centre is within `reach` of the
// segment [a, b].
template <typename F>
void forVoxelsNearSegment(const GridGeometry& g, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          double reach, F&& f) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (int corner = 0; corner < 8; ++corner) {
    for (const Eigen::Vector3d& p : {a, b}) {
      const Eigen::Vector3d q =
          p + reach * Eigen::Vector3d((corner & 1) ? 1 : -1, (corner & 2) ? 1 : -1,
                                      (corner & 4) ? 1 : -1);
      const Eigen::Vector3d ijk = g.indexFromRas(q);
      lo = lo.cwiseMin(ijk);
      hi = hi.cwiseMax(ijk);
    }
  }
  const int i0 = std::max(0, static_cast<int>(std::floor(lo.x()))),
            i1 = std::min(g.size.x() - 1, static_cast<int>(std::ceil(hi.x())));
  const int j0 = std::max(0, static_cast<int>(std::floor(lo.y()))),
            j1 = std::min(g.size.y() - 1, static_cast<int>(std::ceil(hi.y())));
  const int k0 = std::max(0, static_cast<int>(std::floor(lo.z()))),
            k1 = std::min(g.size.z() - 1, static_cast<int>(std::ceil(hi.z())));
  for (int k = k0; k <= k1; ++k) {
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const double d = pointSegmentDistance(g.rasFromIndex(Eigen::Vector3d(i, j, k)), a, b);
        if (d <= reach)
          f(i, j, k, d);
      }
    }
  }
}

GridGeometry phantomGrid(PhantomSize size) {
  // Field of view: x [-130, 130], y [-110, 90], z [-120, 100] mm (RAS).
  const double spacing = size == PhantomSize::Small ? 1.6 : 0.7;
  GridGeometry g;
  g.spacing = Eigen::Vector3d::Constant(spacing);
  g.size = Eigen::Vector3i(static_cast<int>(std::lround(260.0 / spacing)) + 1,
                           static_cast<int>(std::lround(200.0 / spacing)) + 1,
                           static_cast<int>(std::lround(220.0 / spacing)) + 1);
  g.origin = Eigen::Vector3d(-130.0, -110.0, -120.0);
  g.direction = Eigen::Matrix3d::Identity();
  return g;
}

}  // namespace

const char* phantomSizeName(PhantomSize size) {
  return size == PhantomSize::Small ? "small" : "full";
}

PhantomSize parsePhantomSize(const std::string& text) {
  if (text == "small")
    return PhantomSize::Small;
  if (text == "full")
    return PhantomSize::Full;
  throw InputError("--size: must be small or full (got '" + text + "')");
}

Phantom generatePhantom(const PhantomOptions& options) {
  Phantom ph;
  ph.seed = options.seed;
  ph.size = options.size;
  const GridGeometry g = phantomGrid(options.size);
  std::mt19937_64 rng(options.seed);
  TreeGrower grower(rng);

  // --- airway tree: trachea (generation 0) down to the carina, main bronchi into
  // each lung, then bifurcations to generation 6.
  const int max_generation = 6;
  const Eigen::Vector3d carina(0.0, 0.0, 45.0);
  ph.airway_branches.push_back({Eigen::Vector3d(0.0, 0.0, 100.0), carina, 8.0, 0});
  for (int lung = 0; lung < 2; ++lung) {
    const double side = lung == 0 ? 1.0 : -1.0;
    const double angle = grower.uniform(45.0, 55.0) * kPi / 180.0;
    const Eigen::Vector3d dir(side * std::sin(angle), grower.uniform(-0.1, 0.1), -std::cos(angle));
    grower.growAirway(ph.airway_branches, carina, dir.normalized(), 40.0, 6.4, 1, max_generation,
                      lung, Eigen::Vector3d::UnitY());
  }

  // --- vessel trees: from two hilum points per lung, posterior and anterior.
  for (int lung = 0; lung < 2; ++lung) {
    const double side = lung == 0 ? 1.0 : -1.0;
    for (const double y : {-32.0, 26.0}) {
      const Eigen::Vector3d root(side * 22.0, y, 15.0 + grower.uniform(-5.0, 5.0));
      for (int attempt = 0; attempt < 12; ++attempt) {
        const Eigen::Vector3d towards =
            kLungs[lung].centre + Eigen::Vector3d(grower.uniform(-15, 15),
                                                  0.6 * (y - kLungs[lung].centre.y()),
                                                  grower.uniform(-40, 40));
        const Eigen::Vector3d dir = (towards - root).normalized();
        const std::size_t before = ph.vessel_branches.size();
        grower.growVessel(ph.vessel_branches, ph.airway_branches, root, dir, 30.0, 5.0, 0, 6, lung);
        if (ph.vessel_branches.size() > before)
          break;
      }
    }
  }

  // --- nodules: in the parenchyma, 20-60 mm from an airway wall inside the lung,
  // >= 3 mm from any vessel, apart from each other.
  const int nodule_count = 2 + static_cast<int>(rng() % 2);
  for (int attempt = 0; attempt < 200000 && static_cast<int>(ph.nodule_list.size()) < nodule_count;
       ++attempt) {
    const int lung = static_cast<int>(rng() % 2);
    const double r = grower.uniform(4.0, 7.0);
    const Eigen::Vector3d p =
        kLungs[lung].centre +
        kLungs[lung].semi.cwiseProduct(
            Eigen::Vector3d(grower.uniform(-1, 1), grower.uniform(-1, 1), grower.uniform(-1, 1)));
    if (kLungs[lung].rho(p) > 1.0 - (r + 8.0) / 45.0)
      continue;
    double wall = 1e300;
    for (const auto& w : ph.airway_branches) {
      if (w.generation == 0)
        continue;
      wall = std::min(wall, pointSegmentDistance(p, w.start, w.end) - w.radius_mm);
    }
    if (wall < 20.0 + r || wall > 60.0)
      continue;
    double vessel = 1e300;
    for (const auto& v : ph.vessel_branches) {
      vessel = std::min(vessel, pointSegmentDistance(p, v.start, v.end) - v.radius_mm - r);
    }
    if (vessel < 3.0)
      continue;
    bool apart = true;
    for (const auto& other : ph.nodule_list) {
      if ((other.centre - p).norm() < other.radius_mm + r + 15.0)
        apart = false;
    }
    if (!apart)
      continue;
    ph.nodule_list.push_back({p, r, wall, vessel});
  }

  // --- rasterise: body, ribs, lungs with noise, vessels, airway walls, lumens, nodules.
  ph.ct = ScalarVolume(g, -1000.0f);
  ph.airways = LabelVolume(g, 0);
  ph.vessels = LabelVolume(g, 0);
  ph.lung = LabelVolume(g, 0);
  ph.nodules = LabelVolume(g, 0);
  std::mt19937_64 noise_rng(options.seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d p = g.rasFromIndex(Eigen::Vector3d(i, j, k));
        const double body = std::hypot(p.x() / kBodyA, (p.y() - kBodyY) / kBodyB);
        if (body > 1.0)
          continue;
        float hu = 40.0f + 10.0f * noise(noise_rng);
        // Ribs: rings every 25 mm in z, 3 mm inside the body wall, open in front.
        const double ring = std::hypot(p.x() / (kBodyA - 7.0), (p.y() - kBodyY) / (kBodyB - 7.0));
        const double zr = std::fmod(p.z() + 1000.0, 25.0) - 12.5;
        if (std::abs(ring - 1.0) * 100.0 < 3.0 && std::abs(zr) < 4.0 && p.y() < 50.0)
          hu = 700.0f;
        if (lungOf(p) >= 0) {
          hu = -850.0f + 25.0f * noise(noise_rng);
          ph.lung.at(i, j, k) = 1;
        }
        ph.ct.at(i, j, k) = hu;
      }
    }
  }
  for (const auto& v : ph.vessel_branches) {
    forVoxelsNearSegment(g, v.start, v.end, v.radius_mm, [&](int i, int j, int k, double) {
      ph.vessels.at(i, j, k) = 1;
      ph.ct.at(i, j, k) = 200.0f;
    });
  }
  for (const auto& w : ph.airway_branches) {
    forVoxelsNearSegment(g, w.start, w.end, w.radius_mm + airwayWall(w.radius_mm),
                         [&](int i, int j, int k, double) { ph.ct.at(i, j, k) = 40.0f; });
  }
  for (const auto& w : ph.airway_branches) {
    forVoxelsNearSegment(g, w.start, w.end, w.radius_mm, [&](int i, int j, int k, double) {
      ph.airways.at(i, j, k) = 1;
      ph.ct.at(i, j, k) = -1000.0f;
    });
  }
  for (const auto& n : ph.nodule_list) {
    forVoxelsNearSegment(g, n.centre, n.centre, n.radius_mm, [&](int i, int j, int k, double) {
      ph.nodules.at(i, j, k) = 1;
      ph.ct.at(i, j, k) = 30.0f;
    });
  }
  // The lobe masks: the lung less the seams, the airway lumen and wall, the vessels.
  LabelVolume airway_walls(g, 0);
  for (const auto& w : ph.airway_branches) {
    forVoxelsNearSegment(g, w.start, w.end, w.radius_mm + airwayWall(w.radius_mm),
                         [&](int i, int j, int k, double) { airway_walls.at(i, j, k) = 1; });
  }
  ph.lobes = LabelVolume(g, 0);
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) {
        if (ph.lung.at(i, j, k) == 0 || airway_walls.at(i, j, k) != 0 ||
            ph.vessels.at(i, j, k) != 0)
          continue;
        const Eigen::Vector3d p = g.rasFromIndex(Eigen::Vector3d(i, j, k));
        const int lung = lungOf(p);
        if (lung >= 0 && !inLobeSeam(p, lung))
          ph.lobes.at(i, j, k) = static_cast<std::uint8_t>(lobeOf(p, lung));
      }
  return ph;
}

int phantomLobeOf(const Eigen::Vector3d& ras) {
  const int lung = lungOf(ras);
  return lung < 0 ? 0 : lobeOf(ras, lung);
}

namespace {

nlohmann::json branchJson(const std::vector<PhantomBranch>& branches) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& b : branches) {
    out.push_back({{"start", {b.start.x(), b.start.y(), b.start.z()}},
                   {"end", {b.end.x(), b.end.y(), b.end.z()}},
                   {"radius_mm", b.radius_mm},
                   {"generation", b.generation}});
  }
  return out;
}

void writeText(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  finishWriting(out, file);
}

}  // namespace

void writePhantom(const Phantom& ph, const fs::path& folder, const PhantomOptions& options) {
  std::error_code ec;
  const fs::path target = fs::absolute(folder).lexically_normal();
  if (fs::exists(target, ec)) {
    if (!fs::is_directory(target, ec))
      throw InputError(target.string() + ": exists and is not a folder");
    if (!fs::is_empty(target, ec) && !fs::exists(target / "phantom.json", ec)) {
      throw InputError(target.string() +
                       ": exists and is not a phantom folder (no phantom.json); not replacing it");
    }
  }
  const fs::path parent = target.parent_path();
  fs::create_directories(parent, ec);
  if (ec)
    throw InputError(parent.string() + ": cannot create the folder: " + ec.message());
  const fs::path partial =
      parent / ("." + target.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(partial, ec);
  try {
    fs::create_directories(partial);
    writeScalarVolume(ph.ct, partial / "ct.nii.gz", ScalarPixel::Int16);
    if (options.write_nrrd)
      writeScalarVolume(ph.ct, partial / "ct.nrrd", ScalarPixel::Int16);
    if (options.write_dicom)
      writeDicomSeries(ph.ct, partial / "dicom");
    writeLabelVolume(ph.airways, partial / "airways.nii.gz");
    writeLabelVolume(ph.vessels, partial / "vessels.nii.gz");
    writeLabelVolume(ph.lung, partial / "lung.nii.gz");
    writeLabelVolume(ph.nodules, partial / "nodules.nii.gz");
    fs::create_directories(partial / "lobes");
    std::string lobe_list;
    for (int lobe = 1; lobe <= 5; ++lobe) {
      LabelVolume mask(ph.lobes.grid, 0);
      for (std::size_t i = 0; i < mask.data.size(); ++i)
        mask.data[i] = ph.lobes.data[i] == lobe ? 1 : 0;
      const std::string file = std::string("lobes/") + kPhantomLobes[lobe - 1] + ".nii.gz";
      writeLabelVolume(mask, partial / file);
      lobe_list += "    - " + file + "\n";
    }

    nlohmann::json meta;
    meta["generator"] = "bullseye phantom";
    meta["seed"] = ph.seed;
    meta["size"] = phantomSizeName(ph.size);
    meta["frame"] = "RAS mm; direction identity in RAS (LPS diag(-1,-1,1) in the files)";
    meta["grid"] = ph.ct.grid.describe();
    meta["airway_branches"] = branchJson(ph.airway_branches);
    meta["vessel_branches"] = branchJson(ph.vessel_branches);
    nlohmann::json nodules = nlohmann::json::array();
    for (std::size_t i = 0; i < ph.nodule_list.size(); ++i) {
      const auto& n = ph.nodule_list[i];
      nodules.push_back({{"name", "nodule-" + std::to_string(i + 1)},
                         {"centre_ras", {n.centre.x(), n.centre.y(), n.centre.z()}},
                         {"radius_mm", n.radius_mm},
                         {"airway_wall_distance_mm", n.airway_wall_distance_mm},
                         {"vessel_distance_mm", n.vessel_distance_mm}});
    }
    meta["nodules"] = nodules;
    meta["lobes"] = {
        {"names", std::vector<std::string>(std::begin(kPhantomLobes), std::end(kPhantomLobes))},
        {"files", "lobes/<name>.nii.gz"},
        {"fissures",
         "about each lung's centre: oblique dz + 0.9 dy = 0 (lower lobe below and behind), "
         "right lung also horizontal dz = 15 mm in front of it (middle lobe below); each "
         "mask leaves out 0.8 mm either side, the airway lumen and wall, and the vessels"}};
    writeText(partial / "phantom.json", meta.dump(2) + "\n");

    const std::string id =
        "phantom-" + std::string(phantomSizeName(ph.size)) + "-seed" + std::to_string(ph.seed);
    const auto caseText = [&](const std::string& suffix, const std::string& lung) {
      return "# Generated by `bullseye phantom --seed " + std::to_string(ph.seed) + " --size " +
             phantomSizeName(ph.size) +
             "`. Paths are relative to this file.\n"
             "case_id: " +
             id + suffix +
             "\n"
             "ct: ct.nii.gz\n"
             "segmentations:\n"
             "  airways: airways.nii.gz\n"
             "  vessels: vessels.nii.gz\n" +
             lung +
             "targets:\n"
             "  - from_label: nodules.nii.gz\n"
             "    name_prefix: nodule\n"
             "needle: {r_min_mm: 100, max_length_mm: 150, diameter_mm: 1.0}\n"
             "output: output" +
             suffix + "\n";
    };
    writeText(partial / "case.yaml", caseText("", "  lung: lung.nii.gz\n"));
    writeText(partial / "case-lobes.yaml",
              caseText("-lobes", "  # No lung map: the lung is built from the lobes.\n  lobes:\n" +
                                     lobe_list));
    if (fs::exists(target, ec))
      fs::remove_all(target);
    fs::rename(partial, target);
  } catch (...) {
    fs::remove_all(partial, ec);
    throw;
  }
}

}  // namespace bullseye::pipeline
