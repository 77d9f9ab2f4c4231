#include "fuzz/fuzz_targets.h"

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

// Runs a reader; InputError is the reader refusing bad input as it should.
template <typename Read>
int Expecting(Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  }
  return 0;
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

}  // namespace

int FuzzNavCsv(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteScratchFile("nav.csv", AsText(data, size));
  return Expecting([&] { ReadNavigation(path); });
}

int FuzzCameraYaml(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteScratchFile("camera.yaml", AsText(data, size));
  return Expecting([&] { ReadCameraYaml(path); });
}

int FuzzRigYaml(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteScratchFile("rig.yaml", AsText(data, size));
  return Expecting([&] { ReadRigYaml(path); });
}

int FuzzColmapTextModel(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder = WriteModel(data, size, "txt");
  return Expecting([&] { ReadModelText(folder); });
}

int FuzzColmapBinaryModel(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder = WriteModel(data, size, "bin");
  return Expecting([&] { ReadModelBinary(folder); });
}

// Every read the stages make of a database, on whatever the input holds.
int FuzzDatabase(const std::uint8_t* data, std::size_t size) {
  for (const char* stale : {"database.db-wal", "database.db-shm"}) std::filesystem::remove(ScratchFolder() / stale);
  const std::string path = WriteScratchFile("database.db", AsText(data, size));
  return Expecting([&] {
    const Database database(path);
    database.ReadAllCameras();
    database.ReadWorldOrigin();
    database.ReadAllPosePriors();
    for (const DatabaseImage& image : database.ReadAllImages()) {
      database.ReadCamera(image.camera_id);
      database.ReadImageWithName(image.name);
      database.ReadPosePrior(image.image_id);
      database.ReadKeypoints(image.image_id);
      database.ReadDescriptors(image.image_id);
    }
    const ViewGraph view_graph = database.ReadViewGraph();
    for (const auto& [pair_id, pair] : view_graph.Pairs()) {
      database.ReadMatches(pair.image_id1, pair.image_id2);
      database.ReadTwoViewGeometry(pair.image_id1, pair.image_id2);
    }
  });
}

const std::vector<FuzzTarget>& AllFuzzTargets() {
  static const std::vector<FuzzTarget> targets = {
      {"nav_csv", FuzzNavCsv},
      {"camera_yaml", FuzzCameraYaml},
      {"rig_yaml", FuzzRigYaml},
      {"colmap_text_model", FuzzColmapTextModel},
      {"colmap_binary_model", FuzzColmapBinaryModel},
      {"database", FuzzDatabase},
  };
  return targets;
}

}  // namespace uwsfm::fuzz
