#include "ingest/stage_stats.hpp"

#include <sys/resource.h>

namespace bullseye::pipeline {

double peakRssMb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0)
    return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

}  // namespace bullseye::pipeline
