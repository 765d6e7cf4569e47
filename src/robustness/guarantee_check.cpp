#include "robustness/guarantee_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <utility>

#include "env/environment.hpp"
#include "env/surface_point_sampler.hpp"
#include "geometry/angles.hpp"
#include "geometry/frames.hpp"
#include "geometry/random.hpp"
#include "geometry/steering.hpp"
#include "robustness/robustness_metric.hpp"

namespace bullseye {

namespace {

// Smallest oracle clearance along an arc, sampled every `step` (and at the end).
double minClearanceAlong(const Arc& arc, const ClearanceField& oracle, double step,
                         double stop_below) {
  double worst = std::numeric_limits<double>::infinity();
  const auto steps = static_cast<long>(std::ceil(arc.length / step));
  for (long j = 0; j <= steps; ++j) {
    const double s = std::min(arc.length, static_cast<double>(j) * step);
    worst = std::min(worst, oracle.clearance(arc.positionAt(s)));
    if (worst < stop_below)
      break;
  }
  return worst;
}

// The nominal's arc length closest to p, searched near a previous answer.
double closestArcLength(const std::vector<PlanSample>& samples, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  double at = 0.0;
  for (const PlanSample& s : samples) {
    const double d = (s.pose.position - p).squaredNorm();
    if (d < best) {
      best = d;
      at = s.arc_length;
    }
  }
  return at;
}

// A needle entered at `start` steered like a controller would: arcs toward a point
// `lookahead` mm ahead on the nominal (curvature clamped to 1/r_min), in `segment`
// mm pieces, finishing with one exact arc to the target as soon as that arc is
// feasible and clear. Returns the path and its smallest clearance.
struct Pursuit {
  const Plan& nominal;
  const std::vector<PlanSample>& samples;
  const ClearanceField& oracle;
  const NeedleParameters& needle;
  double step;
  double required;

