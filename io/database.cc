#include "io/database.h"

#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <cctype>
#include <set>
#include <cstring>
#include <stdexcept>

#include "core/error.h"

namespace uwsfm {

// A prepared statement, reset after each use so it can be cached.
class Database::Statement {
 public:
  Statement(sqlite3* connection, const std::string& sql, const std::string& path) : path_(path) {
    if (const int result = sqlite3_prepare_v2(connection, sql.c_str(), -1, &statement_, nullptr); result != SQLITE_OK) {
      // Our SQL is fixed: where it does not prepare, the file's tables are not the ones we write.
      if ((result & 0xff) == SQLITE_ERROR) {
        throw InputError(path_ + ": not a database uwsfm or COLMAP wrote (" + sqlite3_errmsg(connection) + ")");
      }
      ThrowFor(result, sqlite3_errmsg(connection), " in: " + sql);
    }
  }
  ~Statement() { sqlite3_finalize(statement_); }

  Statement& Bind(int index, std::int64_t value) { return Check(sqlite3_bind_int64(statement_, index, value)); }
  Statement& Bind(int index, double value) {
    // NaN means "unknown": SQLite stores it as NULL anyway; say so explicitly.
    if (std::isnan(value)) return Check(sqlite3_bind_null(statement_, index));
    return Check(sqlite3_bind_double(statement_, index, value));
  }
  Statement& Bind(int index, const std::string& value) {
    return Check(sqlite3_bind_text(statement_, index, value.c_str(), static_cast<int>(value.size()), SQLITE_TRANSIENT));
  }
  Statement& BindBlob(int index, const void* data, std::size_t bytes) {
    return Check(sqlite3_bind_blob64(statement_, index, data, bytes, SQLITE_TRANSIENT));
  }
  Statement& BindNull(int index) { return Check(sqlite3_bind_null(statement_, index)); }

  // True while there is a row to read.
  bool Step() {
    const int result = sqlite3_step(statement_);
    if (result == SQLITE_ROW) return true;
    if (result == SQLITE_DONE) return false;
    const std::string message = sqlite3_errmsg(sqlite3_db_handle(statement_));
    Reset();
    ThrowFor(result, message, "");
  }
  void Run() {
    Step();
    Reset();
  }
  void Reset() {
    sqlite3_reset(statement_);
    sqlite3_clear_bindings(statement_);
  }

  std::int64_t Int(int column) const { return sqlite3_column_int64(statement_, column); }
  double Double(int column) const {
    return sqlite3_column_type(statement_, column) == SQLITE_NULL ? std::nan("") : sqlite3_column_double(statement_, column);
  }
  std::string Text(int column) const {
    const auto* text = sqlite3_column_text(statement_, column);
    return text ? reinterpret_cast<const char*>(text) : "";
  }
  // Copies a blob into count values of T; throws if its size differs.
  template <typename T>
  void Blob(int column, T* values, std::size_t count) const {
    const std::size_t bytes = static_cast<std::size_t>(sqlite3_column_bytes(statement_, column));
    if (bytes != count * sizeof(T)) {
      throw InputError(path_ + ": blob of " + std::to_string(bytes) + " bytes where " +
                       std::to_string(count * sizeof(T)) + " were expected");
    }
    if (bytes > 0) std::memcpy(values, sqlite3_column_blob(statement_, column), bytes);
  }
  std::size_t BlobBytes(int column) const { return static_cast<std::size_t>(sqlite3_column_bytes(statement_, column)); }

 private:
  // A damaged file is bad input (exit 2); a full disk or a lock is not.
  [[noreturn]] void ThrowFor(int result, const std::string& message, const std::string& context) const {
    const int primary = result & 0xff;
    if (primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB) {
      throw InputError(path_ + ": the database is damaged (" + message + ")");
    }
    throw std::runtime_error(path_ + ": " + message + context);
  }

  Statement& Check(int result) {
    if (result != SQLITE_OK) throw std::runtime_error(path_ + ": cannot bind a value");
    return *this;
  }
  std::string path_;
  sqlite3_stmt* statement_ = nullptr;
};

namespace {

// The rows a reader must reset, however it leaves (an exception included).
struct ResetOnExit {
  ~ResetOnExit() { reset(); }
  std::function<void()> reset;
};

// Matrices are stored row-major, as COLMAP does.
std::array<double, 9> RowMajor(const Eigen::Matrix3d& matrix) {
  std::array<double, 9> values;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) values[3 * r + c] = matrix(r, c);
  }
  return values;
}

