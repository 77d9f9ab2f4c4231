// The bad-input suite: each case damages a copy of a small workspace the way users' files go
// wrong, runs the command a user would, and checks the exit code, that the message names the
// file, line and field, and that nothing already in the workspace was damaged by the attempt.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <map>
#include <regex>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/test_utils.h"

namespace uwsfm {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunCommand;
using testing::TempDir;
using testing::WriteText;
using testing::kUwsfm;

// A rendered survey of about 30 images at 320x240, through the whole of `uwsfm run` but the
// dense stage (tested on its own: here it would only make every case's copy slower).
const fs::path& RunWorkspace() {
  static const fs::path workspace = testing::BuildOnce("bad-input-fixture", [](const fs::path& dir) {
    const auto simulated = RunCommand(kUwsfm + " simulate --images 30 --width 320 --height 240 --out " + dir.string());
    if (simulated.exit_code != 0) throw std::runtime_error(simulated.output);
    WriteText(dir / "no_dense.json", R"({"dense": {"run_max_images": 0}})");
    const auto run = RunCommand(kUwsfm + " --threads 2 run --workspace " + dir.string() + " --config " +
                                (dir / "no_dense.json").string());
    if (run.exit_code != 0) throw std::runtime_error(run.output);
  });
  return workspace;
}

// Every file under `root` with its content.
std::map<fs::path, std::string> Snapshot(const fs::path& root) {
  std::map<fs::path, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) files[fs::relative(entry.path(), root)] = ReadText(entry.path());
  }
  return files;
}

void ReplaceLine(const fs::path& file, int line_number, const std::string& text) {
  std::istringstream lines(ReadText(file));
  std::string line, result;
  for (int number = 1; std::getline(lines, line); ++number) result += (number == line_number ? text : line) + "\n";
  WriteText(file, result);
}

// Line `line_number` of a CSV file with field `column` (0-based) replaced.
void ReplaceField(const fs::path& file, int line_number, int column, const std::string& value) {
  std::istringstream lines(ReadText(file));
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (number != line_number) continue;
    std::vector<std::string> fields;
    std::stringstream split(line);
    for (std::string field; std::getline(split, field, ',');) fields.push_back(field);
    fields.at(column) = value;
    std::string joined;
    for (std::size_t i = 0; i < fields.size(); ++i) joined += (i ? "," : "") + fields[i];
    ReplaceLine(file, line_number, joined);
    return;
  }
}

// A copy of nav.csv's last record for `image`, a second later (nav.csv's columns: image, time, ...).
void AppendNavigationRecord(const fs::path& file, const std::string& image) {
  std::string text = ReadText(file);
  const std::size_t start = text.rfind('\n', text.size() - 2) + 1;
  std::string record = text.substr(start);
  const std::size_t time_start = record.find(',') + 1, time_end = record.find(',', time_start);
  const double time = std::stod(record.substr(time_start, time_end - time_start));
  record = image + "," + std::to_string(time + 1) + record.substr(time_end);
  WriteText(file, text + record);
}

void Truncate(const fs::path& file, double fraction) {
  fs::resize_file(file, static_cast<std::uintmax_t>(fs::file_size(file) * fraction));
}

struct BadInput {
  std::string name;
  std::function<void(const fs::path& ws)> damage;
  std::string command;  // `{ws}` stands for the workspace
  int exit_code;
  std::string message;  // a regular expression the output must match
  // Files (relative to the workspace) the command may rewrite although the input was bad: the
  // outputs of a stage that goes on without the bad item. Everything else must be untouched.
  std::vector<std::string> may_change = {};
  std::string shell_prefix = "";  // limits, or another user, for the command
  std::function<void(const fs::path& ws)> then = {};  // more checks after the command
};

std::string Substitute(std::string text, const fs::path& workspace) {
  for (std::size_t at; (at = text.find("{ws}")) != std::string::npos;) text.replace(at, 4, workspace.string());
  return text;
}

// A shell prefix that limits the files a command writes to `kib` KiB: the write that crosses it
// fails with EFBIG (SIGXFSZ ignored), as a write to a full disk fails with ENOSPC.
std::string WithFileSizeLimit(int kib) { return "trap '' XFSZ; ulimit -f " + std::to_string(2 * kib) + "; "; }

