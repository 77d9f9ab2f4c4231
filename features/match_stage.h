#pragma once

#include <string>
#include <vector>

#include "features/descriptor_matching.h"
#include "features/pairing.h"
#include "geometry/two_view.h"
#include "io/workspace.h"

namespace uwsfm {

struct MatchOptions {
  Workspace workspace;
  PairingOptions pairing;
  DescriptorMatchOptions descriptors;
  TwoViewOptions verification;
  std::size_t cache_images = 200;  // images whose descriptors stay in memory
  bool overwrite = false;          // redo pairs that were verified before
  int threads = 0;
};

struct MatchSummary {
  std::size_t pairs = 0;          // selected
  std::size_t already_done = 0;   // kept from an earlier run
  std::size_t matched = 0;        // tried in this run
  std::size_t verified = 0;       // over all selected pairs
  double mean_inliers = 0;        // of verified pairs
  std::vector<std::string> images_without_verified_pair;
  double seconds = 0;
};

// `uwsfm match`: pair selection, descriptor matching and geometric verification of every pair,
// in parallel over pairs with descriptors cached, written to the database (matches and
// two_view_geometries) in transactions of a few hundred pairs, so an interrupted run keeps what
// it finished and a re-run resumes.
MatchSummary RunMatch(const MatchOptions& options);

}  // namespace uwsfm
