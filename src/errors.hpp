#pragma once

#include <stdexcept>
#include <string>

namespace bullseye {

// Bad input from a user: a file, field or value that cannot be used. The message
// names the file, the field and the problem; the CLI prints it on one line and
// exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An output that could not be written (a full disk, a folder removed under a run):
// not the input's fault. The message names the file and the system's reason; the
// CLI prints it on one line and exits with code 1, and the staged output keeps the
// previous one in place.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace bullseye