  // `used`: needle length spent before `start`.
  std::optional<std::pair<Plan, double>> run(const Pose& start, double lookahead, double segment,
                                             double used = 0.0) const {
    const Eigen::Vector3d target = nominal.target();
    const double length = nominal.totalLength();
    Pose tip = start;
    Plan path;
    double worst = std::numeric_limits<double>::infinity();
    for (int iteration = 0; iteration < 600; ++iteration) {
      const SteeringArc finish = steerToPoint(tip, target);
      if (finish.feasible(needle.min_radius_mm) &&
          used + finish.length <= needle.max_length_mm + 1e-6) {
        const Arc last = finish.fromPose(tip);
        const double clearance = minClearanceAlong(last, oracle, step, required);
        if (clearance >= required) {
          path.append(last);
          return std::make_pair(path, std::min(worst, clearance));
        }
      }
      const double u = closestArcLength(samples, tip.position);
      const Eigen::Vector3d aim = nominal.poseAt(std::min(length, u + lookahead)).position;
      const SteeringArc toward = steerToPoint(tip, aim);
      if (!toward.ahead || toward.length <= 1e-9)
        return std::nullopt;
      const Arc piece{tip, std::max(toward.radius, needle.min_radius_mm),
                      std::min(segment, toward.length), toward.gamma};
      const double clearance = minClearanceAlong(piece, oracle, step, required);
      used += piece.length;
      if (clearance < required || used > needle.max_length_mm)
        return std::nullopt;
      worst = std::min(worst, clearance);
      path.append(piece);
      tip = piece.end();
    }
    return std::nullopt;
  }
};

// The i-th heading drawn within `alpha` of frame's third column: even i on the
// cone's boundary (where a bad heading shows first), odd i uniform by area inside.
Eigen::Vector3d sampleHeadingInCone(const Eigen::Matrix3d& frame, double alpha, int i,
                                    Random& random) {
  const double error = alpha * (i % 2 == 0 ? 1.0 : std::sqrt(random.uniform()));
  const double around = random.uniform(0.0, 2.0 * kPi);
  return std::cos(error) * frame.col(2) +
         std::sin(error) * (std::cos(around) * frame.col(0) + std::sin(around) * frame.col(1));
}

// Clearance of the nominal from each of its samples to the target (suffix minima).
std::vector<double> clearanceToTarget(const std::vector<PlanSample>& samples,
                                      const ClearanceField& oracle) {
  std::vector<double> suffix_clearance(samples.size());
  double running = std::numeric_limits<double>::infinity();
  for (std::size_t i = samples.size(); i-- > 0;) {
    running = std::min(running, oracle.clearance(samples[i].pose.position));
    suffix_clearance[i] = running;
  }
  return suffix_clearance;
}

// Arc lengths where a witness may join: on the plan, then on the straight line
// before q_1 (negative, nearest q_1 first), never past the needle length the plan leaves.
std::vector<double> joinCandidates(double length, const NeedleParameters& needle,
                                   const GuaranteeCheckOptions& options) {
  std::vector<double> joins;
  for (double u = 0.0; u < length; u += options.join_step_mm)
    joins.push_back(u);
  joins.push_back(length);
  const double back_limit =
      std::min(std::max(0.0, options.extension_mm), std::max(0.0, needle.max_length_mm - length));
  for (double u = -options.join_step_mm; u >= -back_limit - 1e-9; u -= options.join_step_mm)
    joins.push_back(u);
  return joins;
}

// Builds a witness from one sampled start point to the nominal's target; what
// every sample shares is computed once, on construction.
class WitnessSearch {
 public:
  WitnessSearch(const Plan& nominal, const InsertionSurface& surface, const ClearanceField& oracle,
                const NeedleParameters& needle, const GuaranteeCheckOptions& options)
      : nominal_(nominal),
        surface_(surface),
        oracle_(oracle),
        needle_(needle),
        step_(0.5 * oracle.resolution()),
        // Samples are step_ apart, so each must clear the needle for half a step
        // either side of it: the planner's slab rule (Environment::isFree).
        required_(clearanceCoveringReach(needle.radius_mm() + options.safety_margin_mm, 0.5 * step_,
                                         needle.min_radius_mm)),
        min_cosine_(std::cos(degreesToRadians(options.insertion.max_insertion_angle_deg)) - 1e-12),
        insertion_(options.insertion),
        // Without a heading error the witness's own heading is the one the device sets:
        // about the scope it must lie in the aiming cone too. With one, the certified
        // heading is checked against the cone and the perturbed ones only enter the wall.
        witness_aims_(options.insertion.aboutScope() && !(options.heading_error_deg > 0.0)),
        length_(nominal.totalLength()),
        nominal_samples_(nominal.sample(step_)),
        suffix_clearance_(clearanceToTarget(nominal_samples_, oracle)),
        joins_(joinCandidates(length_, needle, options)),
        insertion_pose_(nominal.insertionPose()) {}

  // Fills in the sample's witness, or the counts of why it has none.
  void findWitness(WitnessSample& sample) const {
    const Eigen::Vector3d normal = surface_.normal(sample.triangle);
    steerFromPlanParallel(sample, normal);
    if (!sample.found)
      joinPlanTangentially(sample, normal);
  }

  // Whether a witness may enter the wall at `triangle` with `heading`.
  bool enters(const Eigen::Vector3d& heading, int triangle, const Eigen::Vector3d& normal) const {
    if (heading.dot(normal) < min_cosine_)
      return false;
    return !witness_aims_ || insertion_.admitsNominal(heading, triangle, normal);
  }

