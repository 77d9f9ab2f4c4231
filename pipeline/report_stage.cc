#include "pipeline/report_stage.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "io/plot_canvas.h"
#include "pipeline/survey_plots.h"

namespace uwsfm {
namespace {

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  return nlohmann::json::parse(in, nullptr, false);  // discarded (null) where malformed
}

// The Markdown tables of `uwsfm eval` as HTML tables (separator rows dropped).
std::string MarkdownTablesToHtml(const std::string& markdown) {
  std::ostringstream html;
  std::istringstream lines(markdown);
  std::string line;
  bool in_table = false, header = false;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] != '|') {
      if (in_table) html << "</table>\n";
      in_table = false;
      continue;
    }
    if (line.find("---") != std::string::npos) continue;
    if (!in_table) html << "<table>\n", in_table = true, header = true;
    std::vector<std::string> cells;
    std::istringstream row(line.substr(1));
    std::string cell;
    while (std::getline(row, cell, '|')) cells.push_back(cell);
    html << "<tr>";
    for (std::string& value : cells) {
      value.erase(0, value.find_first_not_of(' '));
      value.erase(value.find_last_not_of(' ') + 1);
      html << (header ? "<th>" : "<td>") << EscapeXml(value) << (header ? "</th>" : "</td>");
    }
    html << "</tr>\n";
    header = false;
  }
  if (in_table) html << "</table>\n";
  return html.str();
}

std::string MapSection(const nlohmann::json& map) {
  if (!map.is_object()) return "<p>No map yet (WS/reports/map.json).</p>\n";
  std::ostringstream html;
  html << fmt::format("<p>Mapper: <b>{}</b>. {} of {} images registered by vision, {} 3D points, mean track length "
                      "{:.2f}, mean reprojection error {:.3f} px, {}.</p>\n",
                      EscapeXml(map.value("mode", "?")), map.value("registered", 0), map.value("images", 0),
                      map.value("points", 0), map.value("mean_track_length", 0.0),
                      map.value("mean_reprojection_error_px", 0.0),
                      map.value("metric", false) ? "metric, in the navigation's world frame" : "up to a similarity");
  if (map.contains("hierarchical")) {
    const nlohmann::json& hierarchical = map["hierarchical"];
    html << "<table>\n<tr><th>pass</th><th>clusters</th><th>weak pairs</th><th>unregistered</th>"
            "<th>few pose-graph constraints</th></tr>\n";
    int pass = 0;
    for (const auto& round : hierarchical["rounds"]) {
      html << fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                          pass++ == 0 ? "clusters" : fmt::format("revisit {}", pass - 1), round.value("clusters", 0),
                          round.value("weak_pairs", 0), round.value("unregistered", 0), round.value("few_constraints", 0));
    }
    html << "</table>\n";
    const nlohmann::json& graph = hierarchical["pose_graph"];
    html << fmt::format("<p>Pose graph: {} vertices, {} relative edges, {} smooth-motion terms; {} images posed by the "
                        "graph only (sparse/interpolated.csv).</p>\n",
                        graph.value("vertices", 0), graph.value("relative_edges", 0),
                        graph.value("smooth_motion_terms", 0), hierarchical.value("interpolated", 0));
  }
  const nlohmann::json unregistered = map.value("unregistered", nlohmann::json::array());
  if (!unregistered.empty()) {
    html << "<p>Not registered:";
    for (const auto& name : unregistered) html << " " << EscapeXml(name.get<std::string>());
    html << "</p>\n";
  }
  return html.str();
}

std::string StageLogSection(const nlohmann::json& state) {
  if (!state.is_object() || !state.contains("stages")) return "<p>No stage log (the stages were run one by one).</p>\n";
  std::ostringstream html;
  html << "<table>\n<tr><th>stage</th><th>finished (UTC)</th><th>time (s)</th><th>peak memory (MB)</th>"
          "<th>summary</th></tr>\n";
  for (const auto& [stage, record] : state["stages"].items()) {
    html << fmt::format("<tr><td>{}</td><td>{}</td><td>{:.1f}</td><td>{:.0f}</td><td>{}</td></tr>\n", EscapeXml(stage),
                        EscapeXml(record.value("finished", "")), record.value("seconds", 0.0),
                        record.value("peak_memory_mb", 0.0), EscapeXml(record.value("summary", "")));
  }
  html << "</table>\n";
  return html.str();
}

// RFC 4648 base64, for an image inside the page.
std::string Base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string text;
  text.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t left = std::min<std::size_t>(3, bytes.size() - i);
    const std::uint32_t chunk = (static_cast<std::uint32_t>(bytes[i]) << 16) |
                                (left > 1 ? static_cast<std::uint32_t>(bytes[i + 1]) << 8 : 0u) |
                                (left > 2 ? static_cast<std::uint32_t>(bytes[i + 2]) : 0u);
    text += kAlphabet[(chunk >> 18) & 63];
    text += kAlphabet[(chunk >> 12) & 63];
    text += left > 1 ? kAlphabet[(chunk >> 6) & 63] : '=';
    text += left > 2 ? kAlphabet[chunk & 63] : '=';
  }
  return text;
}

