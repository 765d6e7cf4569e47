#pragma once

#include <string>

namespace bullseye {

// Software identity written into every result and report, so an output can be
// traced back to the code that produced it.
std::string softwareVersion();
std::string softwareCommit();

}  // namespace bullseye
