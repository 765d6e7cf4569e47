#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

namespace bullseye {

// Writing an output file completely or not at all. A failed write (a full disk, a
// folder removed under a run) throws bullseye::OutputError "cannot write FILE: REASON",
// the system's reason ("No space left on device") included.

// Flushes and closes `out`, throwing when any write to it failed.
void finishWriting(std::ofstream& out, const std::filesystem::path& file);

// Writes through a hidden sibling and a rename: readers never see half of the file,
// and a failure leaves neither the sibling nor a changed file behind.
void writeFileAtomically(const std::filesystem::path& file, const std::string& content);
void writeFileAtomically(const std::filesystem::path& file, const unsigned char* bytes,
                         std::size_t size);

}  // namespace bullseye
