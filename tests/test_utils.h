#pragma once

#include <filesystem>
#include <functional>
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
// Runs a shell command and captures what it prints.
CommandResult RunCommand(const std::string& command);

// The message of the InputError a call throws, or "no error".
std::string InputErrorOf(const std::function<void()>& call);

// A folder under the temp dir that `build` fills once per build of the test binary (the name
// carries the binary's build time, so a rebuilt test never reads an older build's folder). Built
// under a file lock: tests in parallel processes wait for one build instead of racing. Tests
// only read it; a test that changes it copies it first.
std::filesystem::path BuildOnce(const std::string& name, const std::function<void(const std::filesystem::path&)>& build);

// Path of Debian's `colmap` where installed (the interoperability peer), else empty.
std::string FindColmap();

// ../shared/data relative to the source tree, or empty where absent.
std::filesystem::path SharedDataDir();

}  // namespace uwsfm::testing
