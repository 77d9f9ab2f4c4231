#include "io/ply.h"

#include <gtest/gtest.h>

#include "tests/test_utils.h"

namespace uwsfm {
namespace {

TEST(Ply, BinaryLittleEndianXyzRgb) {
  testing::TempDir dir;
  WritePly(dir / "p.ply", {{1, 2, 3}, {-4, 5.5, 6}}, {{255, 0, 10}, {1, 2, 3}});
  const std::string text = testing::ReadText(dir / "p.ply");
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  ASSERT_EQ(text.substr(0, header.size()), header);
  ASSERT_EQ(text.size(), header.size() + 2 * 15);
  float xyz[3];
  std::memcpy(xyz, text.data() + header.size() + 15, sizeof(xyz));
  EXPECT_EQ(xyz[1], 5.5f);
  EXPECT_EQ(static_cast<unsigned char>(text[header.size() + 12]), 255);
}

// A streamed cloud reads back vertex for vertex (xyz among normals and colours), so does the
// plain writer's; a writer dropped before Finish leaves no file, and a cut file names its gap.
TEST(Ply, AStreamedCloudReadsBackAndAnUnfinishedOneLeavesNothing) {
  testing::TempDir dir;
  {
    PlyStreamWriter writer(dir / "cloud.ply");
    for (int i = 0; i < 1000; ++i) writer.Add({float(i), 0.5f * i, -float(i)}, {0, 0, 1}, {1, 2, 3});
    EXPECT_EQ(writer.Count(), 1000u);
    writer.Finish();
  }
  std::vector<Eigen::Vector3f> read;
  ForEachPlyVertex(dir / "cloud.ply", [&](const Eigen::Vector3f& xyz) { read.push_back(xyz); });
  ASSERT_EQ(read.size(), 1000u);
  EXPECT_EQ(read[999], Eigen::Vector3f(999, 499.5f, -999));
  WritePly(dir / "plain.ply", {{1, 2, 3}}, {{4, 5, 6}});
  read.clear();
  ForEachPlyVertex(dir / "plain.ply", [&](const Eigen::Vector3f& xyz) { read.push_back(xyz); });
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0], Eigen::Vector3f(1, 2, 3));

  { PlyStreamWriter abandoned(dir / "abandoned.ply"); abandoned.Add({1, 2, 3}, {0, 0, 1}, {0, 0, 0}); }
  EXPECT_FALSE(std::filesystem::exists(dir / "abandoned.ply"));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 2u);  // cloud.ply, plain.ply: no temporary left

  const std::string text = testing::ReadText(dir / "cloud.ply");
  testing::WriteText(dir / "cut.ply", text.substr(0, text.size() - 100));
  EXPECT_NE(testing::InputErrorOf([&] { ForEachPlyVertex(dir / "cut.ply", [](const Eigen::Vector3f&) {}); })
                .find("cut.ply: truncated: 996 of 1000 vertices"),
            std::string::npos);
}

}  // namespace
}  // namespace uwsfm
