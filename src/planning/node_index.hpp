#pragma once

#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace bullseye {

// Nearest-node search for a growing tree under any metric bounded below by the
// Euclidean distance (a steering arc is never shorter than its chord). A static
// k-d tree over most points plus a short list of recent ones, rebuilt when the list
// grows to a quarter of the tree: inserts are amortised O(log n), queries are exact
// branch-and-bound. Not thread-safe; one per planner.
class NodeIndex {
 public:
  // metric(id) returns the distance to the query, or +infinity when id cannot reach it.
  using Metric = std::function<double(int id)>;

  void insert(int id, const Eigen::Vector3d& position);
  std::size_t size() const { return positions_.size(); }

  struct Nearest {
    int id = -1;
    double distance = std::numeric_limits<double>::infinity();
  };
  // Exact unless `max_evaluations` is reached first: then the best of the points
  // examined so far, which are visited nearest-box first (an approximate nearest, as
  // RRTs commonly use; still deterministic).
  Nearest nearest(const Eigen::Vector3d& query, const Metric& metric,
                  std::size_t max_evaluations = std::numeric_limits<std::size_t>::max()) const;

 private:
  struct KdNode {
    Eigen::Vector3d lo;
    Eigen::Vector3d hi;
    int begin = 0;  // range in order_ for leaves
    int end = 0;
    int left = -1;
    int right = -1;
  };
  void rebuild();
  int build(int begin, int end);
  struct Search {
    const Eigen::Vector3d& query;
    const Metric& metric;
    std::size_t budget;
    Nearest best;
    double bound_squared;  // best.distance squared
  };
  void search(int node, Search& state) const;
  void consider(std::size_t k, Search& state) const;

  std::vector<Eigen::Vector3d> positions_;  // by insertion order
  std::vector<int> ids_;
  std::vector<int> order_;  // indices into positions_, k-d tree order
  std::vector<KdNode> nodes_;
  std::size_t indexed_ = 0;  // positions_[0, indexed_) are in the tree
};

}  // namespace bullseye
