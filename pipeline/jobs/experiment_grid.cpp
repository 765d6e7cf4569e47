#include "jobs/experiment_grid.hpp"

#include <sstream>
#include <string>
#include <vector>

#include "errors.hpp"
#include "geometry/random.hpp"

namespace bullseye::pipeline {

std::vector<ExperimentVariant> parseExperimentVariants(const std::string& list) {
  std::vector<ExperimentVariant> variants;
  std::stringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    std::vector<std::string> parts;
    std::stringstream pieces(name);
    for (std::string part; std::getline(pieces, part, '-');)
      parts.push_back(part);
    // "ao-rrt" is the planner's other spelling; its dash is not a separator.
    if (parts.size() >= 2 && parts[0] == "ao" && parts[1] == "rrt") {
      parts[1] = "aorrt";
      parts.erase(parts.begin());
    }
    const auto malformed = [&] {
      return InputError("--variants: '" + name +
                        "' is not <planner>-<evaluator>[-<goal sampling>][-<connections>]"
                        "[-<region>] (e.g. rrt-funnel, rrt-funnel-potential, "
                        "rrt-funnel-uniform-tree or rrt-funnel-union)");
    };
    if (parts.size() < 2 || parts.size() > 5)
      throw malformed();
    ExperimentVariant v;
    v.name = name;
    try {
      v.planner = parsePlannerKind(parts[0]);
      for (std::size_t k = 2; k < parts.size(); ++k) {
        // Connections: "direct" adds the straight plans from the target, "tree" is the
        // paper's (only the trees connect to the wall).
        if ((parts[k] == "direct" || parts[k] == "tree") && !v.direct_connections)
          v.direct_connections = parts[k] == "direct";
        else if ((parts[k] == "single" || parts[k] == "union") && !v.region)
          v.region = parseRegionMode(parts[k]);
        else if (k == 2 && (parts[k] == "uniform" || parts[k] == "potential"))
          v.goal_sampling = parseGoalSampling(parts[k]);
        else if (k == 2)
          throw InputError("--variants: '" + name + "': '" + parts[k] +
                           "' is neither a goal sampling (uniform or potential), "
                           "connections (direct or tree) nor a region (single or union)");
        else
          throw malformed();
      }
    } catch (const std::invalid_argument& e) {
      throw InputError("--variants: " + std::string(e.what()));
    }
    v.evaluator = parseEvaluatorKind(parts[1]);
    variants.push_back(v);
  }
  if (variants.empty())
    throw InputError("--variants: no variant given");
  return variants;
}

ExperimentShard parseExperimentShard(const std::string& text) {
  const auto bad = [&]() -> ExperimentShard {
    throw InputError("--shard: '" + text + "' is not K/N with 1 <= K <= N <= 10000 (e.g. 2/4)");
  };
  const auto slash = text.find('/');
  const std::string k = text.substr(0, slash);
  const std::string n = slash == std::string::npos ? "" : text.substr(slash + 1);
  const auto digits = [](const std::string& d) {
    return !d.empty() && d.size() <= 5 && d.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(k) || !digits(n))
    return bad();
  ExperimentShard shard{std::stoi(k), std::stoi(n)};
  if (shard.index < 1 || shard.index > shard.count || shard.count > 10000)
    return bad();
  return shard;
}

namespace experiment_detail {

bool byIteration(const ExperimentOptions& options) {
  return options.max_iterations > 0;
}

std::vector<Job> everyJob(const ExperimentOptions& options, std::size_t target_count) {
  std::vector<Job> jobs;
  for (std::size_t v = 0; v < options.variants.size(); ++v) {
    for (std::size_t t = 0; t < target_count; ++t) {
      for (int r = 0; r < options.runs; ++r)
        jobs.push_back({v, t, r});
    }
  }
  return jobs;
}

int shardOf(std::size_t job, int shard_count) {
  return static_cast<int>(job % static_cast<std::size_t>(shard_count)) + 1;
}

std::vector<Job> shardJobs(const std::vector<Job>& jobs, const ExperimentShard& shard) {
  std::vector<Job> mine;
  for (std::size_t j = 0; j < jobs.size(); ++j)
    if (shardOf(j, shard.count) == shard.index)
      mine.push_back(jobs[j]);
  return mine;
}

std::uint64_t runSeed(std::uint64_t experiment_seed, const Job& j) {
  return Random::derive(Random::derive(experiment_seed, j.target),
                        static_cast<std::uint64_t>(j.run));
}

}  // namespace experiment_detail
}  // namespace bullseye::pipeline
