#pragma once

#include <string>
#include <vector>

namespace bullseye::pipeline {

// The one rule that turns a user-visible name (a target's) into a file name stem:
// ASCII letters, digits, '-' and '_' are kept, every other byte becomes '_', so the
// stem is never a path, never hidden and never empty ("target" for an empty name);
// longer than 80 characters it is cut.
std::string fileStem(const std::string& name);

// Stems for names that share a folder, unique and in the same order: a stem already
// taken gets "-2", "-3", ... (never one that another name's stem takes). The same
// names give the same stems.
std::vector<std::string> uniqueFileStems(const std::vector<std::string>& names);

}  // namespace bullseye::pipeline