// Runs as `nobody` where the suite runs as root (whom file permissions do not stop).
std::string AsUnprivileged() { return getuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : ""; }

void MakeReadOnly(const fs::path& root) {
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    fs::permissions(entry.path(), fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                    fs::perm_options::remove);
  }
  fs::permissions(root, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write, fs::perm_options::remove);
}

const std::vector<BadInput>& Cases() {
  static const std::vector<BadInput> cases = {
      {"EmptyNavigation", [](const fs::path& ws) { WriteText(ws / "nav.csv", ""); }, "priors --workspace {ws}", 2,
       R"(nav\.csv: file is empty \(expected a header line\))"},
      {"HeaderOnlyNavigation", [](const fs::path& ws) {
         const std::string text = ReadText(ws / "nav.csv");
         WriteText(ws / "nav.csv", text.substr(0, text.find('\n') + 1));
       },
       "priors --workspace {ws}", 2, R"(nav\.csv: no navigation records below the header)"},
      // A workspace's first stage reads camera.yaml (later ones read the database).
      {"EmptyCameraYaml", [](const fs::path& ws) { WriteText(ws / "camera.yaml", ""); fs::remove(ws / "database.db"); },
       "priors --workspace {ws}", 2, R"(camera\.yaml: file is empty)"},
      {"TextInANumberColumn", [](const fs::path& ws) { ReplaceField(ws / "nav.csv", 5, 4, "deep"); },
       "priors --workspace {ws}", 2, R"(nav\.csv:5:5: field 'depth' is not a finite number: 'deep')"},
      {"NaNLatitude", [](const fs::path& ws) { ReplaceField(ws / "nav.csv", 4, 2, "nan"); }, "priors --workspace {ws}",
       2, R"(nav\.csv:4:3: field 'lat' is not a finite number: 'nan')"},
      {"InfiniteYaw", [](const fs::path& ws) { ReplaceField(ws / "nav.csv", 7, 5, "inf"); }, "priors --workspace {ws}",
       2, R"(nav\.csv:7:6: field 'yaw' is not a finite number: 'inf')"},
      {"LatitudeOutOfRange", [](const fs::path& ws) { ReplaceField(ws / "nav.csv", 3, 2, "95.5"); },
       "priors --workspace {ws}", 2, R"(nav\.csv:3:3: field 'lat')"},
      {"TimeGoesBackwards", [](const fs::path& ws) { ReplaceField(ws / "nav.csv", 6, 1, "0.001"); },
       "priors --workspace {ws}", 2, R"(nav\.csv:6:2: field 'time' does not increase)"},
      {"DuplicateImageInNavigation",
       [](const fs::path& ws) { ReplaceField(ws / "nav.csv", 6, 0, "img_00004.png"); }, "priors --workspace {ws}", 2,
       R"(nav\.csv:6:1: .*img_00004\.png)"},
      {"MissingColumn", [](const fs::path& ws) {
         std::string text = ReadText(ws / "nav.csv");
         text.replace(0, text.find('\n'), std::string(text.substr(0, text.find('\n'))).replace(text.find("depth"), 5, "dept"));
         WriteText(ws / "nav.csv", text);
       }, "priors --workspace {ws}", 2, R"(nav\.csv:1: missing column 'depth')"},
      {"UnknownCameraModel", [](const fs::path& ws) {
         fs::remove(ws / "database.db");
         std::string text = ReadText(ws / "camera.yaml");
         const std::size_t at = text.find("model: ");
         text.replace(at, text.find('\n', at) - at, "model: KANNALA_BRANDT");
         WriteText(ws / "camera.yaml", text);
       }, "priors --workspace {ws}", 2, R"(camera\.yaml: field 'model': unknown camera model 'KANNALA_BRANDT')"},
      {"TooFewCameraParameters", [](const fs::path& ws) {
         fs::remove(ws / "database.db");
         std::string text = ReadText(ws / "camera.yaml");
         const std::size_t at = text.find("params: ");
         text.replace(at, text.find('\n', at) - at, "params: [200, 160, 120]");
         WriteText(ws / "camera.yaml", text);
       }, "priors --workspace {ws}", 2, R"(camera\.yaml: field 'params')"},
      {"RigRotationNotAUnitQuaternion", [](const fs::path& ws) {
         WriteText(ws / "rig.yaml", "%YAML:1.0\n---\nbody_from_camera_rotation: [2, 0, 0, 0]\nbody_from_camera_translation: [0, 0, 0]\n");
       }, "priors --workspace {ws}", 2, R"(rig\.yaml: field 'body_from_camera_rotation')"},
      {"NavigationNamesMissingImages",
       [](const fs::path& ws) { AppendNavigationRecord(ws / "nav.csv", "ghost.png"); },
       "priors --workspace {ws}", 0, R"(nav\.csv: 1 navigation records name no image of the workspace)",
       {"database.db", "priors.csv"}},
      {"ImagesWithoutNavigation", [](const fs::path& ws) { ReplaceLine(ws / "nav.csv", 3, ""); },
       "priors --workspace {ws}", 0, R"(1 of \d+ images have no navigation and are kept without a prior \(first: img_00002\.png\))",
       {"database.db", "priors.csv"}},
      {"ImageOfAnotherSize", [](const fs::path& ws) {
         cv::Mat image = cv::imread((ws / "images/img_00005.png").string());
         cv::resize(image, image, cv::Size(160, 120));
         cv::imwrite((ws / "images/img_00005.png").string(), image);
       }, "extract --workspace {ws} --overwrite", 0, R"(img_00005\.png: image is 160x120, its camera 320x240; skipped)",
       {"database.db"}},
      {"TruncatedPng", [](const fs::path& ws) { Truncate(ws / "images/img_00006.png", 0.5); },
       "extract --workspace {ws} --overwrite", 0, R"(img_00006\.png: .*skipped)", {"database.db"}},
      {"TruncatedJpeg", [](const fs::path& ws) {
         const cv::Mat image = cv::imread((ws / "images/img_00007.png").string());
         fs::remove(ws / "images/img_00007.png");
         cv::imwrite((ws / "images/img_00007.jpg").string(), image);
         Truncate(ws / "images/img_00007.jpg", 0.4);
         fs::rename(ws / "images/img_00007.jpg", ws / "images/img_00007.png");
       }, "extract --workspace {ws} --overwrite", 0, R"(img_00007\.png: .*skipped)", {"database.db"}},
      {"ImageFileMissing", [](const fs::path& ws) { fs::remove(ws / "images/img_00009.png"); },
       "extract --workspace {ws} --overwrite", 0, R"(img_00009\.png: .*skipped)", {"database.db"}},
      {"ZeroByteImage", [](const fs::path& ws) { Truncate(ws / "images/img_00008.png", 0); },
       "extract --workspace {ws} --overwrite", 0, R"(img_00008\.png: .*skipped)", {"database.db"}},
      {"NoImagesFolder", [](const fs::path& ws) { fs::remove_all(ws / "images"); },
       "normalize --workspace {ws}", 2, R"(/images: images folder not found)"},
      {"DatabaseOfAnotherToolWithoutOurTables", [](const fs::path& ws) {
         fs::remove(ws / "database.db");
         RunCommand("sqlite3 " + (ws / "database.db").string() + " 'CREATE TABLE cameras (id INTEGER, lens TEXT); INSERT INTO cameras VALUES (1, \"wide\");'");
       }, "map --workspace {ws}", 2, R"(database\.db: .*cameras)"},
      {"NotADatabase", [](const fs::path& ws) { WriteText(ws / "database.db", std::string(8192, 'x')); },
       "map --workspace {ws}", 2, R"(database\.db: the database is damaged \(file is not a database\))"},
      {"ModelPointsReferenceMissingImages", [](const fs::path& ws) {
         fs::create_directories(ws / "model");
         for (const char* file : {"cameras.txt", "images.txt", "points3D.txt"}) fs::copy(ws / "sparse" / file, ws / "model" / file);
         std::string points = ReadText(ws / "model/points3D.txt");
         std::size_t line = points.find('\n');
         while (points[line + 1] == '#') line = points.find('\n', line + 1);
         const std::size_t end = points.find('\n', line + 1);
         points.insert(end, " 9999 0");  // one more observation, of an image the model lacks
         WriteText(ws / "model/points3D.txt", points);
       }, "eval --workspace {ws} --model {ws}/model", 2, R"(points3D\.txt:\d+: .*9999)"},
      {"TruncatedBinaryModel", [](const fs::path& ws) {
         fs::create_directories(ws / "model");
         for (const char* file : {"cameras.bin", "images.bin", "points3D.bin"}) fs::copy(ws / "sparse" / file, ws / "model" / file);
         Truncate(ws / "model/points3D.bin", 0.7);
       }, "eval --workspace {ws} --model {ws}/model", 2, R"(points3D\.bin: .*truncated)"},
      // The fixture's COLMAP model is a megabyte of text (its images.txt); opening the database
      // needs 32 KB (its -shm file).
      {"DiskFullWhileExporting", [](const fs::path&) {}, "export --workspace {ws} --format colmap", 1,
       R"(export/colmap/images\.txt)", {}, WithFileSizeLimit(64)},
      // Features of a workspace that has none yet: the database fails to grow, keeps what it had
      // committed, and the same command without the limit finishes the work.
      {"DiskFullWhileWritingTheDatabase", [](const fs::path& ws) {
         ASSERT_EQ(RunCommand("sqlite3 " + (ws / "database.db").string() + " 'DELETE FROM keypoints; DELETE FROM descriptors; VACUUM;'").exit_code, 0);
       }, "extract --workspace {ws}", 1, R"(database\.db: .*disk I/O error)", {"database.db"}, WithFileSizeLimit(512),
       [](const fs::path& ws) {
         const auto finished = RunCommand(kUwsfm + " extract --workspace " + ws.string());
         EXPECT_EQ(finished.exit_code, 0) << finished.output;
         EXPECT_TRUE(std::regex_search(finished.output, std::regex(R"([1-9]\d* kept from an earlier run)"))) << finished.output;
       }},
      {"ReadOnlyWorkspace", [](const fs::path& ws) { MakeReadOnly(ws); }, "priors --workspace {ws}", 2,
       R"(database\.db: not a usable database \(attempt to write a readonly database\))", {}, AsUnprivileged()},
      {"DenseWithoutAModel", [](const fs::path& ws) { fs::remove_all(ws / "sparse"); }, "dense --workspace {ws}", 2,
       R"(/sparse: no model \(run map first\))"},
      {"ConfigOptionOfTheWrongType", [](const fs::path& ws) { WriteText(ws / "config.json", R"({"extract": {"sift": {"max_features": "many"}}})"); },
       "run --workspace {ws} --config {ws}/config.json", 2, R"(config\.json: extract\.sift\.max_features: )"},
  };
  return cases;
}

