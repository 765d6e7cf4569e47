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

}  // namespace bullseye
