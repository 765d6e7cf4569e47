#include "version.hpp"

namespace bullseye {

std::string softwareVersion() {
  return BULLSEYE_VERSION;
}
std::string softwareCommit() {
  return BULLSEYE_GIT_COMMIT;
}

}  // namespace bullseye
