#include "formats/file_names.hpp"

#include <gtest/gtest.h>

#include <set>

namespace bullseye::pipeline {
namespace {

TEST(FileNames, AStemIsNeverAPathHiddenOrEmpty) {
  EXPECT_EQ(fileStem("nodule-1"), "nodule-1");
  EXPECT_EQ(fileStem("RUL nodule_2"), "RUL_nodule_2");
  EXPECT_EQ(fileStem("../../etc/passwd"), "______etc_passwd");
  EXPECT_EQ(fileStem(".hidden"), "_hidden");
  EXPECT_EQ(fileStem("n\xc3\xb8"
                     "dule"),
            "n__dule");  // UTF-8 bytes
  EXPECT_EQ(fileStem(""), "target");
  EXPECT_EQ(fileStem(std::string(300, 'x')).size(), 80u);
}

TEST(FileNames, StemsInOneFolderAreUniqueAndStable) {
  const std::vector<std::string> names = {"a", "a", "a-2", "b/c", "b_c", "a"};
  const std::vector<std::string> stems = uniqueFileStems(names);
  const std::vector<std::string> expected = {"a", "a-3", "a-2", "b_c", "b_c-2", "a-4"};
  EXPECT_EQ(stems, expected);
  EXPECT_EQ(uniqueFileStems(names), stems);
  // Many colliding names: still one file each.
  std::vector<std::string> many(200, "same?");
  many.push_back("same_-7");
  const std::vector<std::string> out = uniqueFileStems(many);
  EXPECT_EQ(std::set<std::string>(out.begin(), out.end()).size(), many.size());
  EXPECT_EQ(out.back(), "same_-7");
}

}  // namespace
}  // namespace bullseye::pipeline
