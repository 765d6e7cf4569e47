#include "version.hpp"

namespace bullseye {

namespace detail {
// Defined in the build tree's git_commit.cpp, written at build time
// (cmake/WriteGitCommit.cmake) so that a rebuild after a commit records it.
extern const char* const kGitCommit;
}  // namespace detail

std::string softwareVersion() {
  return BULLSEYE_VERSION;
}
std::string softwareCommit() {
  return detail::kGitCommit;
}

}  // namespace bullseye