Eigen::Matrix3d FromRowMajor(const double* values) {
  Eigen::Matrix3d matrix;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) matrix(r, c) = values[3 * r + c];
  }
  return matrix;
}

// The geometry of the pair as seen from the other image.
TwoViewGeometry Inverted(TwoViewGeometry geometry) {
  geometry.F.transposeInPlace();
  geometry.E.transposeInPlace();
  if (geometry.H.determinant() != 0) geometry.H = geometry.H.inverse().eval();
  geometry.cam2_from_cam1 = geometry.cam2_from_cam1.Inverse();
  for (FeatureMatch& match : geometry.inlier_matches) std::swap(match.point2D_idx1, match.point2D_idx2);
  return geometry;
}

}  // namespace

Database::Database(const std::string& path, Access access) : path_(path) {
  const bool read_only = access == Access::kReadOnly;
  const int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &connection_, flags, nullptr) != SQLITE_OK) {
    const std::string message = connection_ ? sqlite3_errmsg(connection_) : "out of memory";
    sqlite3_close(connection_);
    throw InputError(path + ": cannot open database: " + message);
  }
  sqlite3_busy_timeout(connection_, 60000);
  try {
    CheckSchema();
    if (!read_only) {
      Execute("PRAGMA journal_mode=WAL");
      Execute("PRAGMA synchronous=NORMAL");
      Execute("PRAGMA foreign_keys=ON");
      CreateTables();
    }
    has_port_housings_ = !ColumnsOf("port_housings").empty();
  } catch (const InputError&) {
    statements_.clear();
    sqlite3_close(connection_);
    throw;
  } catch (const std::exception&) {
    const std::string message = sqlite3_errmsg(connection_);  // SQLite's reason, without our SQL
    statements_.clear();
    sqlite3_close(connection_);
    throw InputError(path + ": not a usable database (" + message + ")");
  }
}

void Database::LeaveWalMode() {
  std::lock_guard lock(mutex_);
  Execute("PRAGMA wal_checkpoint(TRUNCATE)");
  Execute("PRAGMA journal_mode=DELETE");
}

Database::~Database() {
  statements_.clear();
  sqlite3_close(connection_);
}