  // With a heading error: a witness from each perturbed heading as well.
  void findHeadingWitnesses(WitnessSample& sample, const GuaranteeCheckOptions& options,
                            Random& random) const {
    const Eigen::Vector3d normal = surface_.normal(sample.triangle);
    const Eigen::Vector3d nominal = options.certified_heading(sample.point);
    const Eigen::Matrix3d frame = frameWithHeading(nominal);
    const double alpha = degreesToRadians(options.heading_error_deg);
    bool all = true;
    if (nominal.dot(options.insertion.aimingAxis(sample.triangle, normal)) <
        std::cos(degreesToRadians(options.insertion.aiming_max_angle_deg)) - 1e-12) {
      ++sample.rejected.insertion_angle;  // outside the aiming device's cone
      all = false;
    }
    for (int i = 0; i < options.headings; ++i) {
      const Eigen::Vector3d heading = sampleHeadingInCone(frame, alpha, i, random);
      ++sample.headings_checked;
      std::optional<std::pair<Plan, double>> found;
      if (heading.dot(normal) >= min_cosine_)
        found = fromHeading(Pose(frameWithHeading(heading), sample.point));
      else
        ++sample.rejected.insertion_angle;
      if (!found) {
        all = false;
        continue;
      }
      ++sample.headings_witnessed;
      sample.min_clearance_mm = std::min(sample.min_clearance_mm, found->second);
    }
    sample.found = sample.found && all;
  }

  // From a given start pose: steered toward the plan, or one arc to a plan point
  // first and steered on from there. The path and its smallest clearance.
  std::optional<std::pair<Plan, double>> fromHeading(const Pose& start) const {
    const Pursuit pursuit{nominal_, nominal_samples_, oracle_, needle_, step_, required_};
    for (const double lookahead : {1e9, 40.0, 20.0, 10.0})
      if (auto found = pursuit.run(start, lookahead, 2.0))
        return found;
    for (const double u : joins_) {
      if (u < 0.0)
        continue;
      const SteeringArc to_plan = steerToPoint(start, nominal_.poseAt(u).position);
      if (!to_plan.feasible(needle_.min_radius_mm) || to_plan.length > needle_.max_length_mm)
        continue;
      const Arc first = to_plan.fromPose(start);
      const double clearance = minClearanceAlong(first, oracle_, step_, required_);
      if (clearance < required_)
        continue;
      for (const double lookahead : {1e9, 20.0}) {
        auto rest = pursuit.run(first.end(), lookahead, 2.0, first.length);
        if (!rest)
          continue;
        Plan path;
        path.append(first);
        for (const Arc& arc : rest->first.sections())
          path.append(arc);
        return std::make_pair(path, std::min(clearance, rest->second));
      }
    }
    return std::nullopt;
  }

 private:
  // The needle entered parallel to the plan at the nearest plan point (the
  // orientation the funnel's surface test assumes), steered toward the plan.
  void steerFromPlanParallel(WitnessSample& sample, const Eigen::Vector3d& normal) const {
    const double u0 = closestArcLength(nominal_samples_, sample.point);
    const Eigen::Matrix3d parallel = nominal_.poseAt(u0).rotation;
    if (enters(parallel.col(2), sample.triangle, normal)) {
      const Pursuit pursuit{nominal_, nominal_samples_, oracle_, needle_, step_, required_};
      for (const double lookahead : {1e9, 40.0, 20.0, 10.0}) {
        const auto found = pursuit.run(Pose(parallel, sample.point), lookahead, 2.0);
        if (!found)
          continue;
        sample.found = true;
        sample.witness = found->first;
        sample.min_clearance_mm = found->second;
        break;
      }
      if (!sample.found)
        ++sample.rejected.pursuit_failed;
    } else {
      ++sample.rejected.insertion_angle;
    }
  }

