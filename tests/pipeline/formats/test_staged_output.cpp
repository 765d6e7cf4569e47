#include "formats/staged_output.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "errors.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;
using testing::expectInputError;
using testing::TempDir;
using testing::writeFile;

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(StagedOutput, CommitsWholeAndReplacesOnlyItsOwn) {
  TempDir dir("staged-output");
  const fs::path out = dir / "out";
  {
    StagedOutput staged(out, "test");
    writeFileAtomically(staged.dir() / "a.txt", "one");
    EXPECT_FALSE(fs::exists(out)) << "visible before commit";
    staged.commit();
  }
  EXPECT_EQ(listing(out), (std::vector<std::string>{"a.txt", kOutputManifest}));
  EXPECT_EQ(listing(dir.path()), (std::vector<std::string>{"out"})) << "staging or lock left";
  EXPECT_EQ(manifestCommand(out), "test");
  EXPECT_TRUE(foreignEntries(out).empty());

  // Replaced as a whole: a file of the first output that the second does not write goes.
  {
    StagedOutput staged(out, "test");
    writeFileAtomically(staged.dir() / "b.txt", "two");
    staged.commit();
  }
  EXPECT_EQ(listing(out), (std::vector<std::string>{"b.txt", kOutputManifest}));

  // A file added since is someone else's: refused, the folder untouched.
  writeFile(out / "notes.txt", "mine");
  EXPECT_EQ(foreignEntries(out), (std::vector<std::string>{"notes.txt"}));
  expectInputError([&] { StagedOutput again(out, "test"); },
                   {out.string(), "holds files bullseye did not write (notes.txt)", "--force"});
  EXPECT_EQ(listing(out), (std::vector<std::string>{"b.txt", kOutputManifest, "notes.txt"}));
  EXPECT_EQ(listing(dir.path()), (std::vector<std::string>{"out"}));

  // --force moves it aside whole.
  {
    StagedOutput staged(out, "test", /*force=*/true);
    writeFileAtomically(staged.dir() / "c.txt", "three");
    staged.commit();
    ASSERT_FALSE(staged.movedAside().empty());
    EXPECT_EQ(listing(staged.movedAside()),
              (std::vector<std::string>{"b.txt", kOutputManifest, "notes.txt"}));
  }
  EXPECT_EQ(listing(out), (std::vector<std::string>{kOutputManifest, "c.txt"}));
}

TEST(StagedOutput, AnAbandonedRunLeavesTheDestinationAsItWas) {
  TempDir dir("staged-abandoned");
  const fs::path out = dir / "out";
  {
    StagedOutput staged(out, "test");
    writeFileAtomically(staged.dir() / "a.txt", "kept");
    staged.commit();
  }
  try {
    StagedOutput staged(out, "test");
    writeFileAtomically(staged.dir() / "a.txt", "half");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  std::ifstream in(out / "a.txt");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "kept");
  EXPECT_EQ(listing(dir.path()), (std::vector<std::string>{"out"}));
}

TEST(StagedOutput, ASecondWriterIsRefusedWhileTheFirstHoldsTheLock) {
  TempDir dir("staged-lock");
  const fs::path out = dir / "out";
  StagedOutput first(out, "test");
  expectInputError([&] { StagedOutput second(out, "test"); },
                   {out.string(), "another bullseye run (pid"});
}

TEST(StagedOutput, AKilledRunsLockAndStagingAreClearedByTheNextRun) {
  TempDir dir("staged-killed");
  const fs::path out = dir / "out";
  // What a SIGKILLed run leaves: its lock file (no longer locked) and its
  // half-written staging folder, under a pid that no longer runs (beyond pid_max).
  const std::string dead_pid = "4194305";
  writeFile(dir / ".out.lock", "pid " + dead_pid + " on elsewhere\n");
  fs::create_directories(dir / (".out.partial-" + dead_pid) / "renders");
  writeFile(dir / (".out.partial-" + dead_pid) / "results.json", "{\"format\": \"bullseye-r");
  // Not a dead run's staging folder: kept.
  fs::create_directories(dir / ".out.partial-notes");
  writeFile(dir / "out.partial-1", "mine");
  writeFile(dir / ".out.partial-4194306", "a file, not a folder");
  fs::create_directories(dir / "elsewhere");
  writeFile(dir / "elsewhere" / "keep.txt", "kept");
  fs::create_directory_symlink(dir / "elsewhere", dir / ".out.partial-4194307");
  {
    StagedOutput staged(out, "test");
    writeFileAtomically(staged.dir() / "a.txt", "one");
    staged.commit();
  }
  EXPECT_EQ(listing(dir.path()),
            (std::vector<std::string>{".out.partial-4194306", ".out.partial-4194307",
                                      ".out.partial-notes", "elsewhere", "out", "out.partial-1"}));
  EXPECT_TRUE(fs::exists(dir / "elsewhere" / "keep.txt")) << "a link is never followed";
}

TEST(StagedOutput, AnOutputLeftAsideByARunKilledWhileCommittingIsPutBack) {
  TempDir dir("staged-previous");
  const fs::path out = dir / "out";
  {
    StagedOutput staged(out, "test");
    writeFileAtomically(staged.dir() / "a.txt", "kept");
    staged.commit();
  }
  // Killed between moving the old output aside and moving the new one in.
  fs::rename(out, dir / ".out.previous-4194305");
  try {
    StagedOutput staged(out, "test");
    EXPECT_TRUE(fs::exists(out / "a.txt")) << "the earlier output is back";
    throw std::runtime_error("this run fails too");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(listing(dir.path()), (std::vector<std::string>{"out"}));
  EXPECT_EQ(listing(out), (std::vector<std::string>{"a.txt", kOutputManifest}));
}

TEST(StagedOutput, TheLockNamesItsHolderAndIsFreeOnceItEnds) {
  TempDir dir("staged-holder");
  const fs::path out = dir / "out";
  {
    StagedOutput first(out, "test");
    const std::string holder = testing::readBytes(dir / ".out.lock");
    EXPECT_EQ(holder.rfind("pid " + std::to_string(::getpid()) + " on ", 0), 0U) << holder;
    expectInputError([&] { StagedOutput second(out, "test"); },
                     {"another bullseye run (pid " + std::to_string(::getpid()) + " on "});
  }
  EXPECT_FALSE(fs::exists(dir / ".out.lock"));
  StagedOutput again(out, "test");  // free once the first ended
}

}  // namespace
}  // namespace bullseye::pipeline