void Database::Execute(const std::string& sql) const {
  char* error = nullptr;
  if (sqlite3_exec(connection_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : "unknown error";
    sqlite3_free(error);
    throw std::runtime_error(path_ + ": " + message);
  }
}

Database::Statement& Database::Prepare(const std::string& sql) const {
  auto& statement = statements_[sql];
  if (!statement) statement = std::make_unique<Statement>(connection_, sql, path_);
  return *statement;
}

void Database::CheckSchema() const {
  // The columns this class reads, per table; a table of the same name without them is another
  // tool's, and adding ours beside it would change a file that is not ours.
  static const std::vector<std::pair<std::string, std::vector<std::string>>> kColumns = {
      {"cameras", {"camera_id", "model", "width", "height", "params", "prior_focal_length"}},
      {"images", {"image_id", "name", "camera_id"}},
      {"keypoints", {"image_id", "rows", "cols", "data"}},
      {"descriptors", {"image_id", "rows", "cols", "data"}},
      {"matches", {"pair_id", "rows", "cols", "data"}},
      {"two_view_geometries", {"pair_id", "rows", "cols", "data", "config", "F", "E", "H", "qvec", "tvec"}},
      {"pose_priors", {"image_id", "qw", "qx", "qy", "qz", "tx", "ty", "tz", "covariance"}},
      {"world_origin", {"id", "lat", "lon"}},
      {"port_housings", {"camera_id", "type", "params", "n_air", "n_glass", "n_water"}},
  };
  std::vector<std::string> tables;
  Statement& list = Prepare("SELECT lower(name) FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' ORDER BY name");
  while (list.Step()) tables.push_back(list.Text(0));
  list.Reset();
  if (tables.empty()) return;  // a new database
  const auto has = [&](const std::string& table) { return std::find(tables.begin(), tables.end(), table) != tables.end(); };
  for (const char* required : {"cameras", "images"}) {
    if (!has(required)) {
      std::string found;
      for (const std::string& table : tables) found += (found.empty() ? "" : ", ") + table;
      throw InputError(path_ + ": not a COLMAP database: no table '" + required + "' (its tables: " + found + ")");
    }
  }
  for (const auto& [table, columns] : kColumns) {
    if (!has(table)) continue;
    const std::set<std::string> present = ColumnsOf(table);
    for (const std::string& column : columns) {
      std::string lower = column;
      std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
      if (!present.count(lower)) {
        throw InputError(path_ + ": not a COLMAP database: table '" + table + "' has no column '" + column + "'");
      }
    }
  }
}

// SQL compares column names case-insensitively, and so does this (as CheckSchema's table names).
std::set<std::string> Database::ColumnsOf(const std::string& table) const {
  std::set<std::string> columns;
  Statement& info = Prepare("SELECT lower(name) FROM pragma_table_info('" + table + "')");
  while (info.Step()) columns.insert(info.Text(0));
  info.Reset();
  return columns;
}

void Database::CreateTables() const {
  // COLMAP 3.8's schema, verbatim in meaning (checked against `colmap database_creator`).
  Execute(
      "CREATE TABLE IF NOT EXISTS cameras (camera_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,"
      " model INTEGER NOT NULL, width INTEGER NOT NULL, height INTEGER NOT NULL, params BLOB,"
      " prior_focal_length INTEGER NOT NULL);"
      "CREATE TABLE IF NOT EXISTS images (image_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,"
      " name TEXT NOT NULL UNIQUE, camera_id INTEGER NOT NULL, prior_qw REAL, prior_qx REAL,"
      " prior_qy REAL, prior_qz REAL, prior_tx REAL, prior_ty REAL, prior_tz REAL,"
      " CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647),"
      " FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));"
      "CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);"
      "CREATE TABLE IF NOT EXISTS keypoints (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,"
      " cols INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);"
      "CREATE TABLE IF NOT EXISTS descriptors (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,"
      " cols INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);"
      "CREATE TABLE IF NOT EXISTS matches (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,"
      " cols INTEGER NOT NULL, data BLOB);"
      "CREATE TABLE IF NOT EXISTS two_view_geometries (pair_id INTEGER PRIMARY KEY NOT NULL,"
      " rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, config INTEGER NOT NULL, F BLOB, E BLOB,"
      " H BLOB, qvec BLOB, tvec BLOB);"
      // Ours: the full 6-DoF prior, which COLMAP's images table cannot hold.
      "CREATE TABLE IF NOT EXISTS pose_priors (image_id INTEGER PRIMARY KEY NOT NULL,"
      " qw REAL NOT NULL, qx REAL NOT NULL, qy REAL NOT NULL, qz REAL NOT NULL,"
      " tx REAL NOT NULL, ty REAL NOT NULL, tz REAL NOT NULL, covariance BLOB NOT NULL,"
      " altitude REAL, altitude_std REAL,"
      " FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);"
      // Ours: the geodetic origin of the world (ENU) frame, one row; none for a local x,y,z frame.
      "CREATE TABLE IF NOT EXISTS world_origin (id INTEGER PRIMARY KEY CHECK (id = 1), lat REAL NOT NULL,"
      " lon REAL NOT NULL);"
      // Ours: the port a camera looks through (DESIGN.md), beside COLMAP's row of the inner camera;
      // params in PortHousing::Params()' order. No row: a central camera.
      "CREATE TABLE IF NOT EXISTS port_housings (camera_id INTEGER PRIMARY KEY NOT NULL, type TEXT NOT NULL,"
      " params BLOB NOT NULL, n_air REAL NOT NULL, n_glass REAL NOT NULL, n_water REAL NOT NULL,"
      " FOREIGN KEY(camera_id) REFERENCES cameras(camera_id) ON DELETE CASCADE);");
  // Databases written before the altitude, time and fix columns existed gain them (empty: none).
  const std::set<std::string> columns = ColumnsOf("pose_priors");
  for (const char* column : {"altitude", "altitude_std", "time", "fix"}) {
    if (!columns.count(column)) Execute(std::string("ALTER TABLE pose_priors ADD COLUMN ") + column + " REAL;");
  }
}

camera_t Database::WriteCamera(const Camera& camera, bool use_given_id) {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare(
      "INSERT INTO cameras(camera_id, model, width, height, params, prior_focal_length) VALUES(?, ?, ?, ?, ?, ?)");
  if (use_given_id) {
    statement.Bind(1, static_cast<std::int64_t>(camera.camera_id));
  } else {
    statement.BindNull(1);
  }
  statement.Bind(2, static_cast<std::int64_t>(camera.model_id))
      .Bind(3, static_cast<std::int64_t>(camera.width))
      .Bind(4, static_cast<std::int64_t>(camera.height))
      .BindBlob(5, camera.params.data(), camera.params.size() * sizeof(double))
      .Bind(6, static_cast<std::int64_t>(camera.has_prior_focal_length));
  statement.Run();
  const auto camera_id = static_cast<camera_t>(sqlite3_last_insert_rowid(connection_));
  WritePortHousing(camera_id, camera.housing);
  return camera_id;
}

void Database::WritePortHousing(camera_t camera_id, const PortHousing& housing) {
  Prepare("DELETE FROM port_housings WHERE camera_id=?").Bind(1, static_cast<std::int64_t>(camera_id)).Run();
  if (!housing.IsRefractive()) return;
  const std::array<double, kPortNumParams> params = housing.Params();
  Prepare("INSERT INTO port_housings(camera_id, type, params, n_air, n_glass, n_water) VALUES(?, ?, ?, ?, ?, ?)")
      .Bind(1, static_cast<std::int64_t>(camera_id))
      .Bind(2, std::string(PortTypeName(housing.type)))
      .BindBlob(3, params.data(), params.size() * sizeof(double))
      .Bind(4, housing.indices.air)
      .Bind(5, housing.indices.glass)
      .Bind(6, housing.indices.water)
      .Run();
}

void Database::ReadPortHousing(Camera* camera) const {
  if (!has_port_housings_) return;
  Statement& statement = Prepare("SELECT type, params, n_air, n_glass, n_water FROM port_housings WHERE camera_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(camera->camera_id));
  if (!statement.Step()) return;
  const std::string where = path_ + ": port_housings: camera " + std::to_string(camera->camera_id);
  if (statement.BlobBytes(1) != kPortNumParams * sizeof(double)) {
    throw InputError(where + ": params must be " + std::to_string(kPortNumParams) + " numbers");
  }
  std::array<double, kPortNumParams> params{};
  statement.Blob(1, params.data(), params.size());
  std::string error;
  const std::optional<PortHousing> housing = PortHousingFromStored(
      statement.Text(0), params.data(), {statement.Double(2), statement.Double(3), statement.Double(4)}, &error);
  if (!housing) throw InputError(where + ": " + error);
  camera->housing = *housing;
}

void Database::UpdateCamera(const Camera& camera) {
  std::lock_guard lock(mutex_);
  Prepare("UPDATE cameras SET model=?, width=?, height=?, params=?, prior_focal_length=? WHERE camera_id=?")
      .Bind(1, static_cast<std::int64_t>(camera.model_id))
      .Bind(2, static_cast<std::int64_t>(camera.width))
      .Bind(3, static_cast<std::int64_t>(camera.height))
      .BindBlob(4, camera.params.data(), camera.params.size() * sizeof(double))
      .Bind(5, static_cast<std::int64_t>(camera.has_prior_focal_length))
      .Bind(6, static_cast<std::int64_t>(camera.camera_id))
      .Run();
  WritePortHousing(camera.camera_id, camera.housing);
}

namespace {

template <typename Statement>
Camera CameraFromRow(const Statement& statement, const std::string& path) {
  Camera camera;
  camera.camera_id = static_cast<camera_t>(statement.Int(0));
  const std::optional<CameraModelId> model = CameraModelIdFromInt(static_cast<int>(statement.Int(1)));
  if (!model) {
    throw InputError(path + ": cameras: camera " + std::to_string(camera.camera_id) + " has unknown model id " +
                     std::to_string(statement.Int(1)) + " (known: " + SupportedCameraModelNames() + ")");
  }
  camera.model_id = *model;
  camera.width = static_cast<int>(statement.Int(2));
  camera.height = static_cast<int>(statement.Int(3));
  camera.params.resize(CameraModelNumParams(camera.model_id));
  statement.Blob(4, camera.params.data(), camera.params.size());
  camera.has_prior_focal_length = statement.Int(5) != 0;
  return camera;
}

}  // namespace

std::vector<Camera> Database::ReadAllCameras() const {
  std::lock_guard lock(mutex_);
  Statement& statement =
      Prepare("SELECT camera_id, model, width, height, params, prior_focal_length FROM cameras ORDER BY camera_id");
  ResetOnExit reset{[&] { statement.Reset(); }};
  std::vector<Camera> cameras;
  while (statement.Step()) cameras.push_back(CameraFromRow(statement, path_));
  for (Camera& camera : cameras) ReadPortHousing(&camera);
  return cameras;
}

std::optional<Camera> Database::ReadCamera(camera_t camera_id) const {
  std::lock_guard lock(mutex_);
  Statement& statement =
      Prepare("SELECT camera_id, model, width, height, params, prior_focal_length FROM cameras WHERE camera_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(camera_id));
  if (!statement.Step()) return std::nullopt;
  Camera camera = CameraFromRow(statement, path_);
  ReadPortHousing(&camera);
  return camera;
}

image_t Database::WriteImage(const DatabaseImage& image, bool use_given_id) {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("INSERT INTO images(image_id, name, camera_id) VALUES(?, ?, ?)");
  if (use_given_id) {
    statement.Bind(1, static_cast<std::int64_t>(image.image_id));
  } else {
    statement.BindNull(1);
  }
  statement.Bind(2, image.name).Bind(3, static_cast<std::int64_t>(image.camera_id));
  statement.Run();
  return static_cast<image_t>(sqlite3_last_insert_rowid(connection_));
}

std::vector<DatabaseImage> Database::ReadAllImages() const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT image_id, name, camera_id FROM images ORDER BY image_id");
  ResetOnExit reset{[&] { statement.Reset(); }};
  std::vector<DatabaseImage> images;
  while (statement.Step()) {
    images.push_back({static_cast<image_t>(statement.Int(0)), statement.Text(1), static_cast<camera_t>(statement.Int(2))});
  }
  return images;
}

std::optional<DatabaseImage> Database::ReadImageWithName(const std::string& name) const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT image_id, name, camera_id FROM images WHERE name=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, name);
  if (!statement.Step()) return std::nullopt;
  return DatabaseImage{static_cast<image_t>(statement.Int(0)), statement.Text(1), static_cast<camera_t>(statement.Int(2))};
}

