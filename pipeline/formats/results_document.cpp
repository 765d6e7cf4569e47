#include "formats/results_document.hpp"

#include <cmath>
#include <limits>

#include "errors.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

namespace {

// A value of the document and its key path ("targets[nodule-1].evaluation.funnel"):
// every read says what it expects, and a wrong type fails with the path.
class Field {
 public:
  Field(const json& value, std::string path, const std::string& source)
      : value_(value), path_(std::move(path)), source_(source) {}

  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(source_ + ": " + (path_.empty() ? std::string("the document") : path_) + ": " +
                     problem);
  }

  bool isNull() const { return value_.is_null(); }
  const json& raw() const { return value_; }
  const std::string& path() const { return path_; }

  // A key that must be there (null only where the caller allows it).
  Field at(const char* key) const {
    const json& object = requireObject();
    const auto it = object.find(key);
    if (it == object.end())
      Field(value_, child(key), source_).fail("missing");
    return Field(*it, child(key), source_);
  }
  // A key that may be absent or null.
  std::optional<Field> find(const char* key) const {
    const json& object = requireObject();
    const auto it = object.find(key);
    if (it == object.end() || it->is_null())
      return std::nullopt;
    return Field(*it, child(key), source_);
  }

  std::vector<Field> elements() const {
    if (!value_.is_array())
      fail("must be a list");
    std::vector<Field> out;
    out.reserve(value_.size());
    for (std::size_t i = 0; i < value_.size(); ++i)
      out.emplace_back(value_[i], path_ + "[" + std::to_string(i) + "]", source_);
    return out;
  }

  double number() const {
    if (!value_.is_number())
      fail("must be a number");
    const double x = value_.get<double>();
    if (!std::isfinite(x))
      fail("must be a finite number");
    return x;
  }
  long long integer() const {
    if (!value_.is_number_integer())
      fail("must be a whole number");
    return value_.get<long long>();
  }
  std::size_t count() const {
    if (!value_.is_number_unsigned())
      fail("must be a whole number >= 0");
    return value_.get<std::size_t>();
  }
  int index() const {
    const long long i = integer();
    if (i < 0 || i > std::numeric_limits<int>::max())
      fail("must be a triangle index >= 0");
    return static_cast<int>(i);
  }
  bool boolean() const {
    if (!value_.is_boolean())
      fail("must be true or false");
    return value_.get<bool>();
  }
  std::string text() const {
    if (!value_.is_string())
      fail("must be a string");
    return value_.get<std::string>();
  }
  Eigen::Vector3d vector3() const {
    if (!value_.is_array() || value_.size() != 3)
      fail("must be three numbers");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      const json& x = value_[static_cast<std::size_t>(i)];
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        fail("must be three numbers");
      v[i] = x.get<double>();
    }
    return v;
  }
  std::vector<int> indices() const {
    std::vector<int> out;
    for (const Field& f : elements())
      out.push_back(f.index());
    return out;
  }
  std::vector<double> numbers() const {
    std::vector<double> out;
    for (const Field& f : elements())
      out.push_back(f.number());
    return out;
  }

 private:
  const json& requireObject() const {
    if (!value_.is_object())
      fail("must be an object");
    return value_;
  }
  std::string child(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  const json& value_;
  std::string path_;
  const std::string& source_;
};

std::optional<double> optionalNumber(const Field& parent, const char* key) {
  const auto f = parent.find(key);
  return f ? std::optional<double>(f->number()) : std::nullopt;
}
std::string optionalText(const Field& parent, const char* key, const std::string& fallback = "") {
  const auto f = parent.find(key);
  return f ? f->text() : fallback;
}

