// libFuzzer harness: the 3D Slicer .seg.nrrd header parser. Only
// bullseye::InputError is an acceptable outcome of bad input.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "errors.hpp"
#include "ingest/seg_nrrd_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    bullseye::pipeline::parseSegmentHeader(in, "fuzz.seg.nrrd");
  } catch (const bullseye::InputError&) {
  }
  return 0;
}
