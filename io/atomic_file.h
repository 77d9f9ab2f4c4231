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

// The temporary name beside `path` a writer fills before renaming it over `path`, for writers
// that take a file name rather than a stream (GDAL): "<path>.tmp-<pid>-<n>".
std::filesystem::path TemporaryPathFor(const std::filesystem::path& path);

// Removes the temporary files under `folder` left by a process that was killed mid-write (their
// pid is no longer running); returns how many. Symbolic links are not followed.
int RemoveStaleTemporaryFiles(const std::filesystem::path& folder);

}  // namespace uwsfm
