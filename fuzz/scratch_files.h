#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace uwsfm::fuzz {

// A folder of this process's own under the temp dir, made once and reused by every input (the
// readers take paths, so each input is written to a file first).
const std::filesystem::path& ScratchFolder();

// Writes `bytes` to ScratchFolder()/name and returns its path.
std::filesystem::path WriteScratchFile(const std::string& name, std::string_view bytes);

// The input split at every kFileSeparator into at most `parts` pieces (the last keeps the rest);
// missing pieces are empty.
std::vector<std::string_view> SplitInput(const std::uint8_t* data, std::size_t size, std::size_t parts);

}  // namespace uwsfm::fuzz
