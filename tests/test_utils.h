#pragma once

#include <filesystem>
#include <functional>
#include <iostream>
#include <string>

namespace uwsfm::testing {

// A fresh directory under the system temp dir, removed with the object.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

void WriteText(const std::filesystem::path& path, const std::string& text);
std::string ReadText(const std::filesystem::path& path);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// The build's uwsfm binary, which the command-line tests run.
extern const std::string kUwsfm;

// Runs a shell command and captures what it prints.
CommandResult RunCommand(const std::string& command);

// The message of the InputError a call throws, or "no error".
std::string InputErrorOf(const std::function<void()>& call);

// A folder under the temp dir that `build` fills once per build of the test binary and of uwsfm
// (the name carries the later build time, so a rebuild never reads an older build's folder). Built
// under a file lock: tests in parallel processes wait for one build instead of racing. Tests
// only read it; a test that changes it copies it first.
std::filesystem::path BuildOnce(const std::string& name, const std::function<void(const std::filesystem::path&)>& build);

// Path of Debian's `colmap` where installed (the interoperability peer), else empty.
std::string FindColmap();

// ../shared/data relative to the source tree, or empty where absent.
std::filesystem::path SharedDataDir();

// Whether a test must have its data and peers (../shared/data, COLMAP, GDAL, Chromium, MPI):
// UWSFM_REQUIRE_DATA=1, as .ci/run sets it, since CI has them all. Local runs may lack them.
bool DataRequired();

}  // namespace uwsfm::testing

// A test that cannot run without what is missing: skipped in a local run, failed where required.
#define UWSFM_SKIP_OR_FAIL(message)                                                               \
  do {                                                                                            \
    if (::uwsfm::testing::DataRequired()) GTEST_FAIL() << (message) << " (UWSFM_REQUIRE_DATA=1)"; \
    GTEST_SKIP() << (message);                                                                    \
  } while (0)

// After a test's main assertions, a further check that needs what is missing: failed where
// required, else the test ends here and passes on what it checked (it is not "skipped").
#define UWSFM_END_WITHOUT(message)                                                                \
  do {                                                                                            \
    if (::uwsfm::testing::DataRequired()) GTEST_FAIL() << (message) << " (UWSFM_REQUIRE_DATA=1)"; \
    std::cout << "[   NOTE   ] " << (message) << ": the checks that need it did not run\n";          \
    return;                                                                                       \
  } while (0)

namespace uwsfm::testing {

}  // namespace uwsfm::testing
