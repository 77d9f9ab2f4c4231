#include "io/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <string>

namespace uwsfm {
namespace {

void SyncToDisk(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw std::runtime_error("cannot reopen " + path.string() + ": " + std::strerror(errno));
  const int result = ::fsync(fd);
  const int saved_errno = errno;
  ::close(fd);
  if (result != 0) throw std::runtime_error("cannot sync " + path.string() + ": " + std::strerror(saved_errno));
}

}  // namespace

std::filesystem::path TemporaryPathFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  return path.string() + ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
}

int RemoveStaleTemporaryFiles(const std::filesystem::path& folder) {
  static const std::regex temporary_name(R"(.+\.tmp-(\d+)-\d+)");
  int removed = 0;
  std::error_code error;
  for (auto it = std::filesystem::recursive_directory_iterator(folder, error);
       !error && it != std::filesystem::recursive_directory_iterator(); it.increment(error)) {
    std::smatch match;
    const std::string name = it->path().filename().string();
    if (!it->is_regular_file() || !std::regex_match(name, match, temporary_name)) continue;
    const pid_t writer = static_cast<pid_t>(std::stol(match[1]));
    if (writer == getpid() || ::kill(writer, 0) == 0 || errno != ESRCH) continue;  // still being written
    std::error_code ignored;
    if (std::filesystem::remove(it->path(), ignored)) ++removed;
  }
  return removed;
}

void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write_content) {
  const std::filesystem::path temporary = TemporaryPathFor(path);
  try {
    {
      std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
      if (!file) {
        throw std::runtime_error("cannot create " + temporary.string() + ": " + std::strerror(errno));
      }
      write_content(file);
      file.flush();
      if (!file) throw std::runtime_error("cannot write " + path.string() + " (disk full?)");
      file.close();
      if (file.fail()) throw std::runtime_error("cannot close " + path.string());
    }
    SyncToDisk(temporary);
    std::error_code error;
    std::filesystem::rename(temporary, path, error);
    if (error) throw std::runtime_error("cannot rename onto " + path.string() + ": " + error.message());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view content) {
  WriteFileAtomically(path, [&](std::ostream& out) { out.write(content.data(), content.size()); });
}

}  // namespace uwsfm
