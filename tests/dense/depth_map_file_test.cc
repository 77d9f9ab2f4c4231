// The dense stage's depth map files: what is written reads back, and a damaged file is refused
// with the reason (a resumed run then computes that map again).

#include "dense/depth_map_file.h"

#include <gtest/gtest.h>

#include "tests/test_utils.h"

namespace uwsfm {
namespace {

StoredDepthMap SomeMap() {
  StoredDepthMap stored;
  stored.K << 500, 0, 320.5, 0, 501, 240.25, 0, 0, 1;
  stored.cam_from_world = Rigid3d(Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2), Eigen::Vector3d(1.5, -2, 30));
  stored.map.width = 7;
  stored.map.height = 5;
  for (int i = 0; i < 35; ++i) {
    stored.map.depth.push_back(i % 3 == 0 ? 0.0f : 2.0f + 0.01f * i);
    stored.map.normal.push_back(Eigen::Vector3f(0.1f * i, -0.2f, -1).normalized());
  }
  return stored;
}

TEST(DepthMapFile, ReadsBackWhatWasWritten) {
  testing::TempDir dir;
  const StoredDepthMap written = SomeMap();
  WriteDepthMapFile(dir / "a.dmap", written);
  std::string error;
  const std::optional<StoredDepthMap> read = ReadDepthMapFile(dir / "a.dmap", &error);
  ASSERT_TRUE(read) << error;
  EXPECT_EQ(read->K, written.K);
  EXPECT_LT(read->cam_from_world.rotation.angularDistance(written.cam_from_world.rotation), 1e-15);
  EXPECT_EQ(read->cam_from_world.translation, written.cam_from_world.translation);
  EXPECT_EQ(read->map.width, 7);
  EXPECT_EQ(read->map.depth, written.map.depth);
  EXPECT_EQ(read->map.normal, written.map.normal);
}

TEST(DepthMapFile, RefusesAMissingForeignOrTruncatedFile) {
  testing::TempDir dir;
  std::string error;
  EXPECT_FALSE(ReadDepthMapFile(dir / "none.dmap", &error));
  EXPECT_NE(error.find("none.dmap: cannot open"), std::string::npos) << error;
  testing::WriteText(dir / "foreign.dmap", "P5 7 5 255\n....");
  EXPECT_FALSE(ReadDepthMapFile(dir / "foreign.dmap", &error));
  EXPECT_NE(error.find("foreign.dmap: not a uwsfm depth map"), std::string::npos) << error;
  WriteDepthMapFile(dir / "a.dmap", SomeMap());
  const std::string bytes = testing::ReadText(dir / "a.dmap");
  testing::WriteText(dir / "cut.dmap", bytes.substr(0, bytes.size() - 4));
  EXPECT_FALSE(ReadDepthMapFile(dir / "cut.dmap", &error));
  EXPECT_NE(error.find("cut.dmap: truncated (7x5 pixels expected)"), std::string::npos) << error;
}

}  // namespace
}  // namespace uwsfm
