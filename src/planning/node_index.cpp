#include "planning/node_index.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace bullseye {

namespace {
constexpr int kLeafSize = 8;

double boxDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                          const Eigen::Vector3d& hi) {
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).squaredNorm();
}
}  // namespace

void NodeIndex::insert(int id, const Eigen::Vector3d& position) {
  positions_.push_back(position);
  ids_.push_back(id);
  const std::size_t recent = positions_.size() - indexed_;
  if (recent >= 64 && recent * 4 >= indexed_)
    rebuild();
}

void NodeIndex::rebuild() {
  order_.resize(positions_.size());
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.clear();
  nodes_.reserve(2 * positions_.size() / kLeafSize + 2);
  build(0, static_cast<int>(order_.size()));
  indexed_ = positions_.size();
}

int NodeIndex::build(int begin, int end) {
  KdNode node;
  node.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  node.hi = -node.lo;
  for (int i = begin; i < end; ++i) {
    const Eigen::Vector3d& p =
        positions_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])];
    node.lo = node.lo.cwiseMin(p);
    node.hi = node.hi.cwiseMax(p);
  }
  node.begin = begin;
  node.end = end;
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (end - begin <= kLeafSize)
    return index;
  int axis = 0;
  (node.hi - node.lo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) {
                     const double pa = positions_[static_cast<std::size_t>(a)][axis];
                     const double pb = positions_[static_cast<std::size_t>(b)][axis];
                     return pa < pb || (pa == pb && a < b);  // ties by index: deterministic trees
                   });
  const int left = build(begin, mid);
  const int right = build(mid, end);
  nodes_[static_cast<std::size_t>(index)].left = left;
  nodes_[static_cast<std::size_t>(index)].right = right;
  return index;
}

void NodeIndex::consider(std::size_t k, Search& state) const {
  // Squared distances: no square root for the many points the bound rules out.
  if (state.budget == 0 || (positions_[k] - state.query).squaredNorm() >= state.bound_squared)
    return;
  --state.budget;
  const double d = state.metric(ids_[k]);
  if (d < state.best.distance || (d == state.best.distance && ids_[k] < state.best.id)) {
    state.best = {ids_[k], d};
    state.bound_squared = d * d;
  }
}

void NodeIndex::search(int index, Search& state) const {
  const KdNode& node = nodes_[static_cast<std::size_t>(index)];
  if (state.budget == 0 || boxDistanceSquared(state.query, node.lo, node.hi) >= state.bound_squared)
    return;
  if (node.left < 0) {
    for (int i = node.begin; i < node.end; ++i)
      consider(static_cast<std::size_t>(order_[static_cast<std::size_t>(i)]), state);
    return;
  }
  const KdNode& l = nodes_[static_cast<std::size_t>(node.left)];
  const KdNode& r = nodes_[static_cast<std::size_t>(node.right)];
  const bool left_first =
      boxDistanceSquared(state.query, l.lo, l.hi) <= boxDistanceSquared(state.query, r.lo, r.hi);
  search(left_first ? node.left : node.right, state);
  search(left_first ? node.right : node.left, state);
}

NodeIndex::Nearest NodeIndex::nearest(const Eigen::Vector3d& query, const Metric& metric,
                                      std::size_t max_evaluations) const {
  Search state{query, metric, max_evaluations, {}, std::numeric_limits<double>::infinity()};
  // Recent points first: they are few, and often the nearest to where the tree grows.
  for (std::size_t k = indexed_; k < positions_.size(); ++k)
    consider(k, state);
  if (!nodes_.empty())
    search(0, state);
  return state.best;
}

}  // namespace bullseye