std::size_t Database::NumImages() const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT COUNT(*) FROM images");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Step();
  return static_cast<std::size_t>(statement.Int(0));
}

void Database::WritePosePrior(image_t image_id, const PosePrior& prior) {
  std::lock_guard lock(mutex_);
  const Eigen::Quaterniond& q = prior.cam_from_world.rotation;
  const Eigen::Vector3d& t = prior.cam_from_world.translation;
  std::array<double, 36> covariance;
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(covariance.data()) = prior.covariance;
  const double nan = std::nan("");
  Prepare("INSERT OR REPLACE INTO pose_priors(image_id, qw, qx, qy, qz, tx, ty, tz, covariance, altitude, altitude_std,"
          " time, fix) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .Bind(1, static_cast<std::int64_t>(image_id))
      .Bind(2, q.w()).Bind(3, q.x()).Bind(4, q.y()).Bind(5, q.z())
      .Bind(6, t.x()).Bind(7, t.y()).Bind(8, t.z())
      .BindBlob(9, covariance.data(), sizeof(covariance))
      .Bind(10, prior.altitude_m.value_or(nan))
      .Bind(11, prior.altitude_m ? prior.altitude_std_m : nan)
      .Bind(12, prior.time_s.value_or(nan))
      .Bind(13, prior.fix ? 1.0 : 0.0)
      .Run();
  // COLMAP's columns: rotation only where known; position = camera centre in the world frame.
  const bool has_rotation = prior.HasRotation();
  const Eigen::Vector3d centre = prior.CentreInWorld();
  Prepare("UPDATE images SET prior_qw=?, prior_qx=?, prior_qy=?, prior_qz=?, prior_tx=?, prior_ty=?, prior_tz=?"
          " WHERE image_id=?")
      .Bind(1, has_rotation ? q.w() : nan).Bind(2, has_rotation ? q.x() : nan)
      .Bind(3, has_rotation ? q.y() : nan).Bind(4, has_rotation ? q.z() : nan)
      .Bind(5, centre.x()).Bind(6, centre.y()).Bind(7, centre.z())
      .Bind(8, static_cast<std::int64_t>(image_id))
      .Run();
}

namespace {

template <typename Statement>
PosePrior PosePriorFromRow(const Statement& statement) {
  PosePrior prior;
  prior.cam_from_world =
      Rigid3d(Eigen::Quaterniond(statement.Double(1), statement.Double(2), statement.Double(3), statement.Double(4)),
              Eigen::Vector3d(statement.Double(5), statement.Double(6), statement.Double(7)));
  std::array<double, 36> covariance;
  statement.Blob(8, covariance.data(), covariance.size());
  prior.covariance = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(covariance.data());
  if (const double altitude = statement.Double(9); std::isfinite(altitude)) {
    prior.altitude_m = altitude;
    prior.altitude_std_m = statement.Double(10);
  }
  if (const double time = statement.Double(11); std::isfinite(time)) prior.time_s = time;
  prior.fix = statement.Double(12) == 1.0;
  return prior;
}

}  // namespace

std::optional<PosePrior> Database::ReadPosePrior(image_t image_id) const {
  std::lock_guard lock(mutex_);
  Statement& statement =
      Prepare("SELECT image_id, qw, qx, qy, qz, tx, ty, tz, covariance, altitude, altitude_std, time, fix FROM pose_priors WHERE image_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(image_id));
  if (!statement.Step()) return std::nullopt;
  return PosePriorFromRow(statement);
}

std::map<image_t, PosePrior> Database::ReadAllPosePriors() const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT image_id, qw, qx, qy, qz, tx, ty, tz, covariance, altitude, altitude_std, time, fix FROM pose_priors");
  ResetOnExit reset{[&] { statement.Reset(); }};
  std::map<image_t, PosePrior> priors;
  while (statement.Step()) priors.emplace(static_cast<image_t>(statement.Int(0)), PosePriorFromRow(statement));
  return priors;
}

void Database::DeletePosePrior(image_t image_id) {
  std::lock_guard lock(mutex_);
  Prepare("DELETE FROM pose_priors WHERE image_id=?").Bind(1, static_cast<std::int64_t>(image_id)).Run();
  Prepare("UPDATE images SET prior_qw=NULL, prior_qx=NULL, prior_qy=NULL, prior_qz=NULL, prior_tx=NULL,"
          " prior_ty=NULL, prior_tz=NULL WHERE image_id=?")
      .Bind(1, static_cast<std::int64_t>(image_id))
      .Run();
}

void Database::WriteWorldOrigin(const std::optional<GeodeticOrigin>& origin) {
  std::lock_guard lock(mutex_);
  Prepare("DELETE FROM world_origin").Run();
  if (!origin) return;
  Prepare("INSERT INTO world_origin(id, lat, lon) VALUES(1, ?, ?)").Bind(1, origin->lat_deg).Bind(2, origin->lon_deg).Run();
}

std::optional<GeodeticOrigin> Database::ReadWorldOrigin() const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT lat, lon FROM world_origin WHERE id=1");
  ResetOnExit reset{[&] { statement.Reset(); }};
  if (!statement.Step()) return std::nullopt;
  return GeodeticOrigin{statement.Double(0), statement.Double(1)};
}

