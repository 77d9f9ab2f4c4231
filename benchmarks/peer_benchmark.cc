// The end-to-end benchmark's driver: runs the mappers under comparison on one survey's database
// (the same features and verified matches for all), measures each one's wall time and peak
// memory, evaluates every model with `uwsfm eval` and appends a JSON line per mapper; then
// renders those lines, with Google Benchmark's kernel figures, into benchmarks/RESULTS.md.
//
//   peer_benchmark run --workspace WS --survey NAME --kind table|scaling --rows rows.jsonl
//   peer_benchmark table --rows rows.jsonl --kernels k.json --mode full --results RESULTS.md
//
// Peers: uwsfm (the hierarchical mapper with its defaults), uwsfm-inc (the hierarchical mapper
// with the paper's incremental local SfM in the clusters and the revisit), uwsfm-global (one
// global solve of the whole survey), inc-nav (our incremental mapper on the whole survey, same
// priors), colmap-def (Debian's `colmap mapper`, defaults) and colmap-pro (the paper's
// expert setting). uwsfm never links or calls COLMAP; only this benchmark does.

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/database.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct ChildResult {
  int exit_code = -1;
  bool timed_out = false;
  double seconds = 0;
  double peak_rss_mb = 0;
};

// Runs argv with stdout and stderr into `log`, in its own process group, killed (with all it
// started) after `timeout_s`. Peak memory is the child's maximum resident set (wait4).
ChildResult RunChild(const std::vector<std::string>& argv, const fs::path& log, double timeout_s) {
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> args;
    for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  ChildResult result;
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t done = wait4(pid, &status, WNOHANG, &usage);
    if (done == pid) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > timeout_s && !result.timed_out) {
      result.timed_out = true;
      kill(-pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.peak_rss_mb = usage.ru_maxrss / 1024.0;
  return result;
}

// Registered images of a COLMAP binary model (images.bin starts with their count).
std::uint64_t RegisteredInColmapModel(const fs::path& model) {
  std::ifstream file(model / "images.bin", std::ios::binary);
  std::uint64_t count = 0;
  if (!file.read(reinterpret_cast<char*>(&count), sizeof(count))) return 0;
  return count;
}

json ReadJson(const fs::path& path) {
  std::ifstream file(path);
  return json::parse(file);
}

// A fresh folder for one peer, with the survey's database and the files eval reads.
fs::path PreparePeerWorkspace(const fs::path& survey, const std::string& peer) {
  const fs::path folder = survey / "peers" / peer;
  fs::remove_all(folder);
  fs::create_directories(folder);
  for (const char* name : {"database.db", "nav.csv", "camera.yaml", "rig.yaml", "gt_poses.csv", "priors.csv"}) {
    if (fs::exists(survey / name)) fs::copy_file(survey / name, folder / name);
  }
  if (fs::exists(survey / "images")) fs::create_directory_symlink(fs::absolute(survey / "images"), folder / "images");
  return folder;
}

struct RunOptions {
  fs::path workspace;
  std::string survey, kind = "table";
  std::vector<std::string> peers{"uwsfm", "inc-nav", "colmap-def", "colmap-pro"};
  double timeout_s = 3600;
  int threads = 0;
  std::string uwsfm = "build/bin/uwsfm", colmap = "colmap";
  fs::path rows;
};

std::vector<std::string> PeerCommand(const RunOptions& options, const std::string& peer, const fs::path& folder) {
  const std::string threads = std::to_string(options.threads > 0 ? options.threads : std::thread::hardware_concurrency());
  if (peer == "uwsfm") return {options.uwsfm, "--threads", threads, "map", "--workspace", folder};
  if (peer == "uwsfm-inc") {
    return {options.uwsfm, "--threads", threads, "map", "--workspace", folder, "--local-solver", "incremental"};
  }
  if (peer == "uwsfm-global") return {options.uwsfm, "--threads", threads, "map", "--workspace", folder, "--mode", "global"};
  if (peer == "inc-nav") return {options.uwsfm, "--threads", threads, "map", "--workspace", folder, "--mode", "incremental"};
  std::vector<std::string> command{options.colmap, "mapper", "--database_path", folder / "database.db",
                                   "--image_path", folder / (fs::exists(folder / "images") ? "images" : ""),
                                   "--output_path", folder / "colmap", "--Mapper.num_threads", threads};
  if (peer == "colmap-pro") {
    for (const char* arg : {"--Mapper.abs_pose_min_num_inliers", "6", "--Mapper.tri_re_max_trials", "5"}) command.push_back(arg);
  } else if (peer != "colmap-def") {
    throw std::runtime_error("unknown peer '" + peer + "' (uwsfm, uwsfm-inc, uwsfm-global, inc-nav, colmap-def, colmap-pro)");
  }
  return command;
}

json RunPeer(const RunOptions& options, const std::string& peer) {
  const fs::path folder = PreparePeerWorkspace(options.workspace, peer);
  const bool colmap = peer.rfind("colmap", 0) == 0;
  if (colmap) fs::create_directories(folder / "colmap");
  const std::vector<std::string> command = PeerCommand(options, peer, folder);
  std::cerr << fmt::format("[benchmark] {} {}: {}\n", options.survey, peer, fmt::join(command, " "));
  // uwsfm's own time is what is measured at every size: it runs to its end; the peers are stopped.
  const bool ours = peer.rfind("uwsfm", 0) == 0;
  const double timeout_s = ours ? std::numeric_limits<double>::infinity() : options.timeout_s;
  const ChildResult child = RunChild(command, folder / "mapper.log", timeout_s);
  json row{{"survey", options.survey}, {"kind", options.kind}, {"peer", peer}, {"seconds", child.seconds},
           {"peak_rss_mb", child.peak_rss_mb}, {"exit_code", child.exit_code}, {"timed_out", child.timed_out},
           {"timeout_s", options.timeout_s}, {"command", fmt::format("{}", fmt::join(command, " "))}};
  row["images"] = uwsfm::Database((options.workspace / "database.db").string()).NumImages();
  // The model to evaluate: ours in sparse/, COLMAP's largest of its numbered models.
  std::optional<fs::path> model;
  if (!colmap && child.exit_code == 0) model = folder / "sparse";
  if (colmap && child.exit_code == 0) {
    std::uint64_t best = 0;
    int models = 0;
    for (const auto& entry : fs::directory_iterator(folder / "colmap")) {
      if (!fs::exists(entry.path() / "images.bin")) continue;
      ++models;
      const std::uint64_t registered = RegisteredInColmapModel(entry.path());
      if (registered > best) best = registered, model = entry.path();
    }
    row["models"] = models;
  }
  if (!colmap && fs::exists(folder / "reports" / "map.json")) {
    const json map = ReadJson(folder / "reports" / "map.json");
    const json& seconds = map["seconds"];
    // The hierarchical mapper's one global BA; the incremental and global solvers' final one.
    const char* final_ba = seconds.contains("global_ba") && map.value("mode", "") == "hierarchical" ? "global_ba" : "final_ba";
    if (seconds.contains(final_ba)) row["final_ba_s"] = seconds[final_ba];
    if (map.contains("hierarchical") && map["hierarchical"].contains("interpolated")) {
      row["interpolated"] = map["hierarchical"]["interpolated"];
    }
  }
  if (model) {
    const ChildResult eval =
        RunChild({options.uwsfm, "eval", "--workspace", folder, "--model", *model}, folder / "eval.log", 3600);
    if (eval.exit_code == 0) {
      const json evaluated = ReadJson(folder / "reports" / "eval.json")["models"][0];
      for (const char* key : {"N", "N_c", "L", "RE_px", "points", "metric"}) row[key] = evaluated[key];
      if (evaluated["vs_navigation"].is_object()) row["ate_nav_m"] = evaluated["vs_navigation"]["ate_m"];
      if (evaluated["vs_ground_truth"].is_object()) {
        row["ate_gt_m"] = evaluated["vs_ground_truth"]["ate_m"];
        row["ate_gt_similarity_m"] = evaluated["vs_ground_truth"]["similarity_ate_m"];
        row["scale_gt"] = evaluated["vs_ground_truth"]["scale"];
      }
    }
  }
  return row;
}

// --- rendering -------------------------------------------------------------------------------

std::string Number(const json& value, const char* format) {
  if (!value.is_number()) return "-";
  return fmt::format(fmt::runtime(format), value.get<double>());
}

std::string Status(const json& row) {
  if (row["timed_out"].get<bool>()) return fmt::format("stopped at {:.0f} s", row["timeout_s"].get<double>());
  if (row["exit_code"].get<int>() != 0) return fmt::format("failed (exit {})", row["exit_code"].get<int>());
  return "";
}

bool Finished(const json& row) { return !row["timed_out"].get<bool>() && row["exit_code"].get<int>() == 0; }

// T_peer / T_uwsfm; a peer stopped at its timeout is at least that much slower.
std::string Ratio(const json& row, const json* uwsfm) {
  if (!uwsfm || !Finished(*uwsfm)) return "-";
  const double ratio = row["seconds"].get<double>() / (*uwsfm)["seconds"].get<double>();
  return fmt::format("{}{:.2f}x", row["timed_out"].get<bool>() ? ">" : "", ratio);
}

const json* Find(const std::vector<json>& rows, const std::string& peer) {
  for (const json& row : rows) {
    if (row["peer"] == peer) return &row;
  }
  return nullptr;
}

void RenderTable1(const std::vector<json>& rows, std::ostream& out) {
  std::map<std::string, std::vector<json>> by_survey;
  std::vector<std::string> order;
  for (const json& row : rows) {
    if (row["kind"] != "table") continue;
    if (!by_survey.count(row["survey"])) order.push_back(row["survey"]);
    by_survey[row["survey"]].push_back(row);
  }
  if (order.empty()) return;
  out << "### Table 1: the mappers on each survey (same database)\n\n"
         "| survey | mapper | N | N_c | models | L | RE (px) | ATE nav (m) | ATE gt (m) | ATE gt, similarity (m) | "
         "T (s) | T_peer / T_uwsfm | peak memory (MB) | T_map / T_final_BA |\n"
         "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const std::string& survey : order) {
    const std::vector<json>& peers = by_survey[survey];
    const json* uwsfm = Find(peers, "uwsfm");
    for (const json& row : peers) {
      const std::string status = Status(row);
      const std::string floor = row.contains("final_ba_s") && row["final_ba_s"].get<double>() > 0
                                    ? fmt::format("{:.1f}", row["seconds"].get<double>() / row["final_ba_s"].get<double>())
                                    : "-";
      out << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0f} | {} |\n", survey,
                         row["peer"].get<std::string>(), row.value("images", json()).dump(),
                         status.empty() ? Number(row.value("N_c", json()), "{:.0f}") : status, row.value("models", 1),
                         Number(row.value("L", json()), "{:.2f}"), Number(row.value("RE_px", json()), "{:.3f}"),
                         Number(row.value("ate_nav_m", json()), "{:.3f}"), Number(row.value("ate_gt_m", json()), "{:.3f}"),
                         Number(row.value("ate_gt_similarity_m", json()), "{:.3f}"), Number(row["seconds"], "{:.1f}"),
                         row["peer"] == "uwsfm" ? "1" : Ratio(row, uwsfm),
                         row["peak_rss_mb"].get<double>(), floor);
    }
  }
  out << "\nN: images in the survey; N_c: registered in the largest model (COLMAP's largest of its models; "
         "ours also pose by the pose graph the few they cannot register, not counted here); models: how many "
         "pieces the mapper left; ATE after a rigid (metric models) or similarity alignment, and after the same "
         "robust similarity for every model (a metric model's error of shape, its error of scale taken out); "
         "T_map / T_final_BA: the mapper's time over that of its one final global bundle adjustment on the final "
         "tracks, work no pipeline avoids (target at most 3).\n\n";
}

