#include "planning/region_members.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace bullseye {

RegionMode parseRegionMode(const std::string& name) {
  if (name == "single")
    return RegionMode::Single;
  if (name == "union")
    return RegionMode::Union;
  throw std::invalid_argument("region must be single or union (got \"" + name + "\")");
}

std::string toString(RegionMode mode) {
  return mode == RegionMode::Union ? "union" : "single";
}

RegionMembers::RegionMembers(RegionOptions options) : options_(options) {
  if (options_.max_members < 1)
    throw std::invalid_argument("region max_members must be at least 1");
  if (options_.centres < 1)
    throw std::invalid_argument("region centres must be at least 1");
  if (options_.update_every < 1)
    throw std::invalid_argument("region update_every must be at least 1");
}

namespace {

std::vector<int> visitedTriangles(const ValidInsertionSurface& u) {
  std::vector<int> visited = u.valid_triangles;
  visited.insert(visited.end(), u.partial_triangles.begin(), u.partial_triangles.end());
  visited.insert(visited.end(), u.rejected_triangles.begin(), u.rejected_triangles.end());
  std::sort(visited.begin(), visited.end());
  return visited;
}

bool overlaps(const ValidInsertionSurface& u, const std::vector<int>& sorted_region) {
  const auto in = [&](int t) {
    return std::binary_search(sorted_region.begin(), sorted_region.end(), t);
  };
  return std::any_of(u.valid_triangles.begin(), u.valid_triangles.end(), in) ||
         std::any_of(u.partial_triangles.begin(), u.partial_triangles.end(), in);
}

std::vector<int> coveredTriangles(const ValidInsertionSurface& u) {
  std::vector<int> covered = u.valid_triangles;
  covered.insert(covered.end(), u.partial_triangles.begin(), u.partial_triangles.end());
  std::sort(covered.begin(), covered.end());
  return covered;
}

// What a plan adds to the pool, for the order in which plans go when it is full.
struct Contribution {
  bool overlaps_best = false;
  int uncovered = 0;
  double score_mm = 0.0;
  long order = 0;
  // Goes first: not touching the best's region, then covering less that nobody
  // else covers, then the lower score, then the later.
  bool weakerThan(const Contribution& other) const {
    if (overlaps_best != other.overlaps_best)
      return !overlaps_best;
    if (uncovered != other.uncovered)
      return uncovered < other.uncovered;
    if (score_mm != other.score_mm)
      return score_mm < other.score_mm;
    return order > other.order;
  }
};

}  // namespace

int RegionMembers::uncovered(const std::vector<int>& triangles, int covered_by_self) const {
  int count = 0;
  for (const int t : triangles) {
    const auto it = coverage_.find(t);
    count += (it == coverage_.end() ? 0 : it->second) <= covered_by_self ? 1 : 0;
  }
  return count;
}

void RegionMembers::count(const Member& member, int step) {
  for (const int t : member.triangles) {
    int& c = coverage_[t];
    c += step;
    if (c == 0)
      coverage_.erase(t);
  }
}

void RegionMembers::markOverlaps() {
  best_region_ = visitedTriangles(members_.front()->evaluation.surface);
  for (const auto& member : members_)
    member->overlaps_best = overlaps(member->evaluation.surface, best_region_);
}

namespace {

template <typename T>
std::size_t bytesOf(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

std::size_t bytesOf(const ValidInsertionSurface& u) {
  return bytesOf(u.valid_triangles) + bytesOf(u.boundary_distance_mm) +
         bytesOf(u.triangle_members) + bytesOf(u.partial_triangles) + bytesOf(u.valid_pieces) +
         bytesOf(u.rejected_triangles) + bytesOf(u.open_edges);
}

}  // namespace

std::size_t RegionMembers::memoryBytes() const {
  std::size_t bytes = bytesOf(members_) + coverage_.size() * 2 * sizeof(int) * 2;
  for (const auto& m : members_) {
    const PlanEvaluation& e = m->evaluation;
    bytes += sizeof(Member) + bytesOf(m->plan.sections()) + bytesOf(m->triangles) +
             bytesOf(e.funnel.samples) + bytesOf(e.surface);
    for (const HeadingRobustness& h : e.heading)
      bytes += sizeof(h) + bytesOf(h.surface);
    // A landing certificate keeps one entry per disc.
    bytes +=
        sizeof(LandingCertificate) + e.funnel.samples.size() * sizeof(LandingCertificate::Disc);
  }
  return bytes;
}

bool RegionMembers::offer(const Plan& plan, const PlanEvaluation& evaluation, double score_mm) {
  const auto started = std::chrono::steady_clock::now();
  struct Timed {
    std::chrono::steady_clock::time_point started;
    double& total;
    ~Timed() {
      total += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    }
  } timed{started, offer_seconds_};
  const long order = offered_++;
  if (evaluation.funnel.plan_collides || evaluation.surface.empty() ||
      evaluation.funnel.samples.empty())
    return false;
  const bool best = members_.empty() || score_mm > members_.front()->score_mm;
  std::vector<int> triangles = coveredTriangles(evaluation.surface);
  const Contribution offered{best || overlaps(evaluation.surface, best_region_),
                             uncovered(triangles, 0), score_mm, order};
  if (static_cast<int>(members_.size()) >= options_.max_members) {
    // The weakest member, never the best (the front, unless this plan beats it).
    const auto contribution = [&](const Member& m) {
      return Contribution{m.overlaps_best, uncovered(m.triangles, 1), m.score_mm, m.order};
    };
    auto weakest = members_.end();
    Contribution weakest_contribution;
    for (auto it = members_.begin() + (best ? 0 : 1); it != members_.end(); ++it) {
      const Contribution c = contribution(**it);
      if (weakest == members_.end() || c.weakerThan(weakest_contribution)) {
        weakest = it;
        weakest_contribution = c;
      }
    }
    if (weakest == members_.end() || !(best || weakest_contribution.weakerThan(offered)))
      return false;
    count(**weakest, -1);
    members_.erase(weakest);
  }
  auto member = std::make_unique<Member>();
  member->plan = plan;
  member->evaluation = evaluation;
  member->score_mm = score_mm;
  member->order = order;
  member->overlaps_best = offered.overlaps_best;
  member->triangles = std::move(triangles);
  count(*member, 1);
  member->certificate = std::make_unique<LandingCertificate>(member->evaluation.funnel);
  const auto position = std::find_if(members_.begin(), members_.end(), [&](const auto& m) {
    return m->score_mm < score_mm;  // ties: the earlier stays first
  });
  members_.insert(position, std::move(member));
  if (best)
    markOverlaps();
  return true;
}

std::vector<RegionMember> RegionMembers::regionMembers() const {
  std::vector<RegionMember> out;
  out.reserve(members_.size());
  for (const auto& m : members_)
    out.push_back(
        {{m->certificate.get(), nullptr}, &m->evaluation.surface, m->evaluation.radius.radius_mm});
  return out;
}

}  // namespace bullseye