ResultsSoftware readSoftware(const Field& f) {
  ResultsSoftware s;
  s.name = optionalText(f, "name");
  s.version = optionalText(f, "version");
  s.commit = optionalText(f, "commit");
  if (const auto libraries = f.find("libraries")) {
    if (!libraries->raw().is_object())
      libraries->fail("must be an object (library name -> version)");
    for (const auto& [name, version] : libraries->raw().items()) {
      if (!version.is_string())
        libraries->at(name.c_str()).fail("must be a string");
      s.libraries.emplace_back(name, version.get<std::string>());
    }
  }
  return s;
}

HeadingRecord readHeading(const Field& f) {
  HeadingRecord h;
  h.heading_error_deg = f.at("heading_error_deg").number();
  if (!(h.heading_error_deg > 0.0))
    f.at("heading_error_deg").fail("must be above 0");
  h.radius_mm = f.at("robustness_radius_mm").number();
  h.valid_area_mm2 = optionalNumber(f, "valid_area_mm2");
  h.valid_triangles = f.at("valid_triangles").indices();
  return h;
}

std::array<Eigen::Vector3d, 3> readCorners(const Field& f) {
  const std::vector<Field> corners = f.at("corners_ras").elements();
  if (corners.size() != 3)
    f.at("corners_ras").fail("must be three corners");
  return {corners[0].vector3(), corners[1].vector3(), corners[2].vector3()};
}

ValidPieceRecord readPiece(const Field& f) {
  ValidPieceRecord piece;
  piece.corners = readCorners(f);
  piece.boundary_distance_mm = f.at("boundary_distance_mm").number();
  return piece;
}

EvaluationRecord readEvaluation(const Field& f) {
  EvaluationRecord e;
  e.radius_mm = f.at("robustness_radius_mm").number();
  e.radius_limited_by = optionalText(f, "radius_limited_by", "unknown");
  e.insertion_point = f.at("insertion_point_ras").vector3();
  e.insertion_normal = f.at("insertion_normal_ras").vector3();
  e.insertion_direction = f.at("insertion_direction_ras").vector3();
  e.insertion_angle_deg = optionalNumber(f, "insertion_angle_deg");
  e.funnel_radius_at_insertion_mm = optionalNumber(f, "funnel_radius_at_insertion_mm");
  e.valid_area_mm2 = optionalNumber(f, "valid_area_mm2");
  e.valid_triangles = f.at("valid_triangles").indices();
  e.boundary_distance_mm = f.at("valid_boundary_distance_mm").numbers();
  if (e.boundary_distance_mm.size() != e.valid_triangles.size())
    f.at("valid_boundary_distance_mm")
        .fail("must have one distance per valid triangle (" +
              std::to_string(e.boundary_distance_mm.size()) + " for " +
              std::to_string(e.valid_triangles.size()) + ")");
  if (const auto partial = f.find("partial_triangles"))
    e.partial_triangles = partial->indices();
  // Results from before the closed wall search have no pieces.
  if (const auto pieces = f.find("valid_pieces"))
    for (const Field& piece : pieces->elements())
      e.valid_pieces.push_back(readPiece(piece));
  // Results from before heading errors were evaluated have no R(alpha).
  if (const auto heading = f.find("heading_robustness"))
    for (const Field& h : heading->elements())
      e.heading.push_back(readHeading(h));
  const Field funnel = f.at("funnel");
  if (const auto collides = funnel.find("plan_collides"))
    e.plan_collides = collides->boolean();
  e.min_plan_clearance_mm = optionalNumber(funnel, "min_plan_clearance_mm");
  for (const Field& d : funnel.at("discs").elements()) {
    FunnelDiscRecord disc;
    disc.centre = d.at("centre_ras").vector3();
    disc.tangent = d.at("tangent").vector3();
    disc.radius_mm = d.at("radius_mm").number();
    if (disc.radius_mm < 0.0)
      d.at("radius_mm").fail("must be >= 0");
    e.discs.push_back(disc);
  }
  return e;
}

