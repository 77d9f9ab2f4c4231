#include "mapper/track_completion.h"

#include <algorithm>

namespace uwsfm {
namespace {

std::uint64_t Key(const TrackElement& element) {
  return (static_cast<std::uint64_t>(element.image_id) << 32) | element.point2D_idx;
}

bool Fits(const Reconstruction& model, const TrackElement& element, const Eigen::Vector3d& xyz, double max_error_px) {
  const Image& image = model.GetImage(element.image_id);
  const auto pixel = model.GetCamera(image.camera_id).ImgFromPoint(image.cam_from_world * xyz);
  return pixel && (*pixel - image.points2D[element.point2D_idx].xy).norm() <= max_error_px;
}

// A 2D point that may join a track: in a registered image of the model, with no point yet.
bool IsFree(const Reconstruction& model, const TrackElement& element) {
  if (!model.HasImage(element.image_id)) return false;
  const Image& image = model.GetImage(element.image_id);
  return image.registered && !image.points2D[element.point2D_idx].HasPoint3D();
}

}  // namespace

std::vector<point3D_t> PointsSeenBy(const Reconstruction& model, const std::set<image_t>& images) {
  std::vector<point3D_t> points;
  if (images.empty()) {
    for (const auto& [point3D_id, point] : model.Points3D()) points.push_back(point3D_id);
  } else {
    for (const image_t image_id : images) {
      for (const Point2D& point2D : model.GetImage(image_id).points2D) {
        if (point2D.HasPoint3D()) points.push_back(point2D.point3D_id);
      }
    }
  }
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  return points;
}

std::size_t CompleteTracks(const CorrespondenceGraph& graph, const TrackCompletionOptions& options,
                           const std::vector<point3D_t>& points, Reconstruction* model) {
  std::size_t completed = 0;
  // A track and the chains of matches around it are a few dozen 2D points: small vectors, reused.
  std::vector<image_t> seen;
  std::vector<std::uint64_t> visited;
  std::vector<std::pair<TrackElement, int>> frontier;  // a 2D point and how many matches from the track
  const auto contains = [](const auto& values, const auto& value) {
    return std::find(values.begin(), values.end(), value) != values.end();
  };
  for (const point3D_t point3D_id : points) {
    if (!model->HasPoint3D(point3D_id)) continue;
    const Point3D& point = model->GetPoint3D(point3D_id);
    seen.clear();
    visited.clear();
    frontier.clear();
    for (const TrackElement& element : point.track) {
      seen.push_back(element.image_id);
      visited.push_back(Key(element));
      frontier.push_back({element, 0});
    }
    for (std::size_t next = 0; next < frontier.size(); ++next) {  // breadth first
      const auto [element, depth] = frontier[next];
      if (depth >= options.max_transitivity) continue;
      for (const TrackElement& match : graph.Matches(element.image_id, element.point2D_idx)) {
        if (contains(visited, Key(match))) continue;
        visited.push_back(Key(match));
        const bool joins = IsFree(*model, match) && !contains(seen, match.image_id) &&
                           Fits(*model, match, point.xyz, options.max_reprojection_error_px);
        if (joins) {
          model->AddObservation(point3D_id, match);
          seen.push_back(match.image_id);
          ++completed;
        }
        frontier.push_back({match, joins ? 0 : depth + 1});  // an observation's matches are the track's
      }
    }
  }
  return completed;
}

std::optional<point3D_t> TryMergePoints(point3D_t a, point3D_t b, double max_error_px, Reconstruction* model) {
  if (a == b || !model->HasPoint3D(a) || !model->HasPoint3D(b)) return std::nullopt;
  const Point3D& first = model->GetPoint3D(a);
  const Point3D& second = model->GetPoint3D(b);
  for (const TrackElement& element : second.track) {
    const auto same_image = [&](const TrackElement& e) { return e.image_id == element.image_id; };
    if (std::any_of(first.track.begin(), first.track.end(), same_image)) return std::nullopt;
  }
  const double wa = static_cast<double>(first.track.size()), wb = static_cast<double>(second.track.size());
  const Eigen::Vector3d xyz = (wa * first.xyz + wb * second.xyz) / (wa + wb);  // where MergePoints3D puts it
  for (const auto* track : {&first.track, &second.track}) {
    for (const TrackElement& element : *track) {
      if (!Fits(*model, element, xyz, max_error_px)) return std::nullopt;
    }
  }
  return model->MergePoints3D(a, b);
}

std::size_t MergeTracks(const CorrespondenceGraph& graph, const TrackCompletionOptions& options,
                        const std::vector<point3D_t>& points, Reconstruction* model) {
  std::size_t merged = 0;
  for (point3D_t point3D_id : points) {
    // After a merge the merged point is looked at again: it may now fit a third.
    for (bool again = true; again && model->HasPoint3D(point3D_id);) {
      again = false;
      const std::vector<TrackElement> track = model->GetPoint3D(point3D_id).track;
      for (std::size_t k = 0; k < track.size() && !again; ++k) {
        for (const TrackElement& match : graph.Matches(track[k].image_id, track[k].point2D_idx)) {
          if (!model->HasImage(match.image_id)) continue;
          const Point2D& other = model->GetImage(match.image_id).points2D[match.point2D_idx];
          if (!other.HasPoint3D() || other.point3D_id == point3D_id) continue;
          if (const auto joined = TryMergePoints(point3D_id, other.point3D_id, options.max_reprojection_error_px, model)) {
            point3D_id = *joined;
            ++merged;
            again = true;
            break;
          }
        }
      }
    }
  }
  return merged;
}

TrackCompletionReport CompleteAndMergeTracks(const CorrespondenceGraph& graph, const TrackCompletionOptions& options,
                                             const std::vector<point3D_t>& points, Reconstruction* model) {
  TrackCompletionReport report;
  report.completed = CompleteTracks(graph, options, points, model);
  report.merged = MergeTracks(graph, options, points, model);
  return report;
}

}  // namespace uwsfm
