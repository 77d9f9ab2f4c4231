#include "io/atomic_file.h"

#include <gtest/gtest.h>

#include "tests/test_utils.h"

namespace uwsfm {
namespace {

TEST(WriteFileAtomically, ReplacesWholeOrNotAtAll) {
  testing::TempDir dir;
  const auto path = dir / "out.txt";
  WriteFileAtomically(path, std::string_view("first"));
  EXPECT_EQ(testing::ReadText(path), "first");
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](std::ostream& out) {
                                     out << "half of the second";
                                     throw std::runtime_error("writer failed");
                                   }),
               std::runtime_error);
  EXPECT_EQ(testing::ReadText(path), "first");
  // No temporary file is left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(WriteFileAtomically, FailsClearlyInAMissingFolder) {
  testing::TempDir dir;
  try {
    WriteFileAtomically(dir / "no" / "such" / "file.txt", std::string_view("x"));
    FAIL() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("file.txt"), std::string::npos);
  }
}

TEST(RemoveStaleTemporaryFiles, RemovesADeadWritersFilesOnly) {
  testing::TempDir dir;
  // pid 4194304 is above Linux's largest pid_max: never a running process.
  testing::WriteText(dir / "sparse" / "images.txt.tmp-4194304-3", "half a model");
  const std::string own = TemporaryPathFor(dir / "points.ply").filename().string();
  testing::WriteText(dir / own, "being written by this process");
  testing::WriteText(dir / "notes.tmp", "a user's file");
  testing::WriteText(dir / "sparse" / "images.txt", "the model");
  EXPECT_EQ(RemoveStaleTemporaryFiles(dir.path()), 1);
  EXPECT_FALSE(std::filesystem::exists(dir / "sparse" / "images.txt.tmp-4194304-3"));
  EXPECT_TRUE(std::filesystem::exists(dir / own));
  EXPECT_TRUE(std::filesystem::exists(dir / "notes.tmp"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sparse" / "images.txt"));
}

}  // namespace
}  // namespace uwsfm
