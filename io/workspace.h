#pragma once

#include <filesystem>
#include <optional>

namespace uwsfm {

// The files of a survey workspace (DESIGN.md "Workspace"), in one place.
struct Workspace {
  std::filesystem::path root;

  std::filesystem::path Images() const { return root / "images"; }
  std::filesystem::path Normalized() const { return root / "normalized"; }
  std::filesystem::path Navigation() const { return root / "nav.csv"; }
  std::filesystem::path ImageTimes() const { return root / "image_times.csv"; }
  std::filesystem::path CameraYaml() const { return root / "camera.yaml"; }
  std::filesystem::path RigYaml() const { return root / "rig.yaml"; }
  std::filesystem::path GroundTruth() const { return root / "gt_poses.csv"; }
  std::filesystem::path GroundTruthTerrain() const { return root / "gt_terrain.tif"; }   // simulated surveys
  std::filesystem::path GroundTruthBoulders() const { return root / "gt_boulders.csv"; }
  std::filesystem::path Database() const { return root / "database.db"; }
  std::filesystem::path PriorsCsv() const { return root / "priors.csv"; }
  std::filesystem::path Clusters() const { return root / "clusters"; }
  std::filesystem::path Sparse() const { return root / "sparse"; }
  std::filesystem::path Dense() const { return root / "dense"; }

  // The images the products (dense, export) are made of: colour-normalized where they exist.
  std::optional<std::filesystem::path> ProductImages() const {
    if (std::filesystem::is_directory(Normalized())) return Normalized();
    if (std::filesystem::is_directory(Images())) return Images();
    return std::nullopt;
  }
  std::filesystem::path Reports() const { return root / "reports"; }
};

}  // namespace uwsfm
