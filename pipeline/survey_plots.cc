#include "pipeline/survey_plots.h"

#include <algorithm>
#include <fstream>

#include <nlohmann/json.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/natural_order.h"
#include "geometry/alignment.h"
#include "io/color_ramp.h"
#include "io/colmap_model.h"
#include "io/database.h"
#include "io/ground_truth.h"
#include "io/plot_canvas.h"
#include "mapper/weak_areas.h"

namespace uwsfm {
namespace {

constexpr PlotColor kGrey{150, 150, 150}, kBlue{31, 119, 180}, kRed{214, 39, 40}, kOrange{255, 127, 14},
    kBlack{0, 0, 0};
// Tableau's ten, for clusters (cycled).
constexpr PlotColor kPalette[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},  {214, 39, 40},  {148, 103, 189},
                                  {140, 86, 75},   {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};

PlotColor Ramp(double t) {
  const auto color = RampColor(t);
  return {color[0], color[1], color[2]};
}

Eigen::Vector2d TopView(const Eigen::Vector3d& point) { return point.head<2>(); }

// What the plots draw, by image name.
struct SurveyData {
  Reconstruction model;
  std::map<std::string, Eigen::Vector3d> prior_centres, model_centres, truth_centres, interpolated_centres;
  nlohmann::json hierarchical;  // map.json's hierarchical section; null for an incremental map
  Eigen::Vector2d min{1e300, 1e300}, max{-1e300, -1e300};