  // Single arcs that join the plan (or the line before q_1) tangentially, then follow it.
  void joinPlanTangentially(WitnessSample& sample, const Eigen::Vector3d& normal) const {
    for (const double u : joins_) {
      const double rest_clearance =
          std::min(nominalClearanceFrom(std::max(0.0, u)), lineClearance(u));
      if (rest_clearance < required_) {
        ++sample.rejected.collision;
        continue;
      }
      const Pose join = poseOnPlanOrLine(u);
      const std::optional<Arc> approach =
          approachArc(join, u, sample.point, sample.triangle, normal, sample.rejected);
      if (!approach)
        continue;
      const double clearance = minClearanceAlong(*approach, oracle_, step_, required_);
      if (clearance < required_) {
        ++sample.rejected.collision;
        continue;
      }
      sample.found = true;
      sample.min_clearance_mm = std::min(clearance, rest_clearance);
      sample.witness = witnessThroughJoin(*approach, join, u);
      return;
    }
  }

  // An arc from `point` that ends at `join` with its heading, found by steering
  // backward from the join (heading reversed); nullopt, counted in `rejected`, when
  // it is too tight, too long or too oblique to the surface.
  std::optional<Arc> approachArc(const Pose& join, double u, const Eigen::Vector3d& point,
                                 int triangle, const Eigen::Vector3d& normal,
                                 WitnessSample::Rejections& rejected) const {
    const SteeringArc back = steerToPoint(join.headingReversed(), point);
    if (!back.ahead || back.radius < needle_.min_radius_mm * (1.0 - 1e-9)) {
      ++rejected.behind_or_too_tight;
      return std::nullopt;
    }
    const Arc approach = back.fromPose(join.headingReversed()).reversed();
    if (approach.length + (length_ - u) > needle_.max_length_mm + 1e-6) {
      ++rejected.too_long;
      return std::nullopt;
    }
    if (!enters(approach.start.heading(), triangle, normal)) {
      ++rejected.insertion_angle;
      return std::nullopt;
    }
    return approach;
  }

  // The approach, the line from the join to q_1 when the join is before q_1, then
  // the rest of the plan.
  Plan witnessThroughJoin(const Arc& approach, const Pose& join, double u) const {
    Plan witness;
    witness.append(approach);
    if (u < 0.0)
      witness.append(Arc{join, kStraight, -u, 0.0});
    const Plan rest = nominal_.tail(std::max(0.0, u));
    for (const Arc& section : rest.sections())
      witness.append(section);
    return witness;
  }

  // Smallest clearance of the nominal from arc length u to the target.
  double nominalClearanceFrom(double u) const {
    const auto it =
        std::lower_bound(nominal_samples_.begin(), nominal_samples_.end(), u - 1e-9,
                         [](const PlanSample& s, double v) { return s.arc_length < v; });
    const std::size_t i = std::min<std::size_t>(
        static_cast<std::size_t>(it - nominal_samples_.begin()), nominal_samples_.size() - 1);
    return suffix_clearance_[i];
  }

  // Negative u lies on the straight line before q_1.
  Pose poseOnPlanOrLine(double u) const {
    if (u >= 0.0)
      return nominal_.poseAt(u);
    Pose pose = insertion_pose_;
    pose.position += u * insertion_pose_.heading();
    return pose;
  }

  // The line before q_1 is clear where the oracle says so.
  double lineClearance(double u) const {
    if (u >= 0.0)
      return std::numeric_limits<double>::infinity();
    double worst = std::numeric_limits<double>::infinity();
    for (double v = u; v < 0.0; v += step_)
      worst = std::min(worst, oracle_.clearance(poseOnPlanOrLine(v).position));
    return worst;
  }

