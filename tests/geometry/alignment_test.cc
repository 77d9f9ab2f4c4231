#include "geometry/alignment.h"

#include <random>

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

TEST(Alignment, RecoversASimilarity) {
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  const Sim3d truth(0.37, Eigen::Quaterniond(0.2, 0.5, -0.3, 0.8), Eigen::Vector3d(10, -4, 2));
  std::vector<Eigen::Vector3d> src, dst;
  for (int i = 0; i < 50; ++i) {
    src.emplace_back(normal(random), normal(random), normal(random));
    dst.push_back(truth * src.back());
  }
  const auto estimate = EstimateSim3d(src, dst);
  ASSERT_TRUE(estimate.has_value());
  EXPECT_NEAR(estimate->scale, 0.37, 1e-12);
  EXPECT_LT(AlignmentRmse(*estimate, src, dst), 1e-12);
  const auto rigid = EstimateRigid3d(src, dst);
  ASSERT_TRUE(rigid.has_value());
  EXPECT_GT(AlignmentRmse(Sim3d(1.0, rigid->rotation, rigid->translation), src, dst), 0.1);
}

TEST(Alignment, RefusesDegenerateInput) {
  EXPECT_FALSE(EstimateSim3d({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}).has_value());
  EXPECT_FALSE(EstimateSim3d({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}).has_value());
}

}  // namespace
}  // namespace uwsfm
