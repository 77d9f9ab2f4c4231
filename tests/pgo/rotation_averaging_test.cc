#include "pgo/rotation_averaging.h"

#include <random>
#include <set>

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include "core/angles.h"
namespace uwsfm {
namespace {

Eigen::Quaterniond RandomRotation(std::mt19937& random, double angle_rad) {
  std::normal_distribution<double> normal;
  const Eigen::Vector3d axis = Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, axis));
}

// 500 cameras of random attitude on a 25 x 20 grid, an edge between each pair at most two grid
// steps apart (about 3,000), each measured with 1 degree of noise (RMS angle), 10% of them
// replaced by a wrong rotation of 30 to 180 degrees.
struct ViewGraph {
  std::map<image_t, Eigen::Quaterniond> truth;
  std::vector<RelativeRotation> edges;
  std::set<std::pair<image_t, image_t>> wrong;
};

ViewGraph MakeViewGraph(unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(0, 1);
  std::normal_distribution<double> noise(0, 1 * kDegToRad);
  ViewGraph graph;
  const auto id = [](int x, int y) { return static_cast<image_t>(1 + y * 25 + x); };
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 25; ++x) graph.truth[id(x, y)] = RandomRotation(random, M_PI * uniform(random));
  }
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 25; ++x) {
      for (int dy = 0; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          if ((dy == 0 && dx <= 0) || x + dx < 0 || x + dx >= 25 || y + dy >= 20) continue;
          const image_t a = id(x, y), b = id(x + dx, y + dy);
          RelativeRotation edge{a, b, graph.truth[b] * graph.truth[a].conjugate()};
          if (uniform(random) < 0.1) {
            const double wrong_deg = 30 + 150 * uniform(random);
            edge.cam2_from_cam1 = RandomRotation(random, wrong_deg * kDegToRad) * edge.cam2_from_cam1;
            graph.wrong.insert({a, b});
          } else {
            edge.cam2_from_cam1 = RandomRotation(random, noise(random)) * edge.cam2_from_cam1;
          }
          graph.edges.push_back(edge);
        }
      }
    }
  }
  return graph;
}

// Mean angle between estimated and true rotations (degrees), after the one global rotation
// that best aligns them where the estimate has no frame of its own.
double MeanErrorDeg(const std::map<image_t, Eigen::Quaterniond>& estimate,
                    const std::map<image_t, Eigen::Quaterniond>& truth, bool align) {
  Eigen::Matrix3d gauge = Eigen::Matrix3d::Identity();
  if (align) {
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (const auto& [image_id, rotation] : estimate) {
      sum += (truth.at(image_id).conjugate() * rotation).toRotationMatrix();
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
    gauge = svd.matrixU() * svd.matrixV().transpose();
  }
  double total = 0;
  for (const auto& [image_id, rotation] : estimate) {
    total += (rotation * Eigen::Quaterniond(gauge).conjugate()).angularDistance(truth.at(image_id));
  }
  return total / estimate.size() / kDegToRad;
}

std::size_t Found(const std::vector<std::pair<image_t, image_t>>& flagged,
                  const std::set<std::pair<image_t, image_t>>& wrong) {
  return std::count_if(flagged.begin(), flagged.end(), [&](const auto& edge) { return wrong.count(edge) > 0; });
}

TEST(RotationAveraging, WithoutPriorsRecoversRotationsAndFindsTheWrongEdges) {
  const ViewGraph graph = MakeViewGraph(11);
  RotationAveragingReport report;
  const auto rotations = AverageRotations(graph.edges, {}, {}, &report);
  ASSERT_EQ(rotations.size(), 500u);
  const double error = MeanErrorDeg(rotations, graph.truth, /*align=*/true);
  const std::size_t found = Found(report.outliers, graph.wrong);
  std::printf("%zu edges, %zu wrong; %zu flagged, %zu of them wrong; mean rotation error %.3f deg\n",
              graph.edges.size(), graph.wrong.size(), report.outliers.size(), found, error);
  EXPECT_LT(error, 0.5);  // achieved 0.225 degrees; every wrong edge found, no right one
  EXPECT_GT(found, 0.95 * graph.wrong.size());
  EXPECT_LT(report.outliers.size() - found, 0.02 * (graph.edges.size() - graph.wrong.size()));
}

TEST(RotationAveraging, AttitudePriorsGiveTheFrameAndRejectContradictingEdges) {
  const ViewGraph graph = MakeViewGraph(12);
  std::mt19937 random(5);
  std::normal_distribution<double> noise(0, 2 * kDegToRad);
  std::map<image_t, PosePrior> priors;
  for (const auto& [image_id, rotation] : graph.truth) {
    PosePrior prior;
    prior.cam_from_world.rotation = RandomRotation(random, noise(random)) * rotation;
    prior.covariance.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * std::pow(2 * kDegToRad, 2);
    priors[image_id] = prior;
  }
  RotationAveragingReport report;
  const auto rotations = AverageRotations(graph.edges, priors, {}, &report);
  ASSERT_EQ(rotations.size(), 500u);
  const double error = MeanErrorDeg(rotations, graph.truth, /*align=*/false);
  const std::size_t found = Found(report.rejected_by_priors, graph.wrong) + Found(report.outliers, graph.wrong);
  const std::size_t flagged = report.rejected_by_priors.size() + report.outliers.size();
  std::printf("%zu wrong edges; %zu rejected by the priors, %zu outliers after, %zu of them wrong; mean rotation "
              "error %.3f deg in the priors' frame\n",
              graph.wrong.size(), report.rejected_by_priors.size(), report.outliers.size(), found, error);
  EXPECT_LT(error, 0.5);  // achieved 0.232 degrees; every wrong edge rejected by the priors, and 12 right ones
  EXPECT_GT(found, 0.95 * graph.wrong.size());
  EXPECT_LT(flagged - found, 0.02 * (graph.edges.size() - graph.wrong.size()));
  // The edges, not the priors, make the accuracy: the priors alone are further off.
  std::map<image_t, Eigen::Quaterniond> prior_rotations;
  for (const auto& [image_id, prior] : priors) prior_rotations[image_id] = prior.cam_from_world.rotation;
  const double prior_error = MeanErrorDeg(prior_rotations, graph.truth, false);
  std::printf("the priors' own mean error %.3f deg\n", prior_error);
  EXPECT_LT(error, 0.5 * prior_error);
}

}  // namespace
}  // namespace uwsfm
