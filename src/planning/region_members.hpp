#pragma once

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "geometry/plan.hpp"
#include "robustness/landing_certificate.hpp"
#include "robustness/plan_evaluation.hpp"
#include "robustness/union_region.hpp"

namespace bullseye {

// How the anytime search treats the start region (issue 33). Single: each plan's own
// U and R, the paper's metric, and the goal samples near the best start. Union: the
// same plans, but the goal samples near the frontier of U* where R* is limited, so new
// plans grow the union where it is thinnest. Both report U* and R*.
enum class RegionMode { Single, Union };
RegionMode parseRegionMode(const std::string& name);  // "single" or "union"
std::string toString(RegionMode mode);

struct RegionOptions {
  RegionMode mode = RegionMode::Single;
  // Plans kept for U* (bounded memory). When the pool is full, the plan that adds
  // least goes first: one whose U does not touch the best plan's searched wall,
  // then the one with the fewest wall triangles no other kept plan's U covers, then
  // the lower score. The best plan is always kept.
  int max_members = 24;
  // The p_1 of this many best kept plans are tried as U*'s centre.
  int centres = 4;
  // In union mode, U* about the best start is searched again after this many plans
  // joined, and the planner aims at its frontier.
  int update_every = 8;
};

// The plans a search keeps for U*: each with its evaluation (U, R, its funnel) and a
// landing certificate of its funnel, best first (score, ties the earlier).
class RegionMembers {
 public:
  struct Member {
    Plan plan;
    PlanEvaluation evaluation;
    double score_mm = 0.0;
    long order = 0;  // which plan of the search it was
    bool overlaps_best = false;
    std::vector<int> triangles;                       // its U's triangles (valid or partly), sorted
    std::unique_ptr<LandingCertificate> certificate;  // of evaluation.funnel
  };

  explicit RegionMembers(RegionOptions options = {});

  // Offers a scored plan; a plan through an obstacle or with an empty U is never kept.
  // Returns true when it was kept.
  bool offer(const Plan& plan, const PlanEvaluation& evaluation, double score_mm);

  const std::vector<std::unique_ptr<Member>>& members() const { return members_; }
  // The kept plans as a union asks them (R and U of alpha = 0).
  std::vector<RegionMember> regionMembers() const;
  const RegionOptions& options() const { return options_; }
  bool empty() const { return members_.empty(); }
  // What keeping them cost: the time spent in offer() and the memory the kept plans'
  // evaluations, triangle lists and certificates hold now (bytes, their vectors'
  // capacities; certificates count their disc tables).
  double offerSeconds() const { return offer_seconds_; }
  std::size_t memoryBytes() const;

 private:
  void markOverlaps();
  // Triangles of `triangles` no kept plan but the one counted in covers.
  int uncovered(const std::vector<int>& triangles, int covered_by_self) const;
  void count(const Member& member, int step);

  RegionOptions options_;
  std::vector<std::unique_ptr<Member>> members_;
  std::vector<int> best_region_;           // the best member's visited triangles, sorted
  std::unordered_map<int, int> coverage_;  // triangle -> kept plans whose U covers it
  long offered_ = 0;
  double offer_seconds_ = 0.0;
};

}  // namespace bullseye
