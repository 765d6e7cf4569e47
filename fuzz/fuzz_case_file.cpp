// libFuzzer harness: the case-file parser (YAML). Bad input may only ever give
// bullseye::InputError, the CLI's exit 2; anything else (another exception, a
// crash, a sanitizer report) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "errors.hpp"
#include "ingest/case_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    bullseye::pipeline::parseCaseFile(text, "/nonexistent-bullseye-fuzz", "fuzz.yaml");
  } catch (const bullseye::InputError&) {
  }
  return 0;
}