void Database::WriteKeypoints(image_t image_id, const FeatureKeypoints& keypoints) {
  static_assert(sizeof(FeatureKeypoint) == 6 * sizeof(float));
  std::lock_guard lock(mutex_);
  Prepare("INSERT OR REPLACE INTO keypoints(image_id, rows, cols, data) VALUES(?, ?, 6, ?)")
      .Bind(1, static_cast<std::int64_t>(image_id))
      .Bind(2, static_cast<std::int64_t>(keypoints.size()))
      .BindBlob(3, keypoints.data(), keypoints.size() * sizeof(FeatureKeypoint))
      .Run();
}

FeatureKeypoints Database::ReadKeypoints(image_t image_id) const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT rows, cols, data FROM keypoints WHERE image_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(image_id));
  FeatureKeypoints keypoints;
  if (!statement.Step()) return keypoints;
  const std::size_t rows = statement.Int(0), cols = statement.Int(1);
  std::vector<float> values(rows * cols);
  statement.Blob(2, values.data(), values.size());
  keypoints.resize(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    const float* row = &values[i * cols];
    FeatureKeypoint& keypoint = keypoints[i];
    keypoint.x = row[0];
    keypoint.y = row[1];
    if (cols == 4) {  // x, y, scale, orientation
      keypoint.a11 = row[2] * std::cos(row[3]);
      keypoint.a12 = -row[2] * std::sin(row[3]);
      keypoint.a21 = row[2] * std::sin(row[3]);
      keypoint.a22 = row[2] * std::cos(row[3]);
    } else if (cols == 6) {
      keypoint.a11 = row[2];
      keypoint.a12 = row[3];
      keypoint.a21 = row[4];
      keypoint.a22 = row[5];
    } else if (cols != 2) {
      throw InputError(path_ + ": keypoints of image " + std::to_string(image_id) + " have " + std::to_string(cols) +
                       " columns (2, 4 or 6 expected)");
    }
  }
  return keypoints;
}

