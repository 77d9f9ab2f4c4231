// The fuzz targets replayed on their corpus (tests/fuzz_corpus/<target>/: the seeds and every
// input a fuzzer once crashed on), and on cut and bit-flipped copies of each, so CI checks
// under the sanitizers what scripts/fuzz.sh found and fixed.

#include <algorithm>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "fuzz/fuzz_targets.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

std::vector<std::filesystem::path> CorpusOf(std::string_view target) {
  const std::filesystem::path folder = std::filesystem::path(UWSFM_SOURCE_DIR) / "tests/fuzz_corpus" / target;
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(folder)) {
    for (const auto& entry : std::filesystem::directory_iterator(folder)) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

int Replay(const fuzz::FuzzTarget& target, const std::string& bytes) {
  return target.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace
}  // namespace uwsfm

namespace uwsfm::fuzz {
// Names the target in failure messages.
void PrintTo(const FuzzTarget& target, std::ostream* out) { *out << target.name; }
}  // namespace uwsfm::fuzz

namespace uwsfm {
namespace {

class FuzzCorpus : public ::testing::TestWithParam<fuzz::FuzzTarget> {};

TEST_P(FuzzCorpus, EveryInputIsReadOrRefusedWithAnInputError) {
  const fuzz::FuzzTarget& target = GetParam();
  const auto corpus = CorpusOf(target.name);
  ASSERT_GE(corpus.size(), 2u) << "tests/fuzz_corpus/" << target.name << " holds no seeds";
  std::mt19937 random(7);
  for (const auto& file : corpus) {
    SCOPED_TRACE(file.string());
    const std::string bytes = testing::ReadText(file);
    EXPECT_EQ(Replay(target, bytes), 0);
    if (bytes.empty()) continue;
    for (int cut = 1; cut <= 16; ++cut) Replay(target, bytes.substr(0, bytes.size() * cut / 17));
    for (int flip = 0; flip < 32; ++flip) {
      std::string flipped = bytes;
      flipped[random() % flipped.size()] ^= static_cast<char>(1 << (random() % 8));
      Replay(target, flipped);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzCorpus, ::testing::ValuesIn(fuzz::AllFuzzTargets()),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace uwsfm
