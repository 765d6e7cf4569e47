#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace bullseye::pipeline {

// Wall time and process peak resident memory (getrusage) after one ingest stage.
struct StageRecord {
  std::string name;
  double seconds = 0.0;
  double peak_rss_mb = 0.0;  // the process' peak so far, not the stage's own
};

// Peak resident set size of this process so far, MiB.
double peakRssMb();

// Runs `work` and appends its record to `log`; returns what `work` returns.
template <typename F>
auto timeStage(std::vector<StageRecord>& log, const std::string& name, F&& work) {
  const auto start = std::chrono::steady_clock::now();
  auto record = [&] {
    log.push_back({name,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                   peakRssMb()});
  };
  if constexpr (std::is_void_v<decltype(work())>) {
    std::forward<F>(work)();
    record();
  } else {
    auto result = std::forward<F>(work)();
    record();
    return result;
  }
}

}  // namespace bullseye::pipeline