bool Database::ExistsKeypoints(image_t image_id) const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT 1 FROM keypoints WHERE image_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(image_id));
  return statement.Step();
}

void Database::WriteDescriptors(image_t image_id, const FeatureDescriptors& descriptors) {
  std::lock_guard lock(mutex_);
  Prepare("INSERT OR REPLACE INTO descriptors(image_id, rows, cols, data) VALUES(?, ?, ?, ?)")
      .Bind(1, static_cast<std::int64_t>(image_id))
      .Bind(2, static_cast<std::int64_t>(descriptors.rows()))
      .Bind(3, static_cast<std::int64_t>(descriptors.cols()))
      .BindBlob(4, descriptors.data(), descriptors.size())
      .Run();
}

FeatureDescriptors Database::ReadDescriptors(image_t image_id) const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT rows, cols, data FROM descriptors WHERE image_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(image_id));
  if (!statement.Step()) return FeatureDescriptors(0, 128);
  FeatureDescriptors descriptors(statement.Int(0), statement.Int(1));
  statement.Blob(2, descriptors.data(), descriptors.size());
  return descriptors;
}

bool Database::ExistsDescriptors(image_t image_id) const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT 1 FROM descriptors WHERE image_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(image_id));
  return statement.Step();
}

void Database::WriteMatches(image_t image_id1, image_t image_id2, const FeatureMatches& matches) {
  static_assert(sizeof(FeatureMatch) == 2 * sizeof(std::uint32_t));
  FeatureMatches ordered = matches;
  if (image_id1 > image_id2) {
    for (FeatureMatch& match : ordered) std::swap(match.point2D_idx1, match.point2D_idx2);
  }
  std::lock_guard lock(mutex_);
  view_graph_.reset();
  Prepare("INSERT OR REPLACE INTO matches(pair_id, rows, cols, data) VALUES(?, ?, 2, ?)")
      .Bind(1, static_cast<std::int64_t>(PairId(image_id1, image_id2)))
      .Bind(2, static_cast<std::int64_t>(ordered.size()))
      .BindBlob(3, ordered.data(), ordered.size() * sizeof(FeatureMatch))
      .Run();
}

