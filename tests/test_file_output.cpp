#include "file_output.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "errors.hpp"

namespace bullseye {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("bullseye-file-output-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string readAll(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(FileOutput, WritesWholeFilesAndLeavesNoSibling) {
  const fs::path dir = freshDir("whole");
  std::string big(3'000'000, 'x');
  big[12345] = '\0';
  writeFileAtomically(dir / "a.bin", big);
  EXPECT_EQ(readAll(dir / "a.bin"), big);
  writeFileAtomically(dir / "a.bin", std::string("replaced"));
  EXPECT_EQ(readAll(dir / "a.bin"), "replaced");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

TEST(FileOutput, AFailedWriteNamesTheFileAndTheReason) {
  const fs::path dir = freshDir("fail");
  try {
    writeFileAtomically(dir / "gone" / "a.txt", std::string("text"));
    ADD_FAILURE() << "no OutputError";
  } catch (const OutputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find((dir / "gone" / "a.txt").string()), std::string::npos) << message;
    EXPECT_NE(message.find("No such file or directory"), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(dir / "gone"));
  fs::remove_all(dir);
}

// /dev/full fails every write with ENOSPC, as a full disk does.
TEST(FileOutput, AFullDiskIsSaidSo) {
  if (!fs::exists("/dev/full"))
    GTEST_SKIP() << "no /dev/full on this machine";
  std::ofstream out("/dev/full", std::ios::binary);
  ASSERT_TRUE(out);
  out << std::string(1 << 20, 'x');
  try {
    finishWriting(out, "/dev/full");
    ADD_FAILURE() << "no OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bullseye