int readPlanIndex(const Field& f, std::size_t plans) {
  const long long k = f.integer();
  if (k < 0 || static_cast<std::size_t>(k) >= plans)
    f.fail("must name one of the region's " + std::to_string(plans) + " plans (0 to " +
           std::to_string(plans) + " - 1)");
  return static_cast<int>(k);
}

RegionSurfaceRecord readRegionSurface(const Field& f, std::size_t plans) {
  RegionSurfaceRecord u;
  u.radius_mm = f.at("robustness_radius_mm").number();
  if (u.radius_mm < 0.0)
    f.at("robustness_radius_mm").fail("must be >= 0");
  u.radius_limited_by = optionalText(f, "radius_limited_by", "unknown");
  if (const auto own = f.find("centre_plan_own"))
    u.centre_plan_own = own->boolean();
  u.valid_area_mm2 = optionalNumber(f, "valid_area_mm2");
  u.valid_triangles = f.at("valid_triangles").indices();
  const Field triangle_plans = f.at("triangle_plans");
  for (const Field& k : triangle_plans.elements())
    u.triangle_plans.push_back(readPlanIndex(k, plans));
  if (u.triangle_plans.size() != u.valid_triangles.size())
    triangle_plans.fail("must name one plan per valid triangle (" +
                        std::to_string(u.triangle_plans.size()) + " for " +
                        std::to_string(u.valid_triangles.size()) + ")");
  u.partial_triangles = f.at("partial_triangles").indices();
  for (const Field& piece : f.at("valid_pieces").elements())
    u.valid_pieces.push_back(
        {piece.at("triangle").index(), readPlanIndex(piece.at("plan"), plans), readCorners(piece)});
  return u;
}

StartRegionRecord readStartRegion(const Field& f, const std::string& source) {
  StartRegionRecord r;
  for (const Field& p : f.at("plans").elements()) {
    RegionPlanRecord plan;
    plan.radius_mm = p.at("robustness_radius_mm").number();
    plan.insertion_point = p.at("insertion_point_ras").vector3();
    plan.file = p.at("file").text();
    const Field body = p.at("plan");
    plan.plan = planFromJson(body.raw(), source + ": " + body.path());
    r.plans.push_back(std::move(plan));
  }
  if (r.plans.empty())
    f.at("plans").fail("must hold at least the centre's plan");
  r.surface = readRegionSurface(f, r.plans.size());
  r.centre_plan = readPlanIndex(f.at("centre_plan"), r.plans.size());
  r.centre = f.at("centre_ras").vector3();
  r.centre_normal = f.at("centre_normal_ras").vector3();
  r.start_triangle = f.at("start_triangle").index();
  for (const Field& h : f.at("heading_robustness").elements()) {
    RegionHeadingRecord heading;
    heading.heading_error_deg = h.at("heading_error_deg").number();
    if (!(heading.heading_error_deg > 0.0))
      h.at("heading_error_deg").fail("must be above 0");
    heading.surface = readRegionSurface(h, r.plans.size());
    r.heading.push_back(std::move(heading));
  }
  r.seconds = optionalNumber(f, "seconds");
  if (const auto candidates = f.find("candidates"))
    r.candidates = candidates->integer();
  if (const auto ceiling = f.find("ceiling")) {
    r.ceiling_mm = optionalNumber(*ceiling, "radius_mm");
    if (r.ceiling_mm && !(*r.ceiling_mm >= 0.0))
      ceiling->at("radius_mm").fail("must be >= 0");
    r.ceiling_limited_by = optionalText(*ceiling, "limited_by", "unknown");
  }
  return r;
}

