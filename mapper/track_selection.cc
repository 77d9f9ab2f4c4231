#include "mapper/track_selection.h"

#include <algorithm>
#include <tuple>
#include <unordered_set>

namespace uwsfm {

std::vector<point3D_t> SelectTracks(const Reconstruction& model, const TrackSelectionOptions& options) {
  const int cells_per_side = std::max(1, options.grid_cells);
  // Longer first (up to long_track), then lower error, then lower id: a total, deterministic order.
  const auto rank = [&](point3D_t point3D_id) {
    const Point3D& point = model.GetPoint3D(point3D_id);
    const int length = std::min(static_cast<int>(point.track.size()), options.long_track);
    return std::make_tuple(-length, point.error, point3D_id);
  };
  std::unordered_set<point3D_t> selected;
  std::vector<int> selected_in_cell;
  std::vector<std::vector<point3D_t>> candidates;
  for (const image_t image_id : model.RegisteredImageIds()) {
    const Image& image = model.GetImage(image_id);
    const Camera& camera = model.GetCamera(image.camera_id);
    selected_in_cell.assign(cells_per_side * cells_per_side, 0);
    candidates.assign(selected_in_cell.size(), {});
    const auto cell_of = [&](double coordinate, int size) {
      return std::clamp(static_cast<int>(coordinate / std::max(size, 1) * cells_per_side), 0, cells_per_side - 1);
    };
    for (const Point2D& point2D : image.points2D) {
      if (!point2D.HasPoint3D()) continue;
      const int cell = cell_of(point2D.xy.y(), camera.height) * cells_per_side + cell_of(point2D.xy.x(), camera.width);
      if (selected.count(point2D.point3D_id)) {
        ++selected_in_cell[cell];
      } else {
        candidates[cell].push_back(point2D.point3D_id);
      }
    }
    for (std::size_t cell = 0; cell < candidates.size(); ++cell) {
      std::vector<point3D_t>& cell_candidates = candidates[cell];
      const int wanted = std::min<int>(options.observations_per_cell - selected_in_cell[cell], cell_candidates.size());
      if (wanted <= 0) continue;
      const auto better = [&](point3D_t a, point3D_t b) { return rank(a) < rank(b); };
      std::partial_sort(cell_candidates.begin(), cell_candidates.begin() + wanted, cell_candidates.end(), better);
      selected.insert(cell_candidates.begin(), cell_candidates.begin() + wanted);
    }
  }
  std::vector<point3D_t> sorted(selected.begin(), selected.end());
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

std::vector<point3D_t> UnselectedPoints(const Reconstruction& model, const std::vector<point3D_t>& selected) {
  std::vector<point3D_t> others;
  others.reserve(model.Points3D().size() - std::min(selected.size(), model.Points3D().size()));
  for (const auto& [point3D_id, point] : model.Points3D()) {
    if (!std::binary_search(selected.begin(), selected.end(), point3D_id)) others.push_back(point3D_id);
  }
  std::sort(others.begin(), others.end());
  return others;
}

}  // namespace uwsfm
