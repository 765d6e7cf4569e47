#include "cli/cache_flags.hpp"

#include <cmath>
#include <iostream>

#include "ingest/environment_cache.hpp"

namespace bullseye::cli {

void CacheFlags::add(CLI::App& command) {
  command.add_option("--cache-dir", dir_,
                     "Environment cache folder (default: $XDG_CACHE_HOME/bullseye/environments)");
  command.add_flag("--no-cache", off_, "Build the environment from the inputs, store nothing");
  command
      .add_option("--cache-limit", limit_gb_,
                  "GB the cache may hold; least recently used entries go first")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
}

void CacheFlags::apply(pipeline::EnvironmentBuildOptions& options) const {
  if (off_)
    return;
  options.cache_dir =
      dir_.empty() ? pipeline::defaultEnvironmentCacheDir() : std::filesystem::path(dir_);
  options.cache_max_bytes = static_cast<std::uint64_t>(std::llround(limit_gb_ * 1e9));
}

void reportCacheProblems(const pipeline::BuiltEnvironment& environment) {
  if (!environment.cache.note.empty())
    std::cerr << "bullseye: warning: environment cache: " << environment.cache.note << '\n';
}

}  // namespace bullseye::cli