PathRecord readPath(const Field& f) {
  PathRecord p;
  if (const auto error = f.find("error")) {
    p.error = error->text();
    return p;
  }
  if (const auto clearances = f.find("clearances")) {
    for (const Field& c : clearances->elements()) {
      ClearanceRecord r;
      r.structure = c.at("structure").text();
      if (const auto obstacle = c.find("obstacle"))
        r.obstacle = obstacle->boolean();
      r.clearance_mm = optionalNumber(c, "clearance_mm");
      r.at_mm = optionalNumber(c, "at_mm");
      r.more_than_mm = optionalNumber(c, "more_than_mm");
      r.min_diameter_mm = optionalNumber(c, "min_diameter_mm");
      p.clearances.push_back(std::move(r));
    }
  }
  if (const auto segmented = f.find("fissures_segmented"))
    p.fissures_segmented = segmented->boolean();
  p.fissures_from = optionalText(f, "fissures_from");
  if (!p.fissures_from.empty() && p.fissures_from != "segmentation" && p.fissures_from != "lobes")
    f.at("fissures_from").fail("must be segmentation, lobes or null");
  p.entry_lobe = optionalText(f, "entry_lobe");
  p.target_lobe = optionalText(f, "target_lobe");
  if (const auto crossings = f.find("fissure_crossings"))
    for (const Field& c : crossings->elements())
      p.fissure_crossings.push_back(
          {c.at("at_mm").number(), optionalText(c, "from_lobe"), optionalText(c, "to_lobe")});
  if (const auto across = f.find("target_across_fissure"))
    p.target_across_fissure = across->boolean();
  p.parenchyma_depth_mm = optionalNumber(f, "parenchyma_depth_mm");
  return p;
}

RouteRecord readRoute(const Field& f) {
  RouteRecord r;
  r.found = f.at("found").boolean();
  if (!r.found)
    return r;
  const Field generation = f.at("generation");
  const long long g = generation.integer();
  if (g < 0 || g > 1000)
    generation.fail("must be a generation in 0..1000");
  r.generation = static_cast<int>(g);
  r.length_mm = f.at("length_mm").number();
  r.narrowest_lumen_diameter_mm = f.at("narrowest_lumen_diameter_mm").number();
  r.tightest_bend_radius_mm = optionalNumber(f, "tightest_bend_radius_mm");
  r.arrival_direction = f.at("arrival_direction_ras").vector3();
  r.scope_to_needle_angle_deg = f.at("scope_to_needle_angle_deg").number();
  if (const auto fits = f.find("scope_fits"))
    r.scope_fits = fits->boolean();
  if (const auto centreline = f.find("centreline_ras")) {
    for (const Field& point : centreline->elements())
      r.centreline.push_back(point.vector3());
  }
  if (const auto forks = f.find("forks")) {
    for (const Field& fork : forks->elements()) {
      const Field index = fork.at("index");
      const long long i = index.integer();
      if (i < 1 || static_cast<std::size_t>(i) >= r.centreline.size())
        index.fail("must index a point of centreline_ras after the first");
      const long long entered = fork.at("generation").integer();
      if (entered < 0 || entered > 1000)
        fork.at("generation").fail("must be a generation in 0..1000");
      r.forks.push_back({static_cast<int>(i), static_cast<int>(entered)});
    }
  }
  return r;
}

