#include "fuzz/fuzz_targets.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "core/error.h"
#include "fuzz/scratch_files.h"
#include "io/calibration.h"
#include "io/colmap_model.h"
#include "io/database.h"
#include "io/navigation.h"

namespace uwsfm::fuzz {
namespace {

std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Runs a reader; InputError is the reader refusing bad input as it should. Returns what it
// made of the input: "read: " and read()'s summary of the values, or "error: " and the message.
template <typename Read>
std::string Outcome(Read&& read) {
  try {
    return "read: " + read();
  } catch (const InputError& error) {
    std::string message = error.what();
    const std::string scratch = ScratchFolder().string() + "/";
    for (std::size_t at; (at = message.find(scratch)) != std::string::npos;) message.erase(at, scratch.size());
    return "error: " + message;
  }
}

// Rounded to micro-units, so that a value the reader computes (ENU from latitude and longitude)
// reads the same on every machine.
std::string Numbers(const double* values, std::size_t count) {
  std::ostringstream out;
  out << std::setprecision(12);
  for (std::size_t i = 0; i < count; ++i) {
    const double rounded = std::round(values[i] * 1e6) / 1e6;
    out << (i ? " " : "") << (rounded == 0 ? 0.0 : rounded);
  }
  return out.str();
}

std::string Summary(const Reconstruction& model) {
  return std::to_string(model.Cameras().size()) + " cameras, " + std::to_string(model.Images().size()) + " images (" +
         std::to_string(model.NumRegisteredImages()) + " registered), " + std::to_string(model.Points3D().size()) +
         " points, " + std::to_string(model.NumObservations()) + " observations";
}

// The model's three files from one input, in COLMAP's order.
std::filesystem::path WriteModel(const std::uint8_t* data, std::size_t size, const char* extension) {
  const std::filesystem::path folder = ScratchFolder() / (std::string("model_") + extension);
  std::filesystem::create_directories(folder);
  const auto pieces = SplitInput(data, size, 3);
  const char* names[] = {"cameras", "images", "points3D"};
  for (int i = 0; i < 3; ++i) {
    WriteScratchFile((folder.filename() / (std::string(names[i]) + "." + extension)).string(), pieces[i]);
  }
  return folder;
}

// The first and last records: line, image or time, position, attitude where stated.
std::string NavCsvOutcome(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteScratchFile("nav.csv", AsText(data, size));
  return Outcome([&] {
    const Navigation navigation = ReadNavigation(path);
    std::string summary = std::to_string(navigation.records.size()) + " records";
    if (navigation.origin_lat_deg) summary += ", origin " + Numbers(&*navigation.origin_lat_deg, 1) + " " + Numbers(&*navigation.origin_lon_deg, 1);
    for (const NavRecord* record : {&navigation.records.front(), &navigation.records.back()}) {
      summary += "; line " + std::to_string(record->line) + " " + (record->image.empty() ? "t=" + Numbers(&*record->time_s, 1) : record->image);
      summary += " xyz " + Numbers(record->position_world.data(), 3);
      if (record->yaw_pitch_roll_deg) summary += " ypr " + Numbers(record->yaw_pitch_roll_deg->data(), 3);
    }
    return summary;
  });
}

std::string CameraYamlOutcome(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteScratchFile("camera.yaml", AsText(data, size));
  return Outcome([&] {
    const Camera camera = ReadCameraYaml(path);
    return std::string(camera.ModelName()) + " " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
           " params " + Numbers(camera.params.data(), camera.params.size());
  });
}

std::string RigYamlOutcome(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteScratchFile("rig.yaml", AsText(data, size));
  return Outcome([&] {
    const Rigid3d body_from_camera = ReadRigYaml(path);
    const Eigen::Vector4d wxyz(body_from_camera.rotation.w(), body_from_camera.rotation.x(), body_from_camera.rotation.y(),
                               body_from_camera.rotation.z());
    return "q " + Numbers(wxyz.data(), 4) + " t " + Numbers(body_from_camera.translation.data(), 3);
  });
}

std::string ColmapTextModelOutcome(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder = WriteModel(data, size, "txt");
  return Outcome([&] { return Summary(ReadModelText(folder)); });
}

std::string ColmapBinaryModelOutcome(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder = WriteModel(data, size, "bin");
  return Outcome([&] { return Summary(ReadModelBinary(folder)); });
}

// Every read the stages make of a database, on whatever the input holds.
std::string DatabaseOutcome(const std::uint8_t* data, std::size_t size) {
  for (const char* stale : {"database.db-wal", "database.db-shm"}) std::filesystem::remove(ScratchFolder() / stale);
  const std::string path = WriteScratchFile("database.db", AsText(data, size));
  return Outcome([&] {
    const Database database(path);
    const std::size_t cameras = database.ReadAllCameras().size();
    database.ReadWorldOrigin();
    const std::size_t priors = database.ReadAllPosePriors().size();
    const auto images = database.ReadAllImages();
    std::size_t keypoints = 0, matches = 0, inliers = 0;
    for (const DatabaseImage& image : images) {
      database.ReadCamera(image.camera_id);
      database.ReadImageWithName(image.name);
      database.ReadPosePrior(image.image_id);
      keypoints += database.ReadKeypoints(image.image_id).size();
      database.ReadDescriptors(image.image_id);
    }
    const ViewGraph view_graph = database.ReadViewGraph();
    for (const auto& [pair_id, pair] : view_graph.Pairs()) {
      matches += database.ReadMatches(pair.image_id1, pair.image_id2).size();
      if (const auto geometry = database.ReadTwoViewGeometry(pair.image_id1, pair.image_id2)) inliers += geometry->inlier_matches.size();
    }
    return std::to_string(cameras) + " cameras, " + std::to_string(images.size()) + " images, " + std::to_string(priors) +
           " priors, " + std::to_string(keypoints) + " keypoints, " + std::to_string(view_graph.NumPairs()) + " pairs, " +
           std::to_string(matches) + " matches, " + std::to_string(inliers) + " inliers";
  });
}

}  // namespace

// libFuzzer's entry points: the outcome is checked only by the corpus replay.
int FuzzNavCsv(const std::uint8_t* data, std::size_t size) { return NavCsvOutcome(data, size), 0; }
int FuzzCameraYaml(const std::uint8_t* data, std::size_t size) { return CameraYamlOutcome(data, size), 0; }
int FuzzRigYaml(const std::uint8_t* data, std::size_t size) { return RigYamlOutcome(data, size), 0; }
int FuzzColmapTextModel(const std::uint8_t* data, std::size_t size) { return ColmapTextModelOutcome(data, size), 0; }
int FuzzColmapBinaryModel(const std::uint8_t* data, std::size_t size) { return ColmapBinaryModelOutcome(data, size), 0; }
int FuzzDatabase(const std::uint8_t* data, std::size_t size) { return DatabaseOutcome(data, size), 0; }

const std::vector<FuzzTarget>& AllFuzzTargets() {
  static const std::vector<FuzzTarget> targets = {
      {"nav_csv", FuzzNavCsv, NavCsvOutcome},
      {"camera_yaml", FuzzCameraYaml, CameraYamlOutcome},
      {"rig_yaml", FuzzRigYaml, RigYamlOutcome},
      {"colmap_text_model", FuzzColmapTextModel, ColmapTextModelOutcome},
      {"colmap_binary_model", FuzzColmapBinaryModel, ColmapBinaryModelOutcome},
      {"database", FuzzDatabase, DatabaseOutcome},
  };
  return targets;
}

}  // namespace uwsfm::fuzz