FeatureMatches Database::ReadMatches(image_t image_id1, image_t image_id2) const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT rows, data FROM matches WHERE pair_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(PairId(image_id1, image_id2)));
  FeatureMatches matches;
  if (!statement.Step()) return matches;
  matches.resize(statement.Int(0));
  statement.Blob(1, matches.data(), matches.size());
  if (image_id1 > image_id2) {
    for (FeatureMatch& match : matches) std::swap(match.point2D_idx1, match.point2D_idx2);
  }
  return matches;
}

bool Database::ExistsMatches(image_t image_id1, image_t image_id2) const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT 1 FROM matches WHERE pair_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(PairId(image_id1, image_id2)));
  return statement.Step();
}

void Database::WriteTwoViewGeometry(image_t image_id1, image_t image_id2, const TwoViewGeometry& geometry_in) {
  const TwoViewGeometry geometry = image_id1 > image_id2 ? Inverted(geometry_in) : geometry_in;
  const std::array<double, 9> F = RowMajor(geometry.F), E = RowMajor(geometry.E), H = RowMajor(geometry.H);
  const Eigen::Quaterniond& q = geometry.cam2_from_cam1.rotation;
  const std::array<double, 4> qvec = {q.w(), q.x(), q.y(), q.z()};
  const Eigen::Vector3d& tvec = geometry.cam2_from_cam1.translation;
  std::lock_guard lock(mutex_);
  view_graph_.reset();
  Prepare("INSERT OR REPLACE INTO two_view_geometries(pair_id, rows, cols, data, config, F, E, H, qvec, tvec)"
          " VALUES(?, ?, 2, ?, ?, ?, ?, ?, ?, ?)")
      .Bind(1, static_cast<std::int64_t>(PairId(image_id1, image_id2)))
      .Bind(2, static_cast<std::int64_t>(geometry.inlier_matches.size()))
      .BindBlob(3, geometry.inlier_matches.data(), geometry.inlier_matches.size() * sizeof(FeatureMatch))
      .Bind(4, static_cast<std::int64_t>(geometry.config))
      .BindBlob(5, F.data(), sizeof(F))
      .BindBlob(6, E.data(), sizeof(E))
      .BindBlob(7, H.data(), sizeof(H))
      .BindBlob(8, qvec.data(), sizeof(qvec))
      .BindBlob(9, tvec.data(), 3 * sizeof(double))
      .Run();
}

