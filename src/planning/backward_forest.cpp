#include "planning/backward_forest.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "env/wall_potential.hpp"
#include "geometry/angles.hpp"
#include "geometry/frames.hpp"

namespace bullseye {

namespace {

// Nodes examined per nearest-node query. Most nodes near a sample cannot reach it
// (it lies behind them or needs a tighter arc); without a cap a dense forest turns
// every query into a scan of all nodes.
constexpr std::size_t kMaxNearestEvaluations = 96;

}  // namespace

BackwardForest::BackwardForest(const PlanningProblem& problem, const PlannerOptions& options)
    : problem_(problem), options_(options), random_(options.seed) {
  if (!problem_.environment || !problem_.environment->clearance || !problem_.environment->surface) {
    throw std::invalid_argument("planning problem needs an environment with clearance and surface");
  }
  if (!(options.goal_bias >= 0.0 && options.goal_bias <= 1.0)) {
    throw std::invalid_argument("planner goal_bias must be in [0, 1] (got " +
                                std::to_string(options.goal_bias) + ")");
  }
  if (!(options.new_tree_probability >= 0.0 && options.new_tree_probability <= 1.0)) {
    throw std::invalid_argument("planner new_tree_probability must be in [0, 1] (got " +
                                std::to_string(options.new_tree_probability) + ")");
  }
  if (!(options.max_step_mm > 0.0))
    throw std::invalid_argument("planner max_step_mm must be positive (got " +
                                std::to_string(options.max_step_mm) + ")");

  const Environment& env = *problem_.environment;
  if (!env.isFree(problem_.target)) {
    feasibility_ = PlannerStatus::InvalidTarget;
    return;
  }
  const double reach = env.needle.max_length_mm;
  std::vector<int> reachable = env.surface->trianglesWithin(problem_.target, reach);
  if (!problem_.goal_triangles.empty()) {
    std::vector<int> goals = problem_.goal_triangles;
    std::sort(goals.begin(), goals.end());
    std::vector<int> both;
    std::set_intersection(reachable.begin(), reachable.end(), goals.begin(), goals.end(),
                          std::back_inserter(both));
    reachable = std::move(both);
    restricted_goals_ = true;
  }
  if (reachable.empty()) {
    feasibility_ = PlannerStatus::Unreachable;
    return;
  }
  // Workspace samples: the box around the target that the needle can span, cut to
  // the part of it where the reachable surface lies (plus the needle's reach past it
  // would leave the lung), so samples are not wasted on empty space.
  Eigen::Vector3d lo = problem_.target;
  Eigen::Vector3d hi = problem_.target;
  const TriangleMesh& mesh = env.surface->mesh();
  for (int t : reachable) {
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.corner(static_cast<std::size_t>(t), k));
      hi = hi.cwiseMax(mesh.corner(static_cast<std::size_t>(t), k));
    }
  }
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(10.0);
  sample_lo_ = (lo - margin).cwiseMax(problem_.target - Eigen::Vector3d::Constant(reach));
  sample_hi_ = (hi + margin).cwiseMin(problem_.target + Eigen::Vector3d::Constant(reach));
  if (restricted_goals_) {
    Eigen::Vector3d glo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d ghi = -glo;
    for (int t : reachable) {
      for (int k = 0; k < 3; ++k) {
        glo = glo.cwiseMin(mesh.corner(static_cast<std::size_t>(t), k));
        ghi = ghi.cwiseMax(mesh.corner(static_cast<std::size_t>(t), k));
      }
    }
    goal_centre_ = 0.5 * (glo + ghi);
    goal_radius_ = 0.5 * (ghi - glo).norm();
  }
  reachable_ = std::move(reachable);
  if (options_.goal_sampling == GoalSampling::Potential) {
    potential_ = problem_.wall_potential
                     ? problem_.wall_potential
                     : std::make_shared<const std::vector<double>>(wallPotential(env, 1));
    if (potential_->size() != env.surface->triangleCount())
      throw std::invalid_argument("planning problem's wall potential has " +
                                  std::to_string(potential_->size()) + " values for " +
                                  std::to_string(env.surface->triangleCount()) + " triangles");
  }
  aimGoalSamples();
}

bool BackwardForest::mayBeatFloor(int triangle) const {
  if (!potential_ || robustness_floor_ <= 0.0)
    return true;
  return kPotentialOvershoot * (*potential_)[static_cast<std::size_t>(triangle)] >
         robustness_floor_;
}

bool BackwardForest::onGoal(int triangle) const {
  return !restricted_goals_ || std::binary_search(reachable_.begin(), reachable_.end(), triangle);
}

