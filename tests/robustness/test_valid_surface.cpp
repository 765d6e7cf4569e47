#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "geometry/angles.hpp"
#include "geometry/mesh_refinement.hpp"
#include "geometry/random.hpp"
#include "robustness/funnel_growth.hpp"
#include "robustness/guarantee_check.hpp"
#include "robustness/heading_certificate.hpp"
#include "robustness/insertion_plane.hpp"
#include "robustness/landing_certificate.hpp"
#include "robustness/plan_evaluation.hpp"
#include "support/analytic_clearance.hpp"
#include "support/analytic_scenes.hpp"
#include "support/circle_check.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

using testing::SphereClearance;

constexpr double kLength = 40.0;  // d(40) = 100 - sqrt(100^2 - 40^2) = 8.348 mm
constexpr double kCell = 0.5;

using testing::environmentWith;
using testing::straightFrom;

// One triangle's worth of tolerance: the metric subtracts the enclosing radius, and
// the frontier is quantised to the cell size.
constexpr double kTriangleTolerance = 2.0 * kCell;

// A wall tilted 35 degrees across the straight plans of straightFrom (along z).
Environment wallTiltedAcrossThePlan() {
  const double tilt = degreesToRadians(35.0);
  const auto embed = [tilt](double u, double v) {
    return Eigen::Vector3d(u, v * std::cos(tilt), v * std::sin(tilt));
  };
  return environmentWith(testing::gridMesh(25.0, kCell, embed));
}

// The distance along a plan along z from a point to the nearest disc plane.
double fromDiscPlanes(const Funnel& funnel, const Eigen::Vector3d& p) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const FunnelSample& d : funnel.samples)
    nearest = std::min(nearest, std::abs(p.z() - d.centre.z()));
  return nearest;
}

// Witness starts at `count` points of the circle `radius` promises about U's p_1.
std::vector<WitnessSample> circleStarts(const Environment& env, const ValidInsertionSurface& u,
                                        double radius, int count) {
  const RadiusCircle circle =
      findRadiusCircle(*env.surface, u.start_triangle,
                       InsertionPlane{u.insertion_point, u.insertion_normal}, radius);
  std::vector<WitnessSample> starts;
  for (const CirclePoint& p : sampleRadiusCircle(circle, *env.surface, count, 3)) {
    WitnessSample start;
    start.point = p.point;
    start.triangle = p.triangle;
    starts.push_back(start);
  }
  return starts;
}

// Largest rho in direction psi of the surface chart before `inside` fails (bisection
// after a coarse march from the centre).
double boundaryAlong(double psi, const std::function<bool(double, double)>& inside, double limit) {
  double lo = 0.0;
  double hi = limit;
  for (double rho = 0.05; rho < limit; rho += 0.05) {
    if (!inside(rho * std::cos(psi), rho * std::sin(psi))) {
      hi = rho;
      break;
    }
    lo = rho;
  }
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (inside(mid * std::cos(psi), mid * std::sin(psi)) ? lo : hi) = mid;
  }
  return lo;
}

TEST(ValidSurface, FlatWallCrossedPerpendicularlyGivesTheFunnelRadius) {
  const Environment env = environmentWith(testing::flatWall(20.0, kCell));
  const Plan plan = straightFrom(Eigen::Vector3d::Zero(), kLength);
  const PlanEvaluation e = evaluatePlan(plan, env);
  const double expected = straightFunnelRadius(kLength, 100.0);
  EXPECT_NEAR(e.radius.radius_mm, expected, kTriangleTolerance);
  EXPECT_EQ(e.radius.limited_by, RadiusLimit::RejectedTriangle);
  EXPECT_LE(e.radius.radius_mm, expected);
  // U is about the disc of radius d(L).
  EXPECT_NEAR(e.surface.valid_area_mm2, kPi * expected * expected,
              0.15 * kPi * expected * expected);
  EXPECT_NEAR(e.surface.start_offset_mm, 0.0, 1e-9);
  EXPECT_TRUE(e.surface.insertion_normal.isApprox(Eigen::Vector3d::UnitZ()));
  // Bullseye distances: positive, largest near p_1.
  for (double d : e.surface.boundary_distance_mm)
    EXPECT_GE(d, 0.0);
  EXPECT_NEAR(e.surface.boundary_distance_mm.front(), expected, 0.5);
}

