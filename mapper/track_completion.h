#pragma once

#include <optional>
#include <set>
#include <vector>

#include "core/reconstruction.h"
#include "mapper/correspondence_graph.h"

namespace uwsfm {

// COLMAP's triangulator completes and merges tracks after every adjustment: poses that improved
// since a point was made let more of its matches fit, and two points made from two halves of one
// chain of matches turn out to be one. Without it a model's tracks are 20-25% shorter and its
// poses less constrained.
struct TrackCompletionOptions {
  // An observation joins a track, and two points merge, where every observation then reprojects
  // within this (COLMAP's complete_max_reproj_error and merge_max_reproj_error).
  double max_reprojection_error_px = 4.0;
  // How far along chains of matches a track looks for observations: its observations' matches,
  // their matches, ..., this deep (COLMAP's complete_max_transitivity).
  int max_transitivity = 5;
};

struct TrackCompletionReport {
  std::size_t completed = 0;  // observations added to tracks
  std::size_t merged = 0;     // points merged into another
};

// The points with an observation in one of `images` (empty: every point), ascending.
std::vector<point3D_t> PointsSeenBy(const Reconstruction& model, const std::set<image_t>& images);

// Adds to each point's track the 2D points its observations are matched to (directly or through
// up to max_transitivity matches): in registered images that the track does not see yet, with no
// point of their own, where they reproject within the threshold.
std::size_t CompleteTracks(const CorrespondenceGraph& graph, const TrackCompletionOptions& options,
                           const std::vector<point3D_t>& points, Reconstruction* model);

// Joins points `a` and `b` where their tracks share no image and the merged point (their mean,
// weighted by track length) reprojects within `max_error_px` in every observation; the merged
// point's id, or none.
std::optional<point3D_t> TryMergePoints(point3D_t a, point3D_t b, double max_error_px, Reconstruction* model);

// Merges each point with the points that its observations' matches belong to, where TryMergePoints
// accepts, and the merged point again with its matches' points.
std::size_t MergeTracks(const CorrespondenceGraph& graph, const TrackCompletionOptions& options,
                        const std::vector<point3D_t>& points, Reconstruction* model);

// Both, in that order (a completed track reaches points to merge with).
TrackCompletionReport CompleteAndMergeTracks(const CorrespondenceGraph& graph, const TrackCompletionOptions& options,
                                             const std::vector<point3D_t>& points, Reconstruction* model);

}  // namespace uwsfm
