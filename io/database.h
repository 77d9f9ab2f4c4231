#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/camera.h"
#include "core/feature_types.h"
#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "core/view_graph.h"

struct sqlite3;
struct sqlite3_stmt;

namespace uwsfm {

// The world frame's origin on the WGS84 ellipsoid (DESIGN.md: ENU at the sea surface, h = 0).
struct GeodeticOrigin {
  double lat_deg = 0, lon_deg = 0;
};

// One row of the images table: what the database knows of an image before reconstruction.
struct DatabaseImage {
  image_t image_id = 0;
  std::string name;
  camera_t camera_id = 0;
};

// WS/database.db: SQLite in COLMAP 3.8's schema, so `colmap` opens and maps it, plus our
// table `pose_priors` with each image's 6-DoF prior cam_from_world and its 6x6 covariance.
// The images table's prior_q* columns hold the prior's cam_from_world rotation and prior_t*
// the prior camera centre in world (ENU) coordinates: the position COLMAP's spatial matcher
// and model_aligner read.
//
// WAL journal, so readers see a consistent state while a stage writes; prepared statements;
// every call is serialized by an internal mutex, so one Database may be shared by threads.
// Use a Transaction around bulk writes: it is both faster and all-or-nothing.
class Database {
 public:
  enum class Access {
    kReadWrite,  // opens or creates, creates missing tables, WAL journal
    // Reads what is there and never writes, nor switches the journal: what a job on another
    // host opens over a shared disk, where SQLite's WAL (shared memory) does not work.
    kReadOnly,
  };
  explicit Database(const std::string& path, Access access = Access::kReadWrite);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::string& Path() const { return path_; }

  // Folds the WAL into the file and switches to a rollback journal, so that jobs on other hosts
  // can open it read-only (`map --emit-jobs`). The next read-write open goes back to WAL.
  void LeaveWalMode();

  // New ids are assigned by SQLite unless use_given_id is set.
  camera_t WriteCamera(const Camera& camera, bool use_given_id = false);
  void UpdateCamera(const Camera& camera);
  std::vector<Camera> ReadAllCameras() const;
  std::optional<Camera> ReadCamera(camera_t camera_id) const;

  image_t WriteImage(const DatabaseImage& image, bool use_given_id = false);
  std::vector<DatabaseImage> ReadAllImages() const;
  std::optional<DatabaseImage> ReadImageWithName(const std::string& name) const;
  std::size_t NumImages() const;

  void WritePosePrior(image_t image_id, const PosePrior& prior);
  std::optional<PosePrior> ReadPosePrior(image_t image_id) const;
  std::map<image_t, PosePrior> ReadAllPosePriors() const;
  void DeletePosePrior(image_t image_id);

  // Written by the priors stage; empty where the navigation is in a local x,y,z frame.
  void WriteWorldOrigin(const std::optional<GeodeticOrigin>& origin);
  std::optional<GeodeticOrigin> ReadWorldOrigin() const;

  void WriteKeypoints(image_t image_id, const FeatureKeypoints& keypoints);
  FeatureKeypoints ReadKeypoints(image_t image_id) const;
  bool ExistsKeypoints(image_t image_id) const;
  void WriteDescriptors(image_t image_id, const FeatureDescriptors& descriptors);
  FeatureDescriptors ReadDescriptors(image_t image_id) const;
  bool ExistsDescriptors(image_t image_id) const;

  // Matches are stored for the pair in id order; read back for the order asked.
  void WriteMatches(image_t image_id1, image_t image_id2, const FeatureMatches& matches);
  FeatureMatches ReadMatches(image_t image_id1, image_t image_id2) const;
  bool ExistsMatches(image_t image_id1, image_t image_id2) const;
  void WriteTwoViewGeometry(image_t image_id1, image_t image_id2, const TwoViewGeometry& geometry);
  std::optional<TwoViewGeometry> ReadTwoViewGeometry(image_t image_id1, image_t image_id2) const;
  bool ExistsTwoViewGeometry(image_t image_id1, image_t image_id2) const;
  // Every pair's matches and two-view geometry, so a new matching run keeps no pair it did not select.
  void DeleteAllMatches();

  // Every pair with matches, its match count and verified inlier count (0 where unverified or
  // failed): the view graph, from row counts only, without loading any match data. Read once
  // and kept: scanning the pair tables touches a page per pair (seconds at 10,000 images), and
  // every cluster job asks for it. This object's writes of matches or geometries drop the copy;
  // another connection's writes to the same file are not seen.
  ViewGraph ReadViewGraph() const;
  // The view graph's pairs of at least min_inliers inliers among `images` (all where empty), by
  // pair id, without copying the survey's graph: what a cluster job reads.
  std::vector<ImagePair> ReadImagePairsWithin(const std::set<image_t>& images, int min_inliers) const;

  // All-or-nothing group of writes; rolls back unless Commit is called.
  class Transaction {
   public:
    explicit Transaction(Database* database);
    ~Transaction();
    void Commit();

   private:
    Database* database_;
    std::unique_lock<std::recursive_mutex> lock_;
    bool committed_ = false;
  };

 private:
  class Statement;
  Statement& Prepare(const std::string& sql) const;
  void Execute(const std::string& sql) const;
  void CheckSchema() const;  // throws InputError for another tool's tables
  std::set<std::string> ColumnsOf(const std::string& table) const;  // lower-cased names
  void CreateTables() const;
  // The port_housings row of a camera (none: central); called with the mutex held.
  void WritePortHousing(camera_t camera_id, const PortHousing& housing);
  void ReadPortHousing(Camera* camera) const;
  const ViewGraph& CachedViewGraph() const;  // read on first use; called with the mutex held

  std::string path_;
  bool has_port_housings_ = false;  // a read-only database of another tool may lack the table
  sqlite3* connection_ = nullptr;
  mutable std::recursive_mutex mutex_;
  mutable std::unordered_map<std::string, std::unique_ptr<Statement>> statements_;
  mutable std::optional<ViewGraph> view_graph_;  // ReadViewGraph's, until a write of a pair
};

}  // namespace uwsfm
