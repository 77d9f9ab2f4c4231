#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace uwsfm {

// Writes a file so that it either appears whole or not at all: the content goes to a temporary
// file beside it, is flushed to disk, then renamed over the target. A crash, a full disk or a
// throwing writer leaves the old file (if any) untouched and no partial file behind. Throws
// std::runtime_error naming the file on any write error.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write_content);
void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

}  // namespace uwsfm
