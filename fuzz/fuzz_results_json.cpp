// libFuzzer harness: the results reader as verify and render use it: the document,
// then every target's plan. Only bullseye::InputError is an acceptable outcome.
#include <cstddef>
#include <cstdint>
#include <string>

#include "errors.hpp"
#include "formats/plan_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json j = bullseye::pipeline::parseJsonText(text, "fuzz.results.json");
    if (!j.is_object() || !j.contains("targets") || !j["targets"].is_array())
      return 0;
    for (const nlohmann::json& target : j["targets"]) {
      if (target.is_object() && target.contains("plan") && !target["plan"].is_null())
        bullseye::pipeline::planFromJson(target["plan"], "fuzz.results.json: target.plan");
    }
  } catch (const bullseye::InputError&) {
  }
  return 0;
}
