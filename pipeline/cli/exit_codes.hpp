#pragma once

namespace bullseye::cli {

// Documented in the README.
enum ExitCode : int {
  kExitOk = 0,
  kExitInternalError = 1,
  kExitBadInput = 2,
  kExitSomeTargetsUnplanned = 3,
};

}  // namespace bullseye::cli