TargetRecord readTarget(const Field& f, std::size_t index, const std::string& source) {
  TargetRecord t;
  // Errors name the target by its name once it is known to be one.
  const auto name = f.find("name");
  t.name = name ? name->text() : "target " + std::to_string(index + 1);
  const Field named(f.raw(), "targets[" + t.name + "]", source);
  t.where = source + ": " + named.path();
  t.target_ras = named.at("target_ras").vector3();
  t.status = named.at("status").text();
  t.target_source = optionalText(named, "target_source");
  t.target_problem = optionalText(named, "target_problem");
  t.target_clearance_mm = optionalNumber(named, "target_clearance_mm");
  if (const auto plans = named.find("plans_found"))
    t.plans_found = plans->integer();
  if (const auto best = named.find("best_radius_mm"))
    t.best_radius_mm = best->number();
  t.first_plan_seconds = optionalNumber(named, "first_plan_seconds");
  t.seconds = optionalNumber(named, "seconds");
  if (const auto history = named.find("history"))
    for (const Field& h : history->elements())
      t.history.push_back({h.at("seconds").number(), h.at("best_radius_mm").number()});
  if (const auto plan = named.find("plan"))
    t.plan = planFromJson(plan->raw(), source + ": " + plan->path());
  if (const auto evaluation = named.find("evaluation")) {
    if (!t.plan)
      evaluation->fail("an evaluation without a plan");
    t.evaluation = readEvaluation(*evaluation);
  }
  if (const auto region = named.find("start_region")) {
    if (!t.plan)
      region->fail("a start region without a plan");
    t.start_region = readStartRegion(*region, source);
  }
  if (const auto path = named.find("path"))
    t.path = readPath(*path);
  if (const auto route = named.find("route"))
    t.route = readRoute(*route);
  if (const auto warnings = named.find("warnings"))
    for (const Field& w : warnings->elements())
      t.warnings.push_back({w.at("code").text(), optionalText(w, "reason")});
  t.insertion_airway_width_mm = optionalNumber(named, "insertion_airway_width_mm");
  t.target_pleura_distance_mm = optionalNumber(named, "target_pleura_distance_mm");
  t.target_lobe = optionalText(named, "target_lobe");
  t.ceiling_mm = optionalNumber(named, "ceiling_mm");
  t.radius_over_ceiling = optionalNumber(named, "radius_over_ceiling");
  return t;
}

}  // namespace

ResultsDocument readResultsDocument(const json& results, const std::string& source) {
  const Field root(results, "", source);
  if (!results.is_object())
    root.fail("not a JSON object");
  const Field format = root.at("format");
  if (!format.raw().is_string() || format.raw().get<std::string>() != kResultsFormat)
    format.fail(std::string("expected \"") + kResultsFormat + "\", got " + format.raw().dump());
  ResultsDocument d;
  d.source = source;
  d.case_id = optionalText(root, "case_id");
  d.case_file = optionalText(root, "case_file");
  d.created_utc = optionalText(root, "created_utc");
  if (const auto software = root.find("software"))
    d.software = readSoftware(*software);
  if (const auto options = root.find("options"))
    d.options = planOptionsFromJson(options->raw(), source);
  if (const auto needle = root.find("needle")) {
    d.needle.r_min_mm = optionalNumber(*needle, "r_min_mm");
    d.needle.max_length_mm = optionalNumber(*needle, "max_length_mm");
    d.needle.diameter_mm = optionalNumber(*needle, "diameter_mm");
  }
  if (const auto margin = root.find("safety_margin_mm"))
    d.safety_margin_mm = margin->number();
  if (const auto environment = root.find("environment")) {
    if (const auto triangles = environment->find("surface_triangles"))
      d.environment.surface_triangles = triangles->count();
    d.environment.obstacle_voxel_model =
        optionalText(*environment, "obstacle_voxel_model", d.environment.obstacle_voxel_model);
  }
  d.placement_tolerance_mm = optionalNumber(root, "placement_tolerance_mm");
  if (const auto thresholds = root.find("warning_thresholds")) {
    d.warning_thresholds.vessel_clearance_mm =
        optionalNumber(*thresholds, "vessel_clearance_mm").value_or(0.0);
    d.warning_thresholds.pleura_distance_mm =
        optionalNumber(*thresholds, "pleura_distance_mm").value_or(0.0);
    if (const auto fissures = thresholds->find("fissure_crossing"))
      d.warning_thresholds.fissure_crossing = fissures->boolean();
  }
  const std::vector<Field> targets = root.at("targets").elements();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (!targets[i].raw().is_object())
      targets[i].fail("must be an object");
    d.targets.push_back(readTarget(targets[i], i, source));
  }
  return d;
}

ResultsDocument readResultsFile(const std::filesystem::path& file) {
  return readResultsDocument(readJsonFile(file), file.string());
}

}  // namespace bullseye::pipeline