// Least-squares slope of log T against log N over the finished sizes.
std::optional<double> Exponent(const std::vector<std::pair<double, double>>& points) {
  if (points.size() < 2) return std::nullopt;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [n, t] : points) {
    const double x = std::log(n), y = std::log(t);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double k = static_cast<double>(points.size());
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

void RenderScaling(const std::vector<json>& rows, std::ostream& out) {
  std::map<double, std::map<std::string, json>> by_size;
  std::vector<std::string> peers;
  for (const json& row : rows) {
    if (row["kind"] != "scaling" || !row.contains("images")) continue;
    const std::string peer = row["peer"];
    if (std::find(peers.begin(), peers.end(), peer) == peers.end()) peers.push_back(peer);
    by_size[row["images"].get<double>()][peer] = row;
  }
  if (by_size.empty()) return;
  out << "### Scaling: geometry-only lawnmower surveys\n\n| images |";
  for (const std::string& peer : peers) {
    out << fmt::format(" {} T (s) | {} N_c | {} ATE gt (m) | {} peak (MB) |", peer, peer, peer, peer);
  }
  out << " T_COLMAP-DEF / T_uwsfm |\n|---:|";
  for (std::size_t i = 0; i < peers.size(); ++i) out << "---:|---:|---:|---:|";
  out << "---:|\n";
  std::map<std::string, std::vector<std::pair<double, double>>> series;
  for (const auto& [images, by_peer] : by_size) {
    out << fmt::format("| {:.0f} |", images);
    for (const std::string& peer : peers) {
      const auto it = by_peer.find(peer);
      if (it == by_peer.end()) {
        out << " not run (stopped at a smaller size) | - | - | - |";
        continue;
      }
      const json& row = it->second;
      const std::string status = Status(row);
      out << fmt::format(" {} | {} | {} | {:.0f} |", status.empty() ? Number(row["seconds"], "{:.1f}") : status,
                         Number(row.value("N_c", json()), "{:.0f}"),
                         Number(row.value("ate_gt_similarity_m", json()), "{:.3f}"), row["peak_rss_mb"].get<double>());
      if (Finished(row)) series[peer].push_back({images, row["seconds"].get<double>()});
    }
    const auto uwsfm = by_peer.find("uwsfm"), colmap = by_peer.find("colmap-def");
    out << fmt::format(" {} |\n", uwsfm != by_peer.end() && colmap != by_peer.end() ? Ratio(colmap->second, &uwsfm->second) : "-");
  }
  out << "\nATE gt after the same robust similarity for every mapper. Fitted exponent of time against images "
         "(finished sizes only):";
  for (const std::string& peer : peers) {
    const auto exponent = Exponent(series[peer]);
    out << fmt::format(" {} {};", peer, exponent ? fmt::format("{:.2f}", *exponent) : "-");
  }
  out << " (target for uwsfm: at most 1.2; its peak memory at 16,000 images under 8 GiB; at 2,000+ images at least "
         "10x faster than COLMAP-DEF).\n\n";
}

void RenderKernels(const std::vector<fs::path>& files, std::ostream& out) {
  if (files.empty()) return;
  out << "### Kernels (Google Benchmark, real time)\n\n| kernel | time | counters |\n|---|---:|---|\n";
  for (const fs::path& path : files) {
    const json results = ReadJson(path);
    for (const json& benchmark : results["benchmarks"]) {
      std::vector<std::string> counters;
      for (const auto& [key, value] : benchmark.items()) {
        static const std::vector<std::string> standard{"name", "family_index", "per_family_instance_index", "run_name",
                                                       "run_type", "repetitions", "repetition_index", "threads",
                                                       "iterations", "real_time", "cpu_time", "time_unit"};
        if (std::find(standard.begin(), standard.end(), key) != standard.end() || !value.is_number()) continue;
        counters.push_back(fmt::format("{} {:.4g}", key, value.get<double>()));
      }
      out << fmt::format("| {} | {:.4g} {} | {} |\n", benchmark["name"].get<std::string>(),
                         benchmark["real_time"].get<double>(), benchmark["time_unit"].get<std::string>(),
                         fmt::join(counters, ", "));
    }
  }
  out << "\n";
}

// Replaces the block between this mode's markers in RESULTS.md (or adds it after the title).
void WriteSection(const fs::path& results, const std::string& mode, const std::string& section) {
  std::string text;
  if (fs::exists(results)) {
    std::ifstream file(results);
    text.assign(std::istreambuf_iterator<char>(file), {});
  }
  const std::string begin = "<!-- benchmarks/run.sh " + mode + ": begin -->\n";
  const std::string end = "<!-- benchmarks/run.sh " + mode + ": end -->\n";
  const std::string block = begin + section + end;
  const std::size_t first = text.find(begin), last = text.find(end);
  if (first != std::string::npos && last != std::string::npos) {
    text.replace(first, last + end.size() - first, block);
  } else {
    const std::size_t title_end = text.find("\n\n");
    text.insert(title_end == std::string::npos ? text.size() : title_end + 2, block + "\n");
  }
  const fs::path temporary = results.string() + ".tmp";
  std::ofstream(temporary) << text;
  fs::rename(temporary, results);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"uwsfm's end-to-end benchmark against its peers"};
  app.require_subcommand(1);
  RunOptions run;
  CLI::App* run_command = app.add_subcommand("run", "every peer on one survey's database; one JSON line each");
  run_command->add_option("--workspace", run.workspace, "the survey (database.db with priors, gt_poses.csv)")->required();
  run_command->add_option("--survey", run.survey, "its name in the tables")->required();
  run_command->add_option("--kind", run.kind, "table (Table 1) or scaling")->capture_default_str();
  run_command->add_option("--peers", run.peers, "uwsfm, uwsfm-inc, uwsfm-global, inc-nav, colmap-def, colmap-pro")->delimiter(',');
  run_command->add_option("--timeout", run.timeout_s, "seconds after which a peer other than uwsfm is stopped")->capture_default_str();
  run_command->add_option("--threads", run.threads, "threads of every peer (0: all)")->capture_default_str();
  run_command->add_option("--uwsfm", run.uwsfm, "the uwsfm binary")->capture_default_str();
  run_command->add_option("--colmap", run.colmap, "the colmap binary")->capture_default_str();
  run_command->add_option("--rows", run.rows, "JSON lines file to append to")->required();

  std::vector<fs::path> rows_files, kernel_files;
  fs::path results = "benchmarks/RESULTS.md";
  std::string mode = "full", preamble;
  CLI::App* table_command = app.add_subcommand("table", "render the rows and kernel figures into RESULTS.md");
  table_command->add_option("--rows", rows_files, "JSON lines files of `run`");
  table_command->add_option("--kernels", kernel_files, "Google Benchmark JSON outputs");
  table_command->add_option("--mode", mode, "full or quick: which block of RESULTS.md")->capture_default_str();
  table_command->add_option("--preamble", preamble, "markdown before the tables (machine, date, commands)");
  table_command->add_option("--results", results, "the file to update")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    if (*run_command) {
      std::ofstream out(run.rows, std::ios::app);
      for (const std::string& peer : run.peers) {
        const json row = RunPeer(run, peer);
        std::cerr << "[benchmark] " << row.dump() << "\n";
        out << row.dump() << "\n" << std::flush;
      }
      return 0;
    }
    std::vector<json> rows;
    for (const fs::path& path : rows_files) {
      std::ifstream file(path);
      for (std::string line; std::getline(file, line);) {
        if (!line.empty()) rows.push_back(json::parse(line));
      }
    }
    std::ostringstream section;
    section << preamble << "\n\n";
    RenderTable1(rows, section);
    RenderScaling(rows, section);
    RenderKernels(kernel_files, section);
    WriteSection(results, mode, section.str());
    std::cout << section.str();
  } catch (const std::exception& error) {
    std::cerr << "peer_benchmark: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