// The dense products, where `uwsfm dense` made them: the DEM's shaded relief (in the page, at
// most `width` px wide; the full one is dense/shaded_relief.png) and, on a simulated survey,
// their errors against the true terrain.
std::string DenseSection(const Workspace& workspace, int width) {
  const std::filesystem::path relief_path = workspace.Dense() / "shaded_relief.png";
  if (!std::filesystem::exists(relief_path)) return "";  // OpenCV would warn of it on stderr
  const cv::Mat relief = cv::imread(relief_path.string(), cv::IMREAD_UNCHANGED);
  if (relief.empty()) return "";
  cv::Mat shown = relief;
  if (relief.cols > width) {
    cv::resize(relief, shown, cv::Size(width, std::max(1, relief.rows * width / relief.cols)), 0, 0, cv::INTER_AREA);
  }
  std::vector<std::uint8_t> png;
  cv::imencode(".png", shown, png);
  std::ostringstream html;
  html << "<h2 id=\"dense\">Dense</h2>\n<figure id=\"dense-relief\">\n"
       << "<img src=\"data:image/png;base64," << Base64(png)
       << "\" alt=\"shaded relief of the dense DEM\" style=\"max-width:100%\">\n"
       << "<figcaption>Shaded relief of the dense DEM (dense/dem.tif, full size in dense/shaded_relief.png; sun from "
          "the north-west, 45 degrees up)";
  const nlohmann::json evaluation = ReadJson(workspace.Reports() / "dense_eval.json");
  if (evaluation.is_object() && evaluation.contains("median_distance_m")) {
    html << fmt::format(". Against the true terrain: the cloud's {} points {:.1f} mm median from the surface "
                        "(90th percentile {:.1f} mm), {:.0f}% of the seafloor seen twice covered",
                        evaluation.value("points", 0), 1000 * evaluation.value("median_distance_m", 0.0),
                        1000 * evaluation.value("p90_distance_m", 0.0), 100 * evaluation.value("completeness", 0.0));
    if (evaluation.contains("dense_dem")) {
      html << fmt::format("; the DEM {:.1f} mm median", 1000 * evaluation["dense_dem"].value("median_error_m", 0.0));
    }
  }
  html << ".</figcaption>\n</figure>\n";
  return html.str();
}

}  // namespace

ReportSummary RunReport(const Workspace& workspace, const ReportOptions& options) {
  if (!HasModel(workspace.Sparse())) {
    throw InputError(workspace.Sparse().string() + ": no model to report on (run map first)");
  }
  const std::vector<SurveyPlot> plots = WriteSurveyPlots(workspace, options.png_width);
  const nlohmann::json map = ReadJson(workspace.Reports() / "map.json");
  const nlohmann::json eval = ReadJson(workspace.Reports() / "eval.json");
  const nlohmann::json state = ReadJson(workspace.Reports() / "run_state.json");

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       << "<title>uwsfm report: " << EscapeXml(workspace.root.filename().string()) << "</title>\n"
       << "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
          "table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}"
          "th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}figure{margin:1.5em 0}"
          "figure svg{max-width:100%;height:auto}figcaption{color:#555}</style>\n</head>\n<body>\n";
  html << "<h1>uwsfm report: " << EscapeXml(workspace.root.filename().string()) << "</h1>\n";
  html << "<h2 id=\"summary\">Summary</h2>\n" << MapSection(map);
  html << "<h2 id=\"evaluation\">Evaluation</h2>\n";
  if (eval.is_object() && eval.contains("table")) html << MarkdownTablesToHtml(eval["table"].get<std::string>());
  else html << "<p>No evaluation yet (uwsfm eval).</p>\n";
  html << "<h2 id=\"plots\">Plots</h2>\n";
  for (const SurveyPlot& plot : plots) {
    html << "<figure id=\"plot-" << plot.name << "\">\n" << plot.svg << "<figcaption>" << EscapeXml(plot.caption)
         << " (also " << plot.name << ".svg and " << plot.name << ".png beside this page)</figcaption>\n</figure>\n";
  }
  html << DenseSection(workspace, options.png_width);
  html << "<h2 id=\"stages\">Stage log</h2>\n" << StageLogSection(state);
  html << "</body>\n</html>\n";
  WriteFileAtomically(workspace.Reports() / "report.html", html.str());
  return {plots.size(), fmt::format("{} plots (SVG and PNG) and report.html in {}", plots.size(),
                                    workspace.Reports().string())};
}

}  // namespace uwsfm
