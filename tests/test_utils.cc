#include "tests/test_utils.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/error.h"

namespace uwsfm::testing {

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() /
          ("uwsfm_test_" + std::to_string(getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream file(path, std::ios::binary);
  file << text;
  if (!file) throw std::runtime_error("cannot write " + path.string());
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run " + command);
  std::array<char, 4096> buffer;
  std::size_t read;
  while ((read = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), read);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

const std::string kUwsfm = UWSFM_BINARY;

std::string InputErrorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const InputError& error) {
    return error.what();
  }
  return "no error";
}

std::filesystem::path BuildOnce(const std::string& name, const std::function<void(const std::filesystem::path&)>& build) {
  // Fixtures are built in-process or by the uwsfm binary: either one rebuilt makes them stale.
  auto built = std::filesystem::last_write_time("/proc/self/exe").time_since_epoch().count();
  std::error_code no_binary;
  const auto binary = std::filesystem::last_write_time(UWSFM_BINARY, no_binary);
  if (!no_binary) built = std::max(built, binary.time_since_epoch().count());
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("uwsfm-" + name + "-" + std::to_string(built));
  const std::string lock_path = dir.string() + ".lock";
  const int lock = open(lock_path.c_str(), O_CREAT | O_RDWR, 0644);
  if (lock < 0 || flock(lock, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + lock_path);
  const std::filesystem::path done = dir / "fixture-complete";
  try {
    if (!std::filesystem::exists(done)) {
      std::filesystem::remove_all(dir);
      std::filesystem::create_directories(dir);
      build(dir);
      WriteText(done, "");
    }
  } catch (...) {
    close(lock);  // also releases the lock
    throw;
  }
  close(lock);
  return dir;
}

std::string FindColmap() {
  const CommandResult which = RunCommand("command -v colmap");
  if (which.exit_code != 0) return "";
  std::string path = which.output;
  while (!path.empty() && (path.back() == '\n' || path.back() == '\r')) path.pop_back();
  return path;
}

std::filesystem::path SharedDataDir() {
  const std::filesystem::path data = std::filesystem::path(UWSFM_SOURCE_DIR) / ".." / "shared" / "data";
  return std::filesystem::is_directory(data) ? std::filesystem::canonical(data) : std::filesystem::path();
}

bool DataRequired() {
  const char* value = std::getenv("UWSFM_REQUIRE_DATA");
  return value && std::string(value) == "1";
}

}  // namespace uwsfm::testing
