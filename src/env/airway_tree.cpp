#include "env/airway_tree.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

#include "env/distance_field.hpp"
#include "env/grid_index_map.hpp"
#include "env/volume_ops.hpp"

namespace bullseye {

namespace {

struct Offset {
  int di, dj, dk;
  double mm;
};

std::vector<Offset> neighbourOffsets(const GridGeometry& grid) {
  std::vector<Offset> out;
  for (int dk = -1; dk <= 1; ++dk)
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di)
        if (di != 0 || dj != 0 || dk != 0)
          out.push_back(
              {di, dj, dk, grid.spacing.cwiseProduct(Eigen::Vector3d(di, dj, dk)).norm()});
  return out;
}

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b)
      parent_[std::max(a, b)] = std::min(a, b);  // the lower index is the root: deterministic
  }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace

int AirwayTree::nodeNear(const Eigen::Vector3d& ras, double max_mm) const {
  if (lumen_voxels.empty() || !ras.allFinite() || !(max_mm >= 0.0))
    return -1;
  const Eigen::Vector3d centre = GridIndexMap(grid).indexFromRas(ras);
  Eigen::Vector3i nearest_voxel;
  for (int a = 0; a < 3; ++a)
    nearest_voxel[a] = static_cast<int>(std::lround(centre[a]));
  const double finest = grid.spacing.minCoeff();
  int widest = 0;
  for (int a = 0; a < 3; ++a)
    widest = std::max(widest, static_cast<int>(std::ceil(max_mm / grid.spacing[a])) + 1);
  // Boxes of growing half-width h about the nearest voxel: every voxel outside one
  // lies more than (h + 0.5) x the finest spacing away, so a lumen voxel nearer than
  // that is the nearest (a wall point has one within a voxel or two).
  int best = -1;
  double best_squared = max_mm * max_mm;
  for (int h = 1;; h = std::min(2 * h, widest)) {
    Eigen::Vector3i lo, hi;
    for (int a = 0; a < 3; ++a) {
      const double reach = max_mm / grid.spacing[a];
      lo[a] = std::max({0, nearest_voxel[a] - h, static_cast<int>(std::floor(centre[a] - reach))});
      hi[a] = std::min(
          {grid.size[a] - 1, nearest_voxel[a] + h, static_cast<int>(std::ceil(centre[a] + reach))});
    }
    best = -1;
    best_squared = max_mm * max_mm;
    for (int k = lo.z(); k <= hi.z(); ++k)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int i = lo.x(); i <= hi.x(); ++i) {
          const std::size_t v = grid.linearIndex(i, j, k);
          const auto found = std::lower_bound(lumen_voxels.begin(), lumen_voxels.end(), v);
          if (found == lumen_voxels.end() || *found != v)
            continue;
          const double squared =
              (Eigen::Vector3d(i, j, k) - centre).cwiseProduct(grid.spacing).squaredNorm();
          if (squared <= best_squared && (best < 0 || squared < best_squared)) {
            best_squared = squared;
            best = lumen_nodes[static_cast<std::size_t>(found - lumen_voxels.begin())];
          }
        }
    const double outside = (h + 0.5) * finest;
    if ((best >= 0 && best_squared < outside * outside) || h >= widest)
      return best;
  }
}

int AirwayTree::maxGeneration() const {
  int deepest = 0;
  for (const AirwayBranch& b : branches)
    deepest = std::max(deepest, b.generation);
  return deepest;
}

