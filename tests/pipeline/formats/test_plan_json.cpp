#include "formats/plan_json.hpp"

#include <gtest/gtest.h>

#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

using testing::expectInputError;
using testing::TempDir;
using testing::writeFile;

// JSON has no NaN or infinity: a NaN literal is not JSON, and a number too large for
// a double is refused as bad input (it escaped as an internal error before the
// fuzz corpus replay caught it: fuzz/corpus/results_json/not-finite.json).
TEST(JsonFiles, NonFiniteNumbersAndInvalidJsonAreRefused) {
  TempDir dir("json-files");
  writeFile(dir / "nan.json", R"({"format": "bullseye-plan/1", "r": NaN})");
  expectInputError([&] { readJsonFile(dir / "nan.json"); }, {"nan.json", "not valid JSON"});
  writeFile(dir / "huge.json", R"({"sections": [{"radius_mm": 100}, {"radius_mm": 1e999}]})");
  expectInputError([&] { readJsonFile(dir / "huge.json"); },
                   {"huge.json", "not valid JSON", "number overflow", "1e999"});
  writeFile(dir / "fine.json", R"({"sections": [{"radius_mm": 1e300}]})");
  EXPECT_DOUBLE_EQ(readJsonFile(dir / "fine.json")["sections"][0]["radius_mm"].get<double>(),
                   1e300);
  expectInputError([&] { readJsonFile(dir / "absent.json"); }, {"absent.json", "cannot open"});
}

}  // namespace
}  // namespace bullseye::pipeline
