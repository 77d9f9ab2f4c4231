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

}  // namespace
}  // namespace uwsfm