// R must not depend on the tessellation: the flat wall crossed perpendicularly by a
// straight plan of 50.25 mm has R = d(L) = 13.54 mm, whether the wall is a fine grid,
// two triangles of 100 mm, or a fan of 88 mm slivers like those quadric decimation
// leaves on flat walls, once the triangles are capped at 1 mm (subdivideLongEdges,
// as the environment builder does at twice the voxel size).
TEST(ValidSurface, FlatWallRadiusDoesNotDependOnTheTessellation) {
  constexpr double kLongPlan = 50.25;
  const double expected = straightFunnelRadius(kLongPlan, 100.0);
  ASSERT_NEAR(expected, 13.54, 0.005);
  TriangleMesh square;
  square.vertices = {{-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  TriangleMesh fan;
  fan.vertices.push_back(Eigen::Vector3d(0.3, -0.2, 0.0));
  const int spokes = 240;
  for (int i = 0; i < spokes; ++i) {
    const double a = 2.0 * kPi * (i + 0.37) / spokes;
    fan.vertices.emplace_back(88.0 * std::cos(a), 88.0 * std::sin(a), 0.0);
  }
  for (int i = 0; i < spokes; ++i)
    fan.triangles.push_back({0, 1 + i, 1 + (i + 1) % spokes});
  const std::vector<std::pair<std::string, TriangleMesh>> meshes = {
      {"fine grid (0.25 mm)", testing::flatWall(25.0, 0.25)},
      {"grid (1 mm)", testing::flatWall(25.0, 1.0)},
      {"two triangles", subdivideLongEdges(square, 1.0)},
      {"slivers", subdivideLongEdges(fan, 1.0)}};
  std::vector<double> radii;
  for (const auto& [name, mesh] : meshes) {
    const Environment env = environmentWith(mesh);
    const PlanEvaluation e =
        evaluatePlan(straightFrom(Eigen::Vector3d(0.0, 0.0, 0.0), kLongPlan), env);
    std::printf("  %s: %zu triangles, R %.3f mm (d(L) %.3f)\n", name.c_str(), mesh.triangleCount(),
                e.radius.radius_mm, expected);
    EXPECT_GE(e.radius.radius_mm, expected - 0.5) << name;
    EXPECT_LE(e.radius.radius_mm, expected + 0.1) << name;
    radii.push_back(e.radius.radius_mm);
  }
  const auto [lo, hi] = std::minmax_element(radii.begin(), radii.end());
  EXPECT_LE(*hi - *lo, 0.3);
  // The raw slivers too: one sliver holds p_1 and reaches far outside the funnel,
  // so it fails whole, and the closed search goes on through its valid pieces.
  const PlanEvaluation raw =
      evaluatePlan(straightFrom(Eigen::Vector3d::Zero(), kLongPlan), environmentWith(fan));
  EXPECT_GE(raw.radius.radius_mm, expected - 0.5);
  EXPECT_LE(raw.radius.radius_mm, expected + 0.1);
  EXPECT_FALSE(raw.surface.partial_triangles.empty());
}

TEST(ValidSurface, TiltedWallMatchesTheAnalyticBoundary) {
  const double tilt = degreesToRadians(35.0);
  const auto embed = [tilt](double u, double v) {
    return Eigen::Vector3d(u, v * std::cos(tilt), v * std::sin(tilt));
  };
  const Environment env = environmentWith(testing::gridMesh(25.0, kCell, embed));
  const PlanEvaluation e = evaluatePlan(straightFrom(Eigen::Vector3d::Zero(), kLength), env);
  // A wall point is inside the funnel when its lateral offset is within d(s), s its
  // distance back from the target along the plan (the extension continues the law).
  const auto inside = [&](double u, double v) {
    const Eigen::Vector3d p = embed(u, v);
    const double s = kLength - p.z();
    return s <= kLength + 10.0 && std::hypot(p.x(), p.y()) <= straightFunnelRadius(s, 100.0);
  };
  double expected = 1e9;
  for (int k = 0; k < 360; ++k)
    expected = std::min(expected, boundaryAlong(2.0 * kPi * k / 360.0, inside, 25.0));
  EXPECT_NEAR(e.radius.radius_mm, expected, kTriangleTolerance);
  EXPECT_LT(expected, straightFunnelRadius(kLength, 100.0));  // the downstream side is tighter
}

TEST(ValidSurface, AirwayCylinderEnteredFromInside) {
  const double a = 15.0;
  const Environment env = environmentWith(testing::airwayCylinder(a, 20.0, kCell));
  const PlanEvaluation e = evaluatePlan(straightFrom(Eigen::Vector3d(0.0, 0.0, a), kLength), env);
  // Around the airway the wall drops back toward the lumen into the wider upstream
  // funnel; along the airway (x) the offset meets d(L) first.
  EXPECT_NEAR(e.radius.radius_mm, straightFunnelRadius(kLength, 100.0), kTriangleTolerance);
  // Every valid triangle faces the insertion direction.
  for (int t : e.surface.valid_triangles)
    EXPECT_GE(env.surface->normal(t).z(), 0.0);
}

// A disc of rings about the origin (radii `rings`, the first > 0) and `spokes`
// spokes, each ring quad split along the same diagonal, lifted by `height`. The outer
// edge of each quad belongs to one triangle only, so the wall beyond a ring is
// reached only through the ring's triangles that hold its outer edges.
TriangleMesh polarWall(const std::vector<double>& rings, int spokes,
                       const std::function<double(double, double)>& height) {
  TriangleMesh mesh;
  mesh.vertices.emplace_back(0.0, 0.0, height(0.0, 0.0));
  for (const double rho : rings)
    for (int k = 0; k < spokes; ++k) {
      const double a = 2.0 * kPi * k / spokes;
      const double x = rho * std::cos(a);
      const double y = rho * std::sin(a);
      mesh.vertices.emplace_back(x, y, height(x, y));
    }
  const auto at = [spokes](std::size_t ring, int k) {
    return 1 + static_cast<int>(ring) * spokes + (k % spokes);
  };
  for (int k = 0; k < spokes; ++k)
    mesh.triangles.push_back({0, at(0, k), at(0, k + 1)});
  for (std::size_t r = 0; r + 1 < rings.size(); ++r)
    for (int k = 0; k < spokes; ++k) {
      mesh.triangles.push_back({at(r, k), at(r + 1, k), at(r + 1, k + 1)});  // the outer edge
      mesh.triangles.push_back({at(r, k), at(r + 1, k + 1), at(r, k + 1)});
    }
  return mesh;
}

// One coarse ring on U's frontier: each of its outer triangles fails whole (its
// enclosing circle reaches past the funnel) but passes in pieces, and the rest of
// the wall lies beyond it. The search must go on through those pieces: R is the
// funnel radius (the flat wall's closed form), not the extent of the inner disc.
TEST(ValidSurface, CoarseFrontierRingIsSearchedThrough) {
  constexpr double kPlan = 19.0;
  const double expected = straightFunnelRadius(kPlan, 100.0);  // 1.822 mm
  std::vector<double> rings = {0.25, 0.5, 1.5};                // the coarse ring: 0.5 -> 1.5 mm
  for (double rho = 1.6; rho <= 4.0; rho += 0.1)
    rings.push_back(rho);
  const Environment env = environmentWith(polarWall(rings, 96, [](double, double) { return 0.0; }));
  const Plan plan = straightFrom(Eigen::Vector3d::Zero(), kPlan);
  const PlanEvaluation e = evaluatePlan(plan, env);
  EXPECT_FALSE(e.surface.partial_triangles.empty());
  EXPECT_EQ(e.radius.limited_by, RadiusLimit::RejectedTriangle);
  EXPECT_LE(e.radius.radius_mm, expected + 1e-9);
  EXPECT_NEAR(e.radius.radius_mm, expected, 0.3);
  EXPECT_GT(testing::expectCircleCertified(e, *env.surface, e.radius.radius_mm, 0.02), 1000);
}

// The same ring, with the wall beyond it rising into a ridge (slope 100) on the +x side
// (its points face across the needle: never valid). Only the ring's pieces lead
// there; R must stop at the ridge's foot (1.5 mm), wherever else the funnel reaches.
TEST(ValidSurface, InvalidWallBeyondACoarseRingBoundsR) {
  constexpr double kPlan = 19.0;
  std::vector<double> rings = {0.25, 0.5, 1.5};
  for (double rho = 1.6; rho <= 4.0; rho += 0.1)
    rings.push_back(rho);
  const auto ridge = [](double x, double y) {
    const double rho = std::hypot(x, y);
    return x > 0.0 && rho > 1.5 + 1e-9 ? 100.0 * (rho - 1.5) : 0.0;
  };
  const Environment env = environmentWith(polarWall(rings, 96, ridge));
  const PlanEvaluation e = evaluatePlan(straightFrom(Eigen::Vector3d::Zero(), kPlan), env);
  EXPECT_LE(e.radius.radius_mm, 1.55);  // the ridge leaves the funnel within 0.05 mm
  EXPECT_GT(e.radius.radius_mm, 1.0);
  testing::expectCircleCertified(e, *env.surface, e.radius.radius_mm, 0.02);
}

// A plan that passes through an obstacle certifies nothing.
TEST(ValidSurface, CollidingPlanCertifiesNothing) {
  const Plan plan = straightFrom(Eigen::Vector3d::Zero(), kLength);
  const Environment env =
      environmentWith(testing::flatWall(20.0, kCell), {{plan.poseAt(20.0).position, 1.0}});
  EvaluationOptions options;
  options.heading_errors_deg = {2.0};
  const PlanEvaluation e = evaluatePlan(plan, env, options);
  ASSERT_TRUE(e.funnel.plan_collides);
  EXPECT_EQ(e.radius.radius_mm, 0.0);
  EXPECT_EQ(e.radius.limited_by, RadiusLimit::PlanCollides);
  EXPECT_TRUE(e.surface.empty());
  EXPECT_EQ(e.surface.valid_area_mm2, 0.0);
  EXPECT_GE(e.surface.start_triangle, 0);  // where the plan meets the wall is still said
  ASSERT_EQ(e.heading.size(), 1u);
  EXPECT_EQ(e.heading[0].radius.radius_mm, 0.0);
  EXPECT_EQ(e.heading[0].radius.limited_by, RadiusLimit::PlanCollides);
}

// Every point of R's circle is certified on the analytic walls.
TEST(ValidSurface, EveryPointOfTheCircleIsCertifiedOnAnalyticWalls) {
  const double tilt = degreesToRadians(35.0);
  const auto embed = [tilt](double u, double v) {
    return Eigen::Vector3d(u, v * std::cos(tilt), v * std::sin(tilt));
  };
  const std::vector<std::pair<std::string, Environment>> cases = {
      {"flat", environmentWith(testing::flatWall(20.0, kCell))},
      {"tilted", environmentWith(testing::gridMesh(25.0, kCell, embed))},
      {"cylinder", environmentWith(testing::airwayCylinder(15.0, 20.0, kCell))}};
  for (const auto& [name, env] : cases) {
    const Eigen::Vector3d start =
        name == "cylinder" ? Eigen::Vector3d(0, 0, 15.0) : Eigen::Vector3d::Zero();
    EvaluationOptions options;
    options.heading_errors_deg = {1.0};
    const PlanEvaluation e = evaluatePlan(straightFrom(start, kLength), env, options);
    ASSERT_GT(e.radius.radius_mm, 1.0) << name;
    EXPECT_GT(testing::expectCircleCertified(e, *env.surface, e.radius.radius_mm, 0.05, {}, nullptr,
                                             name),
              1000);
    LandingCertificate landing(e.funnel);
    HeadingCertificate heading(landing, degreesToRadians(1.0));
    testing::expectCircleCertified(e, *env.surface, e.heading.at(0).radius.radius_mm, 0.05, {},
                                   &heading, name + " R(1 deg)");
  }
}

// The patch test is conservative for every point of the patch: a triangle it passes
// passes at each point of it too, alone (enclosing radius 0), with and without a
// heading error. Triangles of up to 2 mm about the funnel of a curved plan, their
// centroids anywhere between two disc planes (the centroid's foot up to half a
// spacing from its nearest disc once made the test skip a slab the patch reached),
// on the plan and on its straight extension, whose end disc a patch may reach past.
// A patch's disc range holds that of each of its points. Also where the certified
// offset changes fast from disc to disc: an obstacle beside the far end of the
// straight extension shrinks the first discs' certificate (a patch once passed there
// while its points, whose nearest disc is the first, failed alone).
class PatchAndItsPoints : public ::testing::TestWithParam<bool> {};

TEST_P(PatchAndItsPoints, APatchThatPassesPassesAtEveryPointOfIt) {
  Plan plan;
  plan.append(Arc{Pose(), 150.0, kLength, 0.0});
  std::vector<SphereClearance::Sphere> spheres;
  if (GetParam())
    spheres.push_back({Eigen::Vector3d(0.0, 0.0, -10.9), 0.35});
  const Environment env = environmentWith(testing::flatWall(20.0, kCell), spheres);
  const PlanEvaluation e = evaluatePlan(plan, env);
  ASSERT_FALSE(e.funnel.plan_collides);
  const Funnel& funnel = e.funnel;
  const std::size_t insertion =
      static_cast<std::size_t>(&funnel.atInsertion() - funnel.samples.data());
  LandingCertificate landing(funnel);
  HeadingCertificate heading(landing, degreesToRadians(2.0));
  HeadingCertificate wider(landing, degreesToRadians(5.0));
  const ValidSurfaceOptions options;
  Random random(7);
  int passed = 0;
  int failed_points = 0;
  for (int n = 0; n < 20000; ++n) {
    // On the plan and on its straight extension beyond p_1 (the lumen side), where
    // the certificates of other plans' starts lie in a union (issue 33).
    const std::size_t k = static_cast<std::size_t>(random.uniform(0.0, insertion + 30.0));
    ASSERT_LT(k + 1, funnel.samples.size());
    const FunnelSample& disc = funnel.samples[k];
    const double spacing = funnel.samples[k + 1].arc_length - disc.arc_length;
    const Eigen::Vector3d t = disc.tangent;
    const Eigen::Vector3d e1 = t.unitOrthogonal();
    const Eigen::Vector3d e2 = t.cross(e1);
    const double psi = random.uniform(0.0, 2.0 * kPi);
    const Eigen::Vector3d across = std::cos(psi) * e1 + std::sin(psi) * e2;
    const Eigen::Vector3d centroid = disc.centre + random.uniform(-0.5, 0.5) * spacing * t +
                                     random.uniform(0.0, disc.radius) * across;
    // A wall normal within 40 degrees of the plan's heading.
    const Eigen::Vector3d axis = (std::cos(psi + 1.0) * e1 + std::sin(psi + 1.0) * e2);
    const Eigen::Vector3d normal =
        Eigen::AngleAxisd(degreesToRadians(random.uniform(0.0, 40.0)), axis) * t;
    const Eigen::Vector3d u1 = normal.unitOrthogonal();
    const Eigen::Vector3d u2 = normal.cross(u1);
    const double r = random.uniform(0.1, 2.0);
    const double turn = random.uniform(0.0, 2.0 * kPi);
    std::array<Eigen::Vector3d, 3> corners;
    for (int c = 0; c < 3; ++c) {
      const double angle = turn + 2.0 * kPi * c / 3.0;
      corners[static_cast<std::size_t>(c)] =
          centroid + r * (std::cos(angle) * u1 + std::sin(angle) * u2);
    }
    const double area = 0.75 * std::sqrt(3.0) * r * r;
    for (HeadingCertificate* h : {static_cast<HeadingCertificate*>(nullptr), &heading, &wider}) {
      if (!classifyPatch(landing, centroid, r, normal, area, insertion, options, h).valid())
        continue;
      ++passed;
      constexpr int kGrid = 8;
      for (int i = 0; i <= kGrid; ++i)
        for (int j = 0; i + j <= kGrid; ++j) {
          const Eigen::Vector3d p = corners[0] + (i / double(kGrid)) * (corners[1] - corners[0]) +
                                    (j / double(kGrid)) * (corners[2] - corners[0]);
          if (!classifyPatch(landing, p, 0.0, normal, 1.0, insertion, options, h).valid() &&
              ++failed_points <= 5)
            ADD_FAILURE() << "a patch of " << r << " mm about " << centroid.transpose()
                          << " passes, its point " << p.transpose() << " does not"
                          << (h != nullptr
                                  ? " (heading error " + std::to_string(h->tolerance()) + " rad)"
                                  : "");
        }
    }
  }
  EXPECT_GT(passed, 500);
  EXPECT_EQ(failed_points, 0);
}

INSTANTIATE_TEST_SUITE_P(ValidSurface, PatchAndItsPoints, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& param) {
                           return param.param ? std::string("ObstacleBesideTheExtension")
                                              : std::string("FreeExtension");
                         });

TEST(ValidSurface, HoleNearTheInsertionPointBoundsR) {
  const Eigen::Vector2d hole(4.0, 0.0);
  const auto keep = [&](double u, double v) { return (Eigen::Vector2d(u, v) - hole).norm() > 1.0; };
  const Environment env = environmentWith(testing::flatWall(20.0, kCell, keep));
  const PlanEvaluation e = evaluatePlan(straightFrom(Eigen::Vector3d::Zero(), kLength), env);
  EXPECT_EQ(e.radius.limited_by, RadiusLimit::OpenEdge);
  EXPECT_NEAR(e.radius.radius_mm, 3.0, kCell);  // the hole's rim is 3 mm from p_1
  EXPECT_FALSE(e.surface.open_edges.empty());
}

TEST(ValidSurface, BackFacingWallIsNotValid) {
  TriangleMesh wall = testing::flatWall(10.0, kCell);
  for (auto& t : wall.triangles)
    std::swap(t[1], t[2]);  // normals now -z: facing the needle
  const Environment env = environmentWith(std::move(wall));
  const PlanEvaluation e = evaluatePlan(straightFrom(Eigen::Vector3d::Zero(), kLength), env);
  EXPECT_TRUE(e.surface.valid_triangles.empty());
  EXPECT_DOUBLE_EQ(e.radius.radius_mm, 0.0);
  EXPECT_EQ(e.radius.limited_by, RadiusLimit::EmptySurface);
}

TEST(ValidSurface, ProjectionOntoTheInsertionPlane) {
  const Eigen::Vector3d p1(1, 2, 3);
  const Eigen::Vector3d n1 = Eigen::Vector3d(0, 0, 1);
  EXPECT_TRUE(projectOntoInsertionPlane(Eigen::Vector3d(4, 5, 9), p1, n1)
                  .isApprox(Eigen::Vector3d(4, 5, 3)));
  // A segment above the plane from (4, 0, 7) to (4, 6, 11): its projection passes
  // 3 mm from p_1, nearest at y = 2 (a third of the way); beyond either end the ends.
  const InsertionPlane plane{p1, n1};
  const Eigen::Vector3d a(4, 0, 7), b(4, 6, 11);
  EXPECT_NEAR(plane.nearestOnSegment(a, b), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(plane.segmentDistance(a, b), 3.0, 1e-12);
  EXPECT_NEAR(plane.nearestOnSegment(Eigen::Vector3d(4, 3, 0), Eigen::Vector3d(4, 6, 0)), 0.0, 0.0);
  EXPECT_NEAR(plane.segmentDistance(Eigen::Vector3d(4, 3, 0), Eigen::Vector3d(4, 6, 0)),
              std::hypot(3.0, 1.0), 1e-12);
  EXPECT_NEAR(plane.nearestOnSegment(b, a), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(plane.nearestOnSegment(a, a), 0.0) << "a point";
}

// The guarantee, checked by witnesses built without the funnel code.
void expectFullGuarantee(const Environment& env, const Plan& plan, const PlanEvaluation& e) {
  GuaranteeCheckOptions options;
  options.samples = 150;
  options.rim_samples = 100;
  const GuaranteeReport report =
      checkGuarantee(plan, e.surface, *env.surface, *env.clearance, env.needle, options);
  EXPECT_EQ(report.sampled, 250);
  EXPECT_EQ(report.rim_sampled, 100);
  EXPECT_EQ(report.rim_witnessed, 100);
  EXPECT_EQ(report.witnessed, report.sampled);
  EXPECT_GE(report.worst_witness_clearance_mm, env.needle.radius_mm());
  for (const WitnessSample& s : report.samples) {
    if (!s.found) {
      ADD_FAILURE() << "no witness from " << s.point.transpose();
      continue;
    }
    EXPECT_NO_THROW(s.witness.validate(env.needle, PlanTolerances{1e-6, 1e-6, 1e-6, 1e-6}));
    // Clear everywhere, not only at the check's samples (half a voxel apart): each
    // sample must cover the stretch beside it (the slab rule).
    double worst = std::numeric_limits<double>::infinity();
    for (const PlanSample& p : s.witness.sample(0.01))
      worst = std::min(worst, env.clearance->clearance(p.pose.position));
    EXPECT_GE(worst, env.needle.radius_mm() - 1e-9) << "witness from " << s.point.transpose();
    EXPECT_NEAR((s.witness.insertionPose().position - s.point).norm(), 0.0, 1e-6);
    EXPECT_NEAR((s.witness.target() - plan.target()).norm(), 0.0, 1e-6);
  }
}

// A point obstacle 0.49 mm beside a straight plan (needle radius 0.5 mm), midway
// between two of the witness check's samples (0.25 mm apart): each sample is
// 0.506 mm from it, so a check against the bare radius passes a needle that grazes
// the obstacle. The slab rule needs 0.515 mm at each sample and finds no witness.
TEST(Guarantee, AWitnessMustBeClearBetweenItsSamples) {
  constexpr double kStep = 0.25;                 // half the oracle's 0.5 mm resolution
  const double between = (120.0 + 0.5) * kStep;  // mid-way between samples 120 and 121
  const Plan plan = straightFrom(Eigen::Vector3d::Zero(), kLength);
  const Environment env = environmentWith(testing::flatWall(5.0, kCell));
  const SphereClearance oracle({{Eigen::Vector3d(0.49, 0.0, between), 0.0}});
  ASSERT_GT(std::hypot(0.49, 0.5 * kStep), env.needle.radius_mm());
  WitnessSample start;
  start.point = Eigen::Vector3d::Zero();  // p_1: the witness is the plan itself
  start.triangle = env.surface->closestPoint(start.point).triangle;
  GuaranteeCheckOptions options;
  const GuaranteeReport report =
      checkWitnesses(plan, {start}, *env.surface, oracle, env.needle, options);
  ASSERT_EQ(report.sampled, 1);
  EXPECT_EQ(report.witnessed, 0);
  // Moved 0.06 mm farther out, the plan clears it by the slab rule too.
  const SphereClearance farther({{Eigen::Vector3d(0.55, 0.0, between), 0.0}});
  EXPECT_EQ(checkWitnesses(plan, {start}, *env.surface, farther, env.needle, options).witnessed, 1);
}

// Surface points lie between disc planes, not in them: on a wall tilted 35 degrees
// across a straight plan, the points of U and of its rim, each at least 0.05 mm from
// every disc plane, all have a witness, and so do points of R's circle.
TEST(Guarantee, StartsBetweenDiscPlanesHaveWitnesses) {
  const Environment env = wallTiltedAcrossThePlan();
  const Plan plan = straightFrom(Eigen::Vector3d::Zero(), kLength);
  const PlanEvaluation e = evaluatePlan(plan, env);
  ASSERT_GT(e.radius.radius_mm, 2.0);
  GuaranteeCheckOptions options;
  options.samples = 200;
  options.rim_samples = 200;
  const GuaranteeReport u =
      checkGuarantee(plan, e.surface, *env.surface, *env.clearance, env.needle, options);
  std::vector<WitnessSample> between = circleStarts(env, e.surface, e.radius.radius_mm, 300);
  for (const WitnessSample& s : u.samples)
    between.push_back(s);
  between.erase(std::remove_if(between.begin(), between.end(),
                               [&](const WitnessSample& s) {
                                 return fromDiscPlanes(e.funnel, s.point) < 0.05;
                               }),
                between.end());
  ASSERT_GT(between.size(), 400u);
  const GuaranteeReport report =
      checkWitnesses(plan, between, *env.surface, *env.clearance, env.needle, options);
  EXPECT_EQ(report.witnessed, report.sampled);
}

// The same between disc planes for U(alpha): on the tilted wall, every sampled point
// of R(2 deg)'s circle, of U(2 deg) and of its rim at least 0.05 mm from every disc
// plane has a witness from each of 16 headings within 2 degrees of its certified
// heading (disc k's landing).
TEST(Guarantee, HeadingWitnessesBetweenDiscPlanes) {
  const Environment env = wallTiltedAcrossThePlan();
  const Plan plan = straightFrom(Eigen::Vector3d::Zero(), kLength);
  EvaluationOptions evaluation;
  evaluation.heading_errors_deg = {2.0};
  const PlanEvaluation e = evaluatePlan(plan, env, evaluation);
  ASSERT_EQ(e.heading.size(), 1u);
  const HeadingRobustness& h = e.heading.front();
  ASSERT_GT(h.radius.radius_mm, 1.0);
  LandingCertificate landing(e.funnel);
  HeadingCertificate heading(landing, degreesToRadians(2.0));
  HeadingCertificate wider(landing, degreesToRadians(5.0));
  GuaranteeCheckOptions options;
  options.samples = 150;
  options.rim_samples = 150;
  options.heading_error_deg = 2.0;
  options.headings = 16;
  std::size_t hint = 0;
  options.certified_heading = [&](const Eigen::Vector3d& point) {
    return heading.certifiedHeadingNear(point, hint);  // as verify
  };
  const GuaranteeReport all =
      checkGuarantee(plan, h.surface, *env.surface, *env.clearance, env.needle, options);
  // And the circle R(2 deg) promises: every wall point in it, not only U(alpha)'s.
  std::vector<WitnessSample> between;
  for (const WitnessSample& s : circleStarts(env, h.surface, h.radius.radius_mm, 300))
    if (fromDiscPlanes(e.funnel, s.point) >= 0.05)
      between.push_back(s);
  const std::size_t on_circle = between.size();
  ASSERT_GT(on_circle, 150u);
  for (const WitnessSample& s : all.samples)
    if (fromDiscPlanes(e.funnel, s.point) >= 0.05)
      between.push_back(s);
  ASSERT_GT(between.size(), on_circle + 150u);
  const GuaranteeReport report =
      checkWitnesses(plan, between, *env.surface, *env.clearance, env.needle, options);
  EXPECT_EQ(report.witnessed, report.sampled);
}

TEST(Guarantee, FlatWallFreeSpace) {
  const Environment env = environmentWith(testing::flatWall(20.0, kCell));
  const Plan plan = straightFrom(Eigen::Vector3d::Zero(), kLength);
  expectFullGuarantee(env, plan, evaluatePlan(plan, env));
}

TEST(Guarantee, TiltedWallWithObstaclesAndACurvedPlan) {
  const double tilt = degreesToRadians(25.0);
  const auto embed = [tilt](double u, double v) {
    return Eigen::Vector3d(u, v * std::cos(tilt), v * std::sin(tilt));
  };
  Plan plan;
  Arc first{Pose(), 250.0, 30.0, 1.0};
  plan.append(first);
  plan.append(Arc{first.end(), 180.0, 40.0, 3.5});
  const Pose mid = plan.poseAt(20.0);
  const Environment env =
      environmentWith(testing::gridMesh(25.0, kCell, embed),
                      {{mid.position + 6.0 * mid.rotation.col(0), 2.5},
                       {plan.poseAt(50.0).position - 5.0 * mid.rotation.col(1), 2.0}});
  const PlanEvaluation e = evaluatePlan(plan, env);
  ASSERT_FALSE(e.funnel.plan_collides);
  ASSERT_GT(e.radius.radius_mm, 0.5);
  bool any_shrink = false;
  for (const auto& s : e.funnel.samples)
    any_shrink = any_shrink || s.shrunk;
  EXPECT_TRUE(any_shrink);
  expectFullGuarantee(env, plan, e);
}

}  // namespace
}  // namespace bullseye