  const Plan& nominal_;
  const InsertionSurface& surface_;
  const ClearanceField& oracle_;
  const NeedleParameters& needle_;
  const double step_;
  const double required_;
  const double min_cosine_;
  const InsertionLimits insertion_;
  const bool witness_aims_;
  const double length_;
  const std::vector<PlanSample> nominal_samples_;
  const std::vector<double> suffix_clearance_;  // of nominal_samples_
  const std::vector<double> joins_;
  const Pose insertion_pose_;
};

// `samples` points of U uniform by area, then `rim_samples` more on U's rim when it
// has one; only their points and triangles are filled in.
std::vector<WitnessSample> drawStartPoints(const ValidInsertionSurface& valid,
                                           const InsertionSurface& surface,
                                           const GuaranteeCheckOptions& options) {
  const SurfacePointSampler sampler(surface.mesh(), valid.valid_triangles);
  const std::vector<int> rim = rimTriangles(valid, surface);
  std::optional<SurfacePointSampler> rim_sampler;
  if (!rim.empty())
    rim_sampler.emplace(surface.mesh(), rim);
  Random random(options.seed);
  const int total = options.samples + (rim_sampler ? std::max(0, options.rim_samples) : 0);
  std::vector<WitnessSample> samples;
  samples.reserve(static_cast<std::size_t>(total));
  for (int n = 0; n < total; ++n) {
    WitnessSample sample;
    sample.on_rim = n >= options.samples;
    const SurfacePointSampler::Sample drawn =
        sample.on_rim ? rim_sampler->draw(random) : sampler.draw(random);
    sample.triangle = drawn.triangle;
    sample.point = drawn.point;
    samples.push_back(std::move(sample));
  }
  return samples;
}

// The counts over all samples; the worst witness clearance is 0 without a witness.
GuaranteeReport summarise(std::vector<WitnessSample> samples) {
  GuaranteeReport report;
  report.worst_witness_clearance_mm = std::numeric_limits<double>::infinity();
  for (const WitnessSample& sample : samples) {
    ++report.sampled;
    report.rim_sampled += sample.on_rim ? 1 : 0;
    if (sample.found) {
      ++report.witnessed;
      report.rim_witnessed += sample.on_rim ? 1 : 0;
      report.worst_witness_clearance_mm =
          std::min(report.worst_witness_clearance_mm, sample.min_clearance_mm);
    }
  }
  if (report.witnessed == 0)
    report.worst_witness_clearance_mm = 0.0;
  report.samples = std::move(samples);
  return report;
}

}  // namespace

std::vector<int> rimTriangles(const ValidInsertionSurface& valid, const InsertionSurface& surface) {
  std::vector<char> in_u(surface.triangleCount(), 0);
  for (int t : valid.valid_triangles)
    in_u[static_cast<std::size_t>(t)] = 1;
  std::vector<int> rim;
  for (int t : valid.valid_triangles) {
    for (int n : surface.adjacency().neighbours(static_cast<std::size_t>(t))) {
      if (n == MeshAdjacency::kNoNeighbour || in_u[static_cast<std::size_t>(n)] == 0) {
        rim.push_back(t);
        break;
      }
    }
  }
  return rim;
}

GuaranteeReport checkGuarantee(const Plan& nominal, const ValidInsertionSurface& valid,
                               const InsertionSurface& surface, const ClearanceField& oracle,
                               const NeedleParameters& needle,
                               const GuaranteeCheckOptions& options) {
  if (valid.valid_triangles.empty() || nominal.empty() || options.samples <= 0)
    return GuaranteeReport{};
  return checkWitnesses(nominal, drawStartPoints(valid, surface, options), surface, oracle, needle,
                        options);
}

GuaranteeReport checkWitnesses(const Plan& nominal, std::vector<WitnessSample> samples,
                               const InsertionSurface& surface, const ClearanceField& oracle,
                               const NeedleParameters& needle,
                               const GuaranteeCheckOptions& options) {
  if (nominal.empty() || samples.empty())
    return GuaranteeReport{};
  const WitnessSearch search(nominal, surface, oracle, needle, options);
  const bool headings = options.heading_error_deg > 0.0 && options.certified_heading;
  Random random(Random::derive(options.seed, 1));
  for (WitnessSample& sample : samples) {
    search.findWitness(sample);
    if (headings)
      search.findHeadingWitnesses(sample, options, random);
  }
  return summarise(std::move(samples));
}

Eigen::Vector3d arcToTargetHeading(const Plan& nominal, const Eigen::Vector3d& point) {
  const Eigen::Vector3d target_heading = nominal.poseAt(nominal.totalLength()).heading();
  const Eigen::Vector3d chord = (nominal.target() - point).normalized();
  return (2.0 * target_heading.dot(chord) * chord - target_heading).normalized();
}

HeadingMonteCarloResult estimateHeadingRegion(
    const Plan& nominal, const ValidInsertionSurface& valid, const InsertionSurface& surface,
    const ClearanceField& oracle, const NeedleParameters& needle, double heading_error_deg,
    const GuaranteeCheckOptions& witness_options, const HeadingMonteCarloOptions& options) {
  HeadingMonteCarloResult result;
  if (nominal.empty() || valid.start_triangle < 0)
    return result;
  const auto start = std::chrono::steady_clock::now();
  const WitnessSearch search(nominal, surface, oracle, needle, witness_options);
  const double min_cosine =
      std::cos(degreesToRadians(witness_options.insertion.max_insertion_angle_deg)) - 1e-12;
  const double aiming_cosine =
      std::cos(degreesToRadians(witness_options.insertion.aiming_max_angle_deg)) - 1e-12;
  const double alpha = degreesToRadians(heading_error_deg);
  Random random(options.seed);
  const TriangleMesh& mesh = surface.mesh();
  const Eigen::Vector3d p1 = valid.insertion_point;
  const Eigen::Vector3d n1 = valid.insertion_normal.normalized();
  // Without a heading error: some witness from the point, as checkGuarantee seeks
  // one; with one: a witness from every heading tried about the reference.
  const auto passes = [&](int triangle, const Eigen::Vector3d& point) {
    ++result.points;
    if (!(alpha > 0.0)) {
      WitnessSample sample;
      sample.triangle = triangle;
      sample.point = point;
      search.findWitness(sample);
      ++result.headings;
      return sample.found;
    }
    const Eigen::Vector3d normal = surface.normal(triangle);
    const Eigen::Vector3d reference = arcToTargetHeading(nominal, point);
    if (reference.dot(witness_options.insertion.aimingAxis(triangle, normal)) < aiming_cosine)
      return false;
    const Eigen::Matrix3d frame = frameWithHeading(reference);
    for (int i = 0; i < std::max(1, options.headings); ++i) {
      const Eigen::Vector3d heading = sampleHeadingInCone(frame, alpha, i, random);
      ++result.headings;
      if (heading.dot(normal) < min_cosine ||
          !search.fromHeading(Pose(frameWithHeading(heading), point)))
        return false;
    }
    return true;
  };
  // The same breadth-first search over the wall as U's, each triangle judged at its
  // centroid.
  std::vector<char> visited(mesh.triangleCount(), 0);
  std::deque<int> queue{valid.start_triangle};
  visited[static_cast<std::size_t>(valid.start_triangle)] = 1;
  double radius = std::numeric_limits<double>::infinity();
  double extent = 0.0;
  while (!queue.empty()) {
    const int triangle = queue.front();
    queue.pop_front();
    const auto t = static_cast<std::size_t>(triangle);
    const Eigen::Vector3d centroid = mesh.centroid(t);
    const double distance = (projectOntoInsertionPlane(centroid, p1, n1) - p1).norm();
    if (!passes(triangle, centroid)) {
      radius = std::min(radius, distance);
      continue;
    }
    result.area_mm2 += mesh.area(t);
    extent = std::max(extent, distance + mesh.enclosingRadius(t));
    if (distance > options.max_radius_mm)
      continue;
    for (const int next : surface.adjacency().neighbours(t)) {
      if (next == MeshAdjacency::kNoNeighbour) {
        radius = std::min(radius, distance);
        continue;
      }
      if (visited[static_cast<std::size_t>(next)] == 0) {
        visited[static_cast<std::size_t>(next)] = 1;
        queue.push_back(next);
      }
    }
  }
  result.radius_mm = std::isfinite(radius) ? radius : extent;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace bullseye
