// The fuzz targets replayed on their corpus (tests/fuzz_corpus/<target>/: the seeds and every
// input a fuzzer once crashed on), and on cut and bit-flipped copies of each, so CI checks
// under the sanitizers what scripts/fuzz.sh found and fixed.

#include <algorithm>
#include <filesystem>
#include <map>
#include <random>
#include <regex>
#include <sstream>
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

std::string OutcomeOf(const fuzz::FuzzTarget& target, const std::string& bytes) {
  return target.outcome(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

// tests/fuzz_corpus/expected/<target>.txt: one line per corpus file, "<file name>\t<outcome>",
// the values each seed must read as or the error it must be refused with (checked by hand).
std::map<std::string, std::string> ExpectedOutcomes(std::string_view target) {
  const std::filesystem::path file =
      std::filesystem::path(UWSFM_SOURCE_DIR) / "tests/fuzz_corpus/expected" / (std::string(target) + ".txt");
  std::map<std::string, std::string> expected;
  std::istringstream lines(testing::ReadText(file));
  for (std::string line; std::getline(lines, line);) {
    const std::size_t tab = line.find('\t');
    if (tab != std::string::npos) expected[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return expected;
}

// The file a reader's message must name: the one the target wrote the input to.
std::regex FileNamedBy(std::string_view target) {
  if (target == "nav_csv") return std::regex("nav\\.csv");
  if (target == "camera_yaml") return std::regex("camera\\.yaml");
  if (target == "rig_yaml") return std::regex("rig\\.yaml");
  if (target == "database") return std::regex("database\\.db");
  return std::regex("(cameras|images|points3D)\\.(txt|bin)");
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
  const auto expected = ExpectedOutcomes(target.name);
  const std::regex names_the_file = FileNamedBy(target.name);
  // A damaged copy is read, or refused in one line that names the file.
  const auto expect_read_or_refused = [&](const std::string& outcome) {
    if (outcome.rfind("read: ", 0) == 0) return;
    EXPECT_EQ(outcome.rfind("error: ", 0), 0u) << outcome;
    EXPECT_TRUE(std::regex_search(outcome, names_the_file)) << outcome;
    EXPECT_EQ(outcome.find('\n'), std::string::npos) << outcome;
  };
  std::mt19937 random(7);
  for (const auto& file : corpus) {
    SCOPED_TRACE(file.string());
    const std::string bytes = testing::ReadText(file);
    const std::string name = file.filename().string();
    const std::string outcome = OutcomeOf(target, bytes);
    ASSERT_TRUE(expected.count(name)) << "no expected outcome: add to tests/fuzz_corpus/expected/" << target.name
                                      << ".txt the line\n" << name << "\t" << outcome;
    EXPECT_EQ(outcome, expected.at(name));
    if (bytes.empty()) continue;
    for (int cut = 1; cut <= 16; ++cut) expect_read_or_refused(OutcomeOf(target, bytes.substr(0, bytes.size() * cut / 17)));
    for (int flip = 0; flip < 32; ++flip) {
      std::string flipped = bytes;
      flipped[random() % flipped.size()] ^= static_cast<char>(1 << (random() % 8));
      expect_read_or_refused(OutcomeOf(target, flipped));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzCorpus, ::testing::ValuesIn(fuzz::AllFuzzTargets()),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace uwsfm