void BackwardForest::aimGoalSamples() {
  const TriangleMesh& mesh = environment().surface->mesh();
  if (!potential_) {
    reachable_surface_.emplace(mesh, reachable_);
    return;
  }
  std::vector<int> kept;
  std::vector<double> weights;
  for (int t : reachable_) {
    const double potential = (*potential_)[static_cast<std::size_t>(t)];
    if (kPotentialOvershoot * potential > robustness_floor_) {
      kept.push_back(t);
      // By the area of the funnel's disc the wall could hold at the start.
      weights.push_back(potential * potential);
    }
  }
  if (!kept.empty())
    reachable_surface_.emplace(mesh, std::move(kept), weights);
  else if (!reachable_surface_)  // no wall has any potential: the paper's sampling
    reachable_surface_.emplace(mesh, reachable_);
  // Otherwise nothing within reach may beat the best R: keep aiming where it was found.
}

void BackwardForest::raiseRobustnessFloor(double radius_mm) {
  if (!potential_ || !(radius_mm > robustness_floor_))
    return;
  robustness_floor_ = radius_mm;
  aimGoalSamples();
}

void BackwardForest::aimNearBest(const Eigen::Vector3d& start, double radius_mm) {
  if (!options_.direct_connections)
    return;
  const std::vector<int> around =
      environment().surface->trianglesWithin(start, std::max(radius_mm, kNearBestMinMm));
  std::vector<int> goals;  // both lists are sorted
  std::set_intersection(around.begin(), around.end(), reachable_.begin(), reachable_.end(),
                        std::back_inserter(goals));
  if (goals.empty())
    near_best_.reset();
  else
    near_best_.emplace(environment().surface->mesh(), std::move(goals));
}

void BackwardForest::addNode(const Node& node) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  index_.insert(id, node.pose.position);
  statistics_.nodes = static_cast<long>(nodes_.size());
}

void BackwardForest::addRoot() {
  Node root;
  root.pose = Pose(frameWithHeading(random_.unitVector()), problem_.target);
  root.tree = static_cast<int>(trees_);
  addNode(root);
  ++trees_;
  statistics_.trees = trees_;
}

BackwardForest::Sample BackwardForest::drawSample() {
  if (random_.chance(options_.goal_bias))
    return {reachable_surface_->draw(random_).point, true};
  Eigen::Vector3d p;
  for (int axis = 0; axis < 3; ++axis)
    p[axis] = random_.uniform(sample_lo_[axis], sample_hi_[axis]);
  return {p, false};
}

std::optional<BackwardForest::Candidate> BackwardForest::nearest(const Eigen::Vector3d& point,
                                                                 const Metric& metric) const {
  const double min_radius = environment().needle.min_radius_mm;
  const double max_length = maxLength();
  const NodeIndex::Nearest found = index_.nearest(
      point,
      [&](int id) {
        const Node& node = nodes_[static_cast<std::size_t>(id)];
        if (node.cost >= max_length || !canSteerTo(node.pose, point, min_radius))
          return std::numeric_limits<double>::infinity();
        const SteeringArc arc = steerToPoint(node.pose, point);
        if (!arc.feasible(min_radius) || arc.length <= 1e-9)
          return std::numeric_limits<double>::infinity();
        return metric(node, arc);
      },
      kMaxNearestEvaluations);
  if (found.id < 0 || !std::isfinite(found.distance))
    return std::nullopt;
  const Node& node = nodes_[static_cast<std::size_t>(found.id)];
  return Candidate{found.id, steerToPoint(node.pose, point)};
}

std::optional<FoundPlan> BackwardForest::extend(const Candidate& candidate, double length) {
  return extendFrom(nodes_[static_cast<std::size_t>(candidate.node)], candidate.node, candidate.arc,
                    length);
}

std::optional<FoundPlan> BackwardForest::connectStraightFromTarget(const Eigen::Vector3d& point) {
  const Eigen::Vector3d direction = point - problem_.target;
  const double distance = direction.norm();
  if (distance <= 1e-9 || distance > maxLength())
    return std::nullopt;
  ++statistics_.direct_attempts;
  Node root;  // a root that joins no tree: it is not added to the forest
  root.pose = Pose(frameWithHeading(direction), problem_.target);
  root.tree = -1;
  SteeringArc straight;
  straight.length = distance;
  straight.ahead = true;
  return extendFrom(root, -1, straight, distance + 0.5);
}