AirwayTree extractAirwayTree(const LabelVolume& full, const AirwayTreeOptions& options) {
  validateVolume(full, "airway map");
  if (!(options.shell_mm > 0.0) || !(options.min_branch_length_mm >= 0.0))
    throw std::invalid_argument("airway tree: shell_mm must be > 0 and min_branch_length_mm >= 0");
  const auto bounds = nonZeroBounds(full);
  if (!bounds)
    throw std::invalid_argument("airway tree: the airway map has no lumen voxel");
  // The lumen's box and a voxel more (so that its wall is in it): the work is per voxel.
  const LabelVolume airways = cropVolume(full, bounds->first - Eigen::Vector3i::Ones(),
                                         bounds->second + Eigen::Vector3i::Ones());
  const GridGeometry& grid = airways.grid;
  AirwayTree tree;
  tree.grid = grid;
  const auto nx = static_cast<std::size_t>(grid.size.x());
  const auto ny = static_cast<std::size_t>(grid.size.y());
  const auto ijkOf = [&](std::size_t v) {
    return Eigen::Vector3i(static_cast<int>(v % nx), static_cast<int>((v / nx) % ny),
                           static_cast<int>(v / (nx * ny)));
  };
  const auto rasOf = [&](std::size_t v) { return grid.rasFromIndex(ijkOf(v).cast<double>()); };
  // Calls visit(w, step_mm) for each 26-neighbour w of voxel v inside the grid.
  const std::vector<Offset> steps = neighbourOffsets(grid);
  const auto forEachNeighbour = [&](std::size_t v, auto&& visit) {
    const Eigen::Vector3i c = ijkOf(v);
    for (const Offset& o : steps) {
      const int i = c.x() + o.di, j = c.y() + o.dj, k = c.z() + o.dk;
      if (grid.inBounds(i, j, k))
        visit(grid.linearIndex(i, j, k), o.mm);
    }
  };

  // The most superior lumen voxel: the top of the trachea, wherever the image cuts it.
  std::size_t top = airways.data.size();
  double top_z = -std::numeric_limits<double>::infinity();
  std::size_t lumen = 0;
  for (std::size_t v = 0; v < airways.data.size(); ++v) {
    if (airways.data[v] == 0)
      continue;
    ++lumen;
    const double z = rasOf(v).z();
    if (z > top_z) {
      top_z = z;
      top = v;
    }
  }
  if (lumen == 0)
    throw std::invalid_argument("airway tree: the airway map has no lumen voxel");

  // Geodesic distance through the lumen from the top slab of the trachea's component.
  const double longest_step = grid.spacing.norm();
  const double shell = std::max(options.shell_mm, longest_step);
  // Per voxel of the lumen's box: float distances and 32-bit slots keep the tree's
  // memory at about 13 bytes a voxel of that box.
  std::vector<float> distance(airways.data.size(), std::numeric_limits<float>::infinity());
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> front;
  {
    // The top voxel's component first (26-connected), to seed its whole top slab.
    std::vector<std::size_t> component{top};
    std::vector<std::uint8_t> seen(airways.data.size(), 0);
    seen[top] = 1;
    for (std::size_t q = 0; q < component.size(); ++q) {
      forEachNeighbour(component[q], [&](std::size_t w, double) {
        if (airways.data[w] != 0 && !seen[w]) {
          seen[w] = 1;
          component.push_back(w);
        }
      });
    }
    const double slab = grid.spacing.maxCoeff();
    for (std::size_t v : component) {
      if (rasOf(v).z() >= top_z - 0.5 * slab) {
        distance[v] = 0.0f;
        front.push({0.0, v});
      }
    }
    tree.disconnected_voxels = lumen - component.size();
  }
  while (!front.empty()) {
    const auto [d, v] = front.top();
    front.pop();
    if (d > distance[v])
      continue;
    forEachNeighbour(v, [&, d = d](std::size_t w, double step_mm) {
      // Compared as stored: a candidate that rounds to the distance held is no gain.
      const auto candidate = static_cast<float>(d + step_mm);
      if (airways.data[w] == 0 || !(candidate < distance[w]))
        return;
      distance[w] = candidate;
      front.push({candidate, w});
    });
  }

  // Shell pieces: 26-connected voxels of one shell.
  std::vector<std::size_t> traced;
  for (std::size_t v = 0; v < distance.size(); ++v)
    if (std::isfinite(distance[v]))
      traced.push_back(v);
  tree.traced_voxels = traced.size();
  const auto shellOf = [&](std::size_t v) {
    return static_cast<long>(std::floor(distance[v] / shell));
  };
  constexpr std::uint32_t kNoSlot = std::numeric_limits<std::uint32_t>::max();
  if (traced.size() >= kNoSlot)
    throw std::invalid_argument("airway tree: more lumen voxels than it can index");
  std::vector<std::uint32_t> slot(airways.data.size(), kNoSlot);
  for (std::size_t s = 0; s < traced.size(); ++s)
    slot[traced[s]] = static_cast<std::uint32_t>(s);
  UnionFind pieces(traced.size());
  for (std::size_t s = 0; s < traced.size(); ++s) {
    forEachNeighbour(traced[s], [&](std::size_t w, double) {
      const std::uint32_t t = slot[w];
      if (t != kNoSlot && t > s && shellOf(traced[t]) == shellOf(traced[s]))
        pieces.unite(s, t);
    });
  }
  // Nodes in shell order (then by first voxel): parents before children.
  std::map<std::pair<long, std::size_t>, std::size_t> order;  // (shell, root slot) -> root
  for (std::size_t s = 0; s < traced.size(); ++s) {
    const std::size_t root = pieces.find(s);
    order.emplace(std::make_pair(shellOf(traced[root]), root), root);
  }
  std::vector<std::int32_t> node_of_root(traced.size(), -1);
  for (const auto& [key, root] : order) {
    node_of_root[root] = static_cast<std::int32_t>(tree.nodes.size());
    tree.nodes.emplace_back();
  }
  std::vector<std::int32_t> node_of(traced.size());
  for (std::size_t s = 0; s < traced.size(); ++s)
    node_of[s] = node_of_root[pieces.find(s)];

  // Each piece's centroid, radius (the lumen's distance to its wall) and start.
  LabelVolume outside(grid, 0);
  for (std::size_t v = 0; v < airways.data.size(); ++v)
    outside.data[v] = airways.data[v] == 0 ? 1 : 0;
  const ScalarVolume to_wall = euclideanDistanceTransform(outside);
  std::vector<Eigen::Vector3d> sum(tree.nodes.size(), Eigen::Vector3d::Zero());
  for (AirwayNode& n : tree.nodes)
    n.path_mm = std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < traced.size(); ++s) {
    AirwayNode& n = tree.nodes[static_cast<std::size_t>(node_of[s])];
    sum[static_cast<std::size_t>(node_of[s])] += rasOf(traced[s]);
    ++n.voxels;
    n.radius_mm = std::max(n.radius_mm, static_cast<double>(to_wall.data[traced[s]]));
    n.path_mm = std::min(n.path_mm, static_cast<double>(distance[traced[s]]));
    n.far_mm = std::max(n.far_mm, static_cast<double>(distance[traced[s]]));
  }
  // The wall lies between a lumen voxel's centre and the nearest outside one's: the
  // free radius is the distance between them less half the finest spacing (about the
  // tube's radius, and on the safe side for a scope that must fit).
  const double half_voxel = 0.5 * grid.spacing.minCoeff();
  for (std::size_t n = 0; n < tree.nodes.size(); ++n) {
    tree.nodes[n].ras = sum[n] / static_cast<double>(tree.nodes[n].voxels);
    tree.nodes[n].radius_mm = std::max(0.0, tree.nodes[n].radius_mm - half_voxel);
  }

  // Each piece's parent: the piece of the nearest earlier shell it touches, most
  // touching voxel pairs first, then the lower node.
  std::vector<std::map<std::int32_t, std::size_t>> touches(tree.nodes.size());
  for (std::size_t s = 0; s < traced.size(); ++s) {
    forEachNeighbour(traced[s], [&](std::size_t w, double) {
      const std::uint32_t t = slot[w];
      if (t != kNoSlot && shellOf(traced[t]) < shellOf(traced[s]))
        ++touches[static_cast<std::size_t>(node_of[s])][node_of[t]];
    });
  }
  for (std::size_t n = 0; n < tree.nodes.size(); ++n) {
    long best_shell = std::numeric_limits<long>::min();
    std::size_t best_count = 0;
    for (const auto& [other, count] : touches[n]) {
      const long other_shell = static_cast<long>(
          std::floor(tree.nodes[static_cast<std::size_t>(other)].path_mm / shell));
      if (other_shell > best_shell || (other_shell == best_shell && count > best_count)) {
        best_shell = other_shell;
        best_count = count;
        tree.nodes[n].parent = other;
      }
    }
  }

  // How far each subtree reaches beyond its node (children come after parents).
  std::vector<std::vector<int>> children(tree.nodes.size());
  for (std::size_t n = 0; n < tree.nodes.size(); ++n)
    if (tree.nodes[n].parent >= 0)
      children[static_cast<std::size_t>(tree.nodes[n].parent)].push_back(static_cast<int>(n));
  std::vector<double> reach(tree.nodes.size(), 0.0);
  for (std::size_t n = tree.nodes.size(); n-- > 0;)
    for (int c : children[n]) {
      const auto child = static_cast<std::size_t>(c);
      reach[n] =
          std::max(reach[n], reach[child] + tree.nodes[child].path_mm - tree.nodes[n].path_mm);
    }

  // Branches: the trachea holds the roots; at a node where two or more children reach
  // at least min_branch_length_mm, each of those starts a branch one generation deeper,
  // and the others (spurs, leaks) stay on the parent's branch.
  for (std::size_t n = 0; n < tree.nodes.size(); ++n) {
    AirwayNode& node = tree.nodes[n];
    if (node.parent < 0) {
      if (tree.branches.empty())
        tree.branches.emplace_back();
      node.branch = 0;
    }
    const auto significant = [&](int c) {
      const auto child = static_cast<std::size_t>(c);
      return reach[child] + tree.nodes[child].path_mm - node.path_mm >=
             options.min_branch_length_mm;
    };
    const auto forks = std::count_if(children[n].begin(), children[n].end(), significant);
    for (int c : children[n]) {
      AirwayNode& child = tree.nodes[static_cast<std::size_t>(c)];
      if (forks >= 2 && significant(c)) {
        AirwayBranch branch;
        branch.parent = node.branch;
        branch.generation = tree.branches[static_cast<std::size_t>(node.branch)].generation + 1;
        child.branch = static_cast<int>(tree.branches.size());
        tree.branches[static_cast<std::size_t>(node.branch)].children.push_back(child.branch);
        tree.branches.push_back(std::move(branch));
      } else {
        child.branch = node.branch;
      }
    }
  }
  for (std::size_t n = 0; n < tree.nodes.size(); ++n) {
    const AirwayNode& node = tree.nodes[n];
    AirwayBranch& branch = tree.branches[static_cast<std::size_t>(node.branch)];
    if (branch.nodes.empty()) {
      branch.min_radius_mm = std::numeric_limits<double>::infinity();
      // Measured along the front from the parent's node, where the branch leaves it.
      branch.length_mm =
          -(node.parent >= 0 ? tree.nodes[static_cast<std::size_t>(node.parent)].path_mm : 0.0);
    }
    // The narrowest lumen on the way, not the rounded end of a terminal branch: only
    // pieces the tree goes on from by at least their own radius.
    if (reach[n] >= node.radius_mm)
      branch.min_radius_mm = std::min(branch.min_radius_mm, node.radius_mm);
    branch.nodes.push_back(static_cast<int>(n));
  }
  for (AirwayBranch& branch : tree.branches) {
    double deepest = 0.0;
    double narrowest = std::numeric_limits<double>::infinity();
    for (int n : branch.nodes) {
      deepest = std::max(deepest, tree.nodes[static_cast<std::size_t>(n)].far_mm);
      narrowest = std::min(narrowest, tree.nodes[static_cast<std::size_t>(n)].radius_mm);
    }
    branch.length_mm += deepest;
    if (!std::isfinite(branch.min_radius_mm))  // a branch no longer than its radius
      branch.min_radius_mm = narrowest;
  }
  tree.lumen_voxels = traced;
  tree.lumen_nodes = node_of;
  return tree;
}

}  // namespace bullseye
