#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "ingest/environment_builder.hpp"

namespace bullseye::cli {

// --cache-dir, --no-cache and --cache-limit for every command that builds an
// environment (docs/environment-cache.md). The cache is on by default, in
// $XDG_CACHE_HOME/bullseye/environments (else ~/.cache/bullseye/environments).
class CacheFlags {
 public:
  void add(CLI::App& command);
  // Sets the cache folder and limit of `options` (left off by --no-cache, or when no
  // default folder exists).
  void apply(pipeline::EnvironmentBuildOptions& options) const;
  pipeline::EnvironmentBuildOptions options() const {
    pipeline::EnvironmentBuildOptions o;
    apply(o);
    return o;
  }

 private:
  std::string dir_;
  bool off_ = false;
  double limit_gb_ = 4.0;
};

// One line on stderr when the cache replaced a damaged entry or could not store one:
// the run goes on, the user learns why the next one is not faster.
void reportCacheProblems(const pipeline::BuiltEnvironment& environment);

}  // namespace bullseye::cli