std::optional<FoundPlan> BackwardForest::extendFrom(const Node& from, int from_id,
                                                    const SteeringArc& steering, double length) {
  const Environment& env = environment();
  const Candidate candidate{from_id, steering};
  const double remaining = maxLength() - from.cost;
  length = std::min(length, remaining);
  if (length <= 1e-9)
    return std::nullopt;
  const Arc arc = candidate.arc.fromPose(from.pose);
  const double step = env.checkStep();
  const auto steps = static_cast<long>(std::ceil(length / step));
  Eigen::Vector3d previous = from.pose.position;
  double previous_s = 0.0;
  for (long j = 1; j <= steps; ++j) {
    const double s = std::min(length, static_cast<double>(j) * step);
    const Eigen::Vector3d p = arc.positionAt(s);
    if (const auto hit = env.surface->firstHit(previous, p)) {
      // The chord crossed the wall; find the crossing on the arc itself by bisection
      // on the side of the hit triangle's plane.
      const Eigen::Vector3d n = env.surface->normal(hit->triangle);
      const Eigen::Vector3d on_plane =
          env.surface->mesh().corner(static_cast<std::size_t>(hit->triangle), 0);
      double lo = previous_s;
      double hi = s;
      const double side_lo = (arc.positionAt(lo) - on_plane).dot(n);
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (((arc.positionAt(mid) - on_plane).dot(n) > 0.0) == (side_lo > 0.0) ? lo : hi) = mid;
      }
      const double s_hit = 0.5 * (lo + hi);
      const Eigen::Vector3d insertion_heading = -arc.tangentAt(s_hit);
      if (!problem_.insertion.admitsNominal(insertion_heading, hit->triangle, n)) {
        // From the wrong side, too obliquely, or outside the aiming cone.
        ++statistics_.collision_rejections;
        return std::nullopt;
      }
      FoundPlan found;
      found.plan = from_id >= 0 ? planTo(candidate.node, candidate.arc, s_hit)
                                : Plan({Arc{from.pose, kStraight, s_hit, 0.0}}).reversed();
      found.surface_triangle = hit->triangle;
      found.tree = from.tree;
      ++statistics_.plans;
      return found;
    }
    if (!env.isFree(p)) {
      ++statistics_.collision_rejections;
      return std::nullopt;
    }
    previous = p;
    previous_s = s;
  }
  if (from_id < 0)
    return std::nullopt;
  Node node;
  node.pose = arc.poseAt(length);
  node.parent = candidate.node;
  node.arc = candidate.arc;
  node.arc.length = length;
  node.cost = from.cost + length;
  node.tree = from.tree;
  // Prune what can no longer reach the surface within the needle length.
  const double to_goal =
      restricted_goals_ ? std::max(0.0, (node.pose.position - goal_centre_).norm() - goal_radius_)
                        : env.surface->closestPoint(node.pose.position).distance;
  if (node.cost + to_goal > maxLength()) {
    ++statistics_.pruned;
    return std::nullopt;
  }
  addNode(node);
  return std::nullopt;
}

PlannerStatus BackwardForest::grow(const Termination& termination,
                                   const std::function<Metric()>& make_metric,
                                   const Acceptance& accept,
                                   const NeedlePlanner::PlanCallback& on_plan,
                                   PlannerStatistics& statistics) {
  if (feasibility_ != PlannerStatus::Found)
    return feasibility_;
  long iteration = statistics.iterations;
  long reported = statistics.plans;
  for (; !termination.reached(iteration); ++iteration) {
    if (trees_ == 0 || random_.chance(options_.new_tree_probability))
      addRoot();
    const Sample sample = drawSample();
    const auto report = [&](std::optional<FoundPlan> found) {
      if (!found)
        return;
      if (!mayBeatFloor(found->surface_triangle) || !onGoal(found->surface_triangle)) {
        ++statistics_.skipped_plans;
        return;
      }
      if (!accept(*found))
        return;
      found->iteration = iteration;
      found->seconds = termination.elapsedSeconds();
      ++reported;
      if (found->tree < 0)
        ++statistics_.direct_plans;
      on_plan(*found);
    };
    if (sample.on_surface && options_.direct_connections) {
      report(connectStraightFromTarget(sample.point));
      if (near_best_)
        report(connectStraightFromTarget(near_best_->draw(random_).point));
    }
    const auto candidate = nearest(sample.point, make_metric());
    if (!candidate)
      continue;
    // A surface sample is connected in one go: the arc ends on the wall.
    const double length = sample.on_surface ? candidate->arc.length + 0.5 : options_.max_step_mm;
    report(extend(*candidate, length));
  }
  statistics = statistics_;
  statistics.iterations = iteration;
  statistics.plans = reported;
  return reported > 0 ? PlannerStatus::Found : PlannerStatus::Timeout;
}

Plan BackwardForest::planTo(int node, const SteeringArc& last, double length) const {
  std::vector<Arc> backward;
  backward.push_back(
      Arc{nodes_[static_cast<std::size_t>(node)].pose, last.radius, length, last.gamma});
  for (int id = node; nodes_[static_cast<std::size_t>(id)].parent >= 0;
       id = nodes_[static_cast<std::size_t>(id)].parent) {
    const Node& n = nodes_[static_cast<std::size_t>(id)];
    const Node& parent = nodes_[static_cast<std::size_t>(n.parent)];
    backward.push_back(Arc{parent.pose, n.arc.radius, n.arc.length, n.arc.gamma});
  }
  std::reverse(backward.begin(), backward.end());  // root (target) first
  return Plan(std::move(backward)).reversed();     // insertion first
}

}  // namespace bullseye