void PrintTo(const BadInput& bad, std::ostream* out) { *out << bad.name; }

class BadInputSuite : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputSuite, ClearMessageExitCodeAndNothingDamaged) {
  const BadInput& bad = GetParam();
  TempDir dir;
  const fs::path ws = dir / "ws";
  fs::copy(RunWorkspace(), ws, fs::copy_options::recursive);
  fs::remove(ws / "fixture-complete");
  bad.damage(ws);
  const auto before = Snapshot(ws);

  const auto result = RunCommand(bad.shell_prefix + kUwsfm + " --threads 1 " + Substitute(bad.command, ws));

  EXPECT_EQ(result.exit_code, bad.exit_code) << result.output;
  if (bad.exit_code != 0) {
    // One line, the last: what went wrong, where.
    const std::string last = result.output.substr(result.output.rfind('\n', result.output.size() - 2) + 1);
    EXPECT_EQ(last.rfind("uwsfm: error: ", 0), 0u) << result.output;
    EXPECT_TRUE(std::regex_search(last, std::regex(bad.message))) << "expected /" << bad.message << "/ in the last line:\n" << result.output;
  } else {
    // A warning on its own line, and the stage goes on.
    EXPECT_TRUE(std::regex_search(result.output, std::regex(bad.message))) << "expected /" << bad.message << "/ in:\n" << result.output;
  }
  const auto after = Snapshot(ws);
  for (const auto& [file, content] : before) {
    const bool may_change = std::find(bad.may_change.begin(), bad.may_change.end(), file.string()) != bad.may_change.end();
    if (may_change) continue;
    ASSERT_TRUE(after.count(file)) << file << " was removed";
    EXPECT_TRUE(after.at(file) == content) << file << " was changed\n" << result.output;
  }
  for (const auto& [file, content] : after) {
    const std::string name = file.string();
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name << ": a temporary file was left behind";
  }
  if (bad.then) bad.then(ws);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInputSuite, ::testing::ValuesIn(Cases()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace uwsfm
