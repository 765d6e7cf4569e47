// libFuzzer harness: the plan reader (JSON text -> validated plan). Only
// bullseye::InputError is an acceptable outcome of bad input.
#include <cstddef>
#include <cstdint>
#include <string>

#include "errors.hpp"
#include "formats/plan_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json j = bullseye::pipeline::parseJsonText(text, "fuzz.plan.json");
    bullseye::pipeline::planFromJson(j, "fuzz.plan.json");
  } catch (const bullseye::InputError&) {
  }
  return 0;
}