  void Extend(const Eigen::Vector3d& point) {
    min = min.cwiseMin(TopView(point));
    max = max.cwiseMax(TopView(point));
  }
};

SurveyData LoadSurvey(const Workspace& workspace) {
  SurveyData data;
  data.model = ReadModel(workspace.Sparse());
  for (const auto& [image_id, image] : data.model.Images()) {
    if (image.registered) data.model_centres[image.name] = image.CentreInWorld();
  }
  if (std::filesystem::exists(workspace.Database())) {
    const Database database(workspace.Database().string());
    const std::map<image_t, PosePrior> priors = database.ReadAllPosePriors();
    for (const DatabaseImage& image : database.ReadAllImages()) {
      const auto prior = priors.find(image.image_id);
      if (prior != priors.end()) data.prior_centres[image.name] = prior->second.CentreInWorld();
    }
  }
  if (std::filesystem::exists(workspace.GroundTruth())) {
    for (const auto& [name, pose] : ReadGroundTruthPoses(workspace.GroundTruth().string())) {
      data.truth_centres[name] = pose.InverseTranslation();
    }
  }
  if (std::filesystem::exists(workspace.Sparse() / "interpolated.csv")) {
    for (const auto& [name, pose] : ReadGroundTruthPoses((workspace.Sparse() / "interpolated.csv").string())) {
      data.interpolated_centres[name] = pose.InverseTranslation();
    }
  }
  std::ifstream map_json(workspace.Reports() / "map.json");
  if (map_json) {
    const nlohmann::json map_report = nlohmann::json::parse(map_json, nullptr, false);
    if (map_report.is_object()) data.hierarchical = map_report.value("hierarchical", nlohmann::json());
  }
  for (const auto* centres : {&data.prior_centres, &data.model_centres, &data.interpolated_centres}) {
    for (const auto& [name, centre] : *centres) data.Extend(centre);
  }
  return data;
}

// Prior centres in capture order, as one line.
std::vector<Eigen::Vector2d> PriorLine(const SurveyData& data) {
  std::vector<std::string> names;
  for (const auto& [name, centre] : data.prior_centres) names.push_back(name);
  std::sort(names.begin(), names.end(), NaturalLess);
  std::vector<Eigen::Vector2d> line;
  for (const std::string& name : names) line.push_back(TopView(data.prior_centres.at(name)));
  return line;
}

void MarkUnregistered(const SurveyData& data, PlotCanvas* canvas) {
  for (const auto& [name, centre] : data.interpolated_centres) canvas->Cross(TopView(centre), 5, kRed, 2);
  for (const auto& [name, centre] : data.prior_centres) {
    if (!data.model_centres.count(name) && !data.interpolated_centres.count(name)) canvas->Cross(TopView(centre), 5, kRed, 2);
  }
}

PlotCanvas MapCanvas(const std::string& title, const SurveyData& data) {
  return PlotCanvas(title, "east (m)", "north (m)", data.min, data.max, true);
}

SurveyPlot Finish(const std::string& name, const std::string& caption, const PlotCanvas& canvas,
                  const Workspace& workspace, int png_width) {
  canvas.Write(workspace.Reports() / name, png_width);
  return {name, caption, canvas.Svg()};
}

SurveyPlot TrajectoryPlot(const SurveyData& data, const Workspace& workspace, int png_width) {
  PlotCanvas canvas = MapCanvas("Trajectory: navigation prior and estimate", data);
  canvas.Polyline(PriorLine(data), kGrey, 1.5);
  canvas.LegendEntry("prior", kGrey);
  // The error as `uwsfm eval` measures it: after the rigid alignment to the truth, which takes
  // out the navigation's own offset that the model inherits from its priors.
  std::vector<Eigen::Vector3d> estimated, true_centres;
  for (const auto& [name, centre] : data.model_centres) {
    const auto truth = data.truth_centres.find(name);
    if (truth == data.truth_centres.end()) continue;
    estimated.push_back(centre);
    true_centres.push_back(truth->second);
  }
  const std::optional<Rigid3d> truth_from_model = EstimateRigid3d(estimated, true_centres);
  std::map<std::string, double> errors;
  double worst = 0;
  for (const auto& [name, centre] : data.model_centres) {
    const auto truth = data.truth_centres.find(name);
    if (truth == data.truth_centres.end() || !truth_from_model) continue;
    errors[name] = (*truth_from_model * centre - truth->second).norm();
    worst = std::max(worst, errors[name]);
  }
  for (const auto& [name, centre] : data.model_centres) {
    const auto error = errors.find(name);
    canvas.Dot(TopView(centre), 2.5, error == errors.end() ? kBlue : Ramp(error->second / std::max(worst, 1e-9)));
  }
  if (errors.empty()) canvas.LegendEntry("estimate", kBlue);
  else canvas.ColorBar("error vs truth, m", 0, worst);
  MarkUnregistered(data, &canvas);
  canvas.LegendEntry("not registered", kRed);
  return Finish("trajectory", "Camera centres: the navigation prior (grey line) and the estimate (dots" +
                                  std::string(errors.empty() ? ")" : ", coloured by their error against the ground truth after a rigid alignment)") +
                                  "; red crosses: images not registered by vision.",
                canvas, workspace, png_width);
}

SurveyPlot ViewGraphPlot(const SurveyData& data, const Workspace& workspace, int png_width) {
  PlotCanvas canvas = MapCanvas("View graph: image pairs sharing 3D points", data);
  const std::map<std::pair<image_t, image_t>, int> shared = SharedPointsPerPair(data.model);
  int most = 1;
  for (const auto& [pair, count] : shared) most = std::max(most, count);
  std::size_t edges = 0;
  for (const auto& [pair, count] : shared) {
    if (count < 15) continue;
    const Image& a = data.model.GetImage(pair.first);
    const Image& b = data.model.GetImage(pair.second);
    canvas.Line(TopView(a.CentreInWorld()), TopView(b.CentreInWorld()), Ramp(count / double(most)), 1.0, 0.6);
    ++edges;
  }
  for (const auto& [name, centre] : data.model_centres) canvas.Dot(TopView(centre), 1.5, kBlack);
  canvas.ColorBar("shared points", 15, most);
  MarkUnregistered(data, &canvas);
  return Finish("view_graph", fmt::format("The {} image pairs that share at least 15 3D points in the model, coloured by "
                                          "how many; red crosses: images not registered.", edges),
                canvas, workspace, png_width);
}

// Bounding box of some images' centres (model, else interpolated, else prior), with a margin.
std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> AreaBox(const SurveyData& data, const nlohmann::json& names) {
  Eigen::Vector2d min(1e300, 1e300), max(-1e300, -1e300);
  for (const auto& name : names) {
    for (const auto* centres : {&data.model_centres, &data.interpolated_centres, &data.prior_centres}) {
      const auto centre = centres->find(name.get<std::string>());
      if (centre == centres->end()) continue;
      min = min.cwiseMin(TopView(centre->second));
      max = max.cwiseMax(TopView(centre->second));
      break;
    }
  }
  if (min.x() > max.x()) return std::nullopt;
  const double margin = 0.01 * (data.max - data.min).norm();
  return std::make_pair(min - Eigen::Vector2d::Constant(margin), max + Eigen::Vector2d::Constant(margin));
}

std::optional<SurveyPlot> ClustersPlot(const SurveyData& data, const Workspace& workspace, int png_width) {
  const nlohmann::json& hierarchical = data.hierarchical;
  if (!hierarchical.is_object() || !hierarchical.contains("cluster_images")) return std::nullopt;
  PlotCanvas canvas = MapCanvas("Clusters and weak areas", data);
  std::size_t clusters = 0;
  for (const auto& cluster : hierarchical["cluster_images"]) {
    if (cluster["round"].get<int>() != 0) continue;
    const PlotColor color = kPalette[clusters++ % std::size(kPalette)];
    for (const auto& name : cluster["images"]) {
      const auto centre = data.model_centres.find(name.get<std::string>());
      const auto prior = data.prior_centres.find(name.get<std::string>());
      if (centre != data.model_centres.end()) canvas.Dot(TopView(centre->second), 2.5, color, 0.8);
      else if (prior != data.prior_centres.end()) canvas.Dot(TopView(prior->second), 2.5, color, 0.8);
    }
  }
  const nlohmann::json& rounds = hierarchical["rounds"];
  std::size_t before = 0, after = 0;
  if (!rounds.empty()) {
    for (const auto& area : rounds.front().value("weak_areas", nlohmann::json::array())) {
      if (const auto box = AreaBox(data, area)) canvas.Box(box->first, box->second, kRed, 2, false), ++before;
    }
    if (rounds.size() > 1) {
      for (const auto& area : rounds.back().value("weak_areas", nlohmann::json::array())) {
        if (const auto box = AreaBox(data, area)) canvas.Box(box->first, box->second, kOrange, 2, true), ++after;
      }
    }
  }
  MarkUnregistered(data, &canvas);
  canvas.LegendEntry("weak, before", kRed);
  canvas.LegendEntry("weak, after", kOrange);
  canvas.LegendEntry("not registered", kRed);
  return Finish("clusters",
                fmt::format("The {} normalized-cut clusters in colours (an image in several: its first); weak areas "
                            "(weak pairs and unregistered images) boxed: {} before the revisit (red), {} after (orange, "
                            "dashed); red crosses: images not registered.",
                            clusters, before, after),
                canvas, workspace, png_width);
}

std::optional<SurveyPlot> ConstraintsPlot(const SurveyData& data, const Workspace& workspace, int png_width) {
  const nlohmann::json& hierarchical = data.hierarchical;
  if (!hierarchical.is_object() || !hierarchical.contains("rounds") || hierarchical["rounds"].empty()) return std::nullopt;
  // Before the revisit (the clusters' sub-models) and after it (the pose graph's edges).
  const auto histogram_of = [](const nlohmann::json& round) {
    std::map<int, int> histogram;
    const nlohmann::json counts = round.value("constraints_histogram", nlohmann::json::object());
    for (const auto& [count, images] : counts.items()) {
      histogram[std::stoi(count)] = images.get<int>();
    }
    return histogram;
  };
  const std::map<int, int> before = histogram_of(hierarchical["rounds"].front());
  const std::map<int, int> after = histogram_of(hierarchical["rounds"].back());
  if (after.empty()) return std::nullopt;
  int most = 1, widest = 0;
  for (const auto* histogram : {&before, &after}) {
    for (const auto& [count, images] : *histogram) most = std::max(most, images), widest = std::max(widest, count);
  }
  PlotCanvas canvas("Pose-graph constraints per image", "relative edges of an image", "images",
                    Eigen::Vector2d(-0.5, 0), Eigen::Vector2d(widest + 0.5, most), false);
  for (const auto& [count, images] : before) canvas.FilledBox({count - 0.4, 0}, {count, double(images)}, kGrey);
  for (const auto& [count, images] : after) canvas.FilledBox({count, 0}, {count + 0.4, double(images)}, kBlue);
  canvas.LegendEntry("before revisit", kGrey);
  canvas.LegendEntry("after (the graph)", kBlue);
  return Finish("constraints", "How many relative pose-graph edges (pairs sharing 3D points in a sub-model) each image "
                               "has, before the weak-area revisit (grey) and after it (blue): images with few are "
                               "weakly held by the graph.",
                canvas, workspace, png_width);
}

SurveyPlot PointsPlot(const SurveyData& data, const Workspace& workspace, int png_width) {
  Eigen::Vector2d min = data.min, max = data.max;
  std::vector<point3D_t> ids;
  std::vector<double> heights;
  for (const auto& [point3D_id, point] : data.model.Points3D()) {
    ids.push_back(point3D_id);
    min = min.cwiseMin(TopView(point.xyz));
    max = max.cwiseMax(TopView(point.xyz));
    heights.push_back(point.xyz.z());
  }
  std::sort(ids.begin(), ids.end());
  // The colours span the 2nd to 98th percentile of the heights: a few stray points far above or
  // below the floor would otherwise give every other point one colour.
  std::sort(heights.begin(), heights.end());
  const auto percentile = [&](double p) {
    return heights.empty() ? 0.0 : heights[static_cast<std::size_t>(p * (heights.size() - 1))];
  };
  const double low = percentile(0.02), high = percentile(0.98);
  PlotCanvas canvas("Sparse points, coloured by height", "east (m)", "north (m)", min, max, true);
  const std::size_t step = std::max<std::size_t>(1, ids.size() / 40000);  // an SVG light enough to open
  for (std::size_t i = 0; i < ids.size(); i += step) {
    const Eigen::Vector3d& xyz = data.model.GetPoint3D(ids[i]).xyz;
    canvas.Dot(TopView(xyz), 0.8, Ramp(std::clamp((xyz.z() - low) / std::max(high - low, 1e-9), 0.0, 1.0)));
  }
  canvas.ColorBar("height (m)", low, high);
  return Finish("points", fmt::format("The model's {} 3D points seen from above{}, coloured by height (m, up; the "
                                      "colours span the 2nd to 98th percentile, higher and lower points take the ends).",
                                      ids.size(), step > 1 ? fmt::format(" (every {}th)", step) : ""),
                canvas, workspace, png_width);
}

}  // namespace

std::vector<SurveyPlot> WriteSurveyPlots(const Workspace& workspace, int png_width) {
  const SurveyData data = LoadSurvey(workspace);
  std::vector<SurveyPlot> plots;
  plots.push_back(TrajectoryPlot(data, workspace, png_width));
  plots.push_back(ViewGraphPlot(data, workspace, png_width));
  if (auto plot = ClustersPlot(data, workspace, png_width)) plots.push_back(std::move(*plot));
  if (auto plot = ConstraintsPlot(data, workspace, png_width)) plots.push_back(std::move(*plot));
  plots.push_back(PointsPlot(data, workspace, png_width));
  return plots;
}

}  // namespace uwsfm