std::optional<TwoViewGeometry> Database::ReadTwoViewGeometry(image_t image_id1, image_t image_id2) const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT rows, data, config, F, E, H, qvec, tvec FROM two_view_geometries WHERE pair_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(PairId(image_id1, image_id2)));
  if (!statement.Step()) return std::nullopt;
  TwoViewGeometry geometry;
  geometry.inlier_matches.resize(statement.Int(0));
  statement.Blob(1, geometry.inlier_matches.data(), geometry.inlier_matches.size());
  geometry.config = static_cast<int>(statement.Int(2));
  // COLMAP leaves these blobs empty (or NULL) for geometries it did not estimate.
  std::array<double, 9> values;
  Eigen::Matrix3d* matrices[3] = {&geometry.F, &geometry.E, &geometry.H};
  for (int k = 0; k < 3; ++k) {
    if (statement.BlobBytes(3 + k) == 0) continue;
    statement.Blob(3 + k, values.data(), values.size());
    *matrices[k] = FromRowMajor(values.data());
  }
  std::array<double, 4> qvec = {1, 0, 0, 0};
  std::array<double, 3> tvec = {0, 0, 0};
  if (statement.BlobBytes(6) > 0) statement.Blob(6, qvec.data(), qvec.size());
  if (statement.BlobBytes(7) > 0) statement.Blob(7, tvec.data(), tvec.size());
  geometry.cam2_from_cam1 = Rigid3d(Eigen::Quaterniond(qvec[0], qvec[1], qvec[2], qvec[3]),
                                    Eigen::Vector3d(tvec[0], tvec[1], tvec[2]));
  return image_id1 > image_id2 ? Inverted(geometry) : geometry;
}

bool Database::ExistsTwoViewGeometry(image_t image_id1, image_t image_id2) const {
  std::lock_guard lock(mutex_);
  Statement& statement = Prepare("SELECT 1 FROM two_view_geometries WHERE pair_id=?");
  ResetOnExit reset{[&] { statement.Reset(); }};
  statement.Bind(1, static_cast<std::int64_t>(PairId(image_id1, image_id2)));
  return statement.Step();
}

void Database::DeleteAllMatches() {
  Transaction transaction(this);
  view_graph_.reset();
  Execute("DELETE FROM matches; DELETE FROM two_view_geometries;");
  transaction.Commit();
}

ViewGraph Database::ReadViewGraph() const {
  std::lock_guard lock(mutex_);
  return CachedViewGraph();
}

std::vector<ImagePair> Database::ReadImagePairsWithin(const std::set<image_t>& images, int min_inliers) const {
  std::lock_guard lock(mutex_);
  return CachedViewGraph().PairsWithin(images, min_inliers);
}

const ViewGraph& Database::CachedViewGraph() const {
  if (view_graph_) return *view_graph_;
  std::map<pair_t, std::pair<int, int>> counts;  // matches, inliers
  {
    Statement& statement = Prepare("SELECT pair_id, rows FROM matches");
    ResetOnExit reset{[&] { statement.Reset(); }};
    while (statement.Step()) counts[statement.Int(0)].first = static_cast<int>(statement.Int(1));
  }
  {
    Statement& statement = Prepare("SELECT pair_id, rows, config FROM two_view_geometries");
    ResetOnExit reset{[&] { statement.Reset(); }};
    while (statement.Step()) {
      const int config = static_cast<int>(statement.Int(2));
      const bool verified = config != TwoViewGeometry::kUndefined && config != TwoViewGeometry::kDegenerate;
      counts[statement.Int(0)].second = verified ? static_cast<int>(statement.Int(1)) : 0;
    }
  }
  ViewGraph view_graph;
  for (const auto& [pair_id, count] : counts) {
    const auto [image_id1, image_id2] = ImagesFromPairId(pair_id);
    view_graph.AddPair(image_id1, image_id2, count.first, count.second);
  }
  view_graph_ = std::move(view_graph);
  return *view_graph_;
}

Database::Transaction::Transaction(Database* database) : database_(database), lock_(database->mutex_) {
  database_->Execute("BEGIN IMMEDIATE");
}

Database::Transaction::~Transaction() {
  if (!committed_) {
    database_->view_graph_.reset();  // it may hold what is rolled back
    try {
      database_->Execute("ROLLBACK");
    } catch (...) {
      // Nothing more can be done: SQLite rolls back an open transaction on close anyway.
    }
  }
}

void Database::Transaction::Commit() {
  database_->Execute("COMMIT");
  committed_ = true;
}

}  // namespace uwsfm
