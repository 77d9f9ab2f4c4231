#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace uwsfm::fuzz {

// One reader of user files under fuzzing. A target writes the input where the reader expects
// its file(s) and reads them: a clean read and an InputError are both fine; anything else (a
// crash, a sanitizer report, another exception escaping) is a finding.
struct FuzzTarget {
  std::string_view name;  // also the corpus folder: tests/fuzz_corpus/<name>/
  int (*run)(const std::uint8_t* data, std::size_t size);
  // What the reader made of the input, for the corpus replay to compare with what it must make:
  // "read: " and the values it parsed, or "error: " and the InputError's message (the scratch
  // folder left out of it).
  std::string (*outcome)(const std::uint8_t* data, std::size_t size);
};

int FuzzNavCsv(const std::uint8_t* data, std::size_t size);
int FuzzCameraYaml(const std::uint8_t* data, std::size_t size);
int FuzzRigYaml(const std::uint8_t* data, std::size_t size);
int FuzzColmapTextModel(const std::uint8_t* data, std::size_t size);
int FuzzColmapBinaryModel(const std::uint8_t* data, std::size_t size);
int FuzzDatabase(const std::uint8_t* data, std::size_t size);

const std::vector<FuzzTarget>& AllFuzzTargets();

// A model's three files travel in one input, joined by this line (the seeds are made so).
inline constexpr std::string_view kFileSeparator = "\n--uwsfm-fuzz-file--\n";

}  // namespace uwsfm::fuzz
