#pragma once

// The experiment's (variant, target, run) grid: which runs there are, which shard
// runs each, and the seed of each. A shard and the merge of all shards must agree
// on all of it, so it lives in one place.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "jobs/experiment.hpp"

namespace bullseye::pipeline::experiment_detail {

// One cell of the grid, as indices into ExperimentOptions::variants and the
// experiment's targets.
struct Job {
  std::size_t variant = 0;
  std::size_t target = 0;
  int run = 0;
};

// Whether a run stops after max_iterations (and runs.csv's grid counts
// iterations) rather than after budget_s.
bool byIteration(const ExperimentOptions& options);

// In variant, target, run order: the order ExperimentShard's "job j" counts in, so
// a shard and the merge number the same jobs alike.
std::vector<Job> everyJob(const ExperimentOptions& options, std::size_t target_count);

// The shard (1 .. shard_count) that runs the grid's job number `job`. Interleaved,
// so every shard gets a like share of each variant's (slow or fast) runs.
int shardOf(std::size_t job, int shard_count);

// The jobs of `jobs` (numbered by their place in it) that `shard` runs.
std::vector<Job> shardJobs(const std::vector<Job>& jobs, const ExperimentShard& shard);

// The same stream for every variant of a target and run: common random numbers,
// so that variants are compared on the same draws.
std::uint64_t runSeed(std::uint64_t experiment_seed, const Job& j);

}  // namespace bullseye::pipeline::experiment_detail
