// libFuzzer harness: the one results reader (formats/results_document) that the report,
// the views, the exports and verify read through. Only bullseye::InputError is an
// acceptable outcome.
#include <cstddef>
#include <cstdint>
#include <string>

#include "errors.hpp"
#include "formats/plan_json.hpp"
#include "formats/results_document.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json j = bullseye::pipeline::parseJsonText(text, "fuzz.results.json");
    bullseye::pipeline::readResultsDocument(j, "fuzz.results.json");
  } catch (const bullseye::InputError&) {
  }
  return 0;
}
