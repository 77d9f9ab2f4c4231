#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace uwsfm {

struct PlotColor {
  std::uint8_t r = 0, g = 0, b = 0;
};

// Text for SVG or HTML: &, <, > and " as entities.
std::string EscapeXml(const std::string& text);

// A 2D figure in data coordinates (metres east/north for the top views), drawn once and
// written both as SVG (vector, scales freely, embeddable in HTML) and PNG (OpenCV): axes with
// ticks, lines, dots, crosses, boxes, bars, text and a legend.
class PlotCanvas {
 public:
  // `equal_aspect`: one metre is as long east as north (maps); else the data fill the frame.
  PlotCanvas(std::string title, std::string x_label, std::string y_label, Eigen::Vector2d data_min,
             Eigen::Vector2d data_max, bool equal_aspect, int width_px = 1000);

  void Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, PlotColor color, double width_px,
            double opacity = 1.0);
  void Polyline(const std::vector<Eigen::Vector2d>& points, PlotColor color, double width_px, double opacity = 1.0);
  void Dot(const Eigen::Vector2d& centre, double radius_px, PlotColor color, double opacity = 1.0);
  void Cross(const Eigen::Vector2d& centre, double size_px, PlotColor color, double width_px);
  void Box(const Eigen::Vector2d& min, const Eigen::Vector2d& max, PlotColor color, double width_px, bool dashed);
  void FilledBox(const Eigen::Vector2d& min, const Eigen::Vector2d& max, PlotColor color);
  void LegendEntry(const std::string& label, PlotColor color);
  // A colour bar for a ramp (io/color_ramp.h) from `low` to `high`.
  void ColorBar(const std::string& label, double low, double high);

  std::string Svg() const;
  // stem.svg and stem.png, atomically; PNG at `png_width_px` (0: the canvas width).
  void Write(const std::filesystem::path& stem, int png_width_px = 0) const;

 private:
  struct Element {
    enum class Kind { kLine, kDot, kCross, kBox, kFilledBox } kind;
    std::vector<Eigen::Vector2d> points;  // data coordinates
    PlotColor color;
    double size = 1, opacity = 1;
    bool dashed = false;
  };
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& data) const;
  std::vector<double> Ticks(double low, double high) const;

  std::string title_, x_label_, y_label_;
  Eigen::Vector2d min_, max_;
  int width_ = 0, height_ = 0;
  double left_ = 70, right_ = 170, top_ = 60, bottom_ = 55;  // margins, px: the title and, in PNG, the y label above
  std::vector<Element> elements_;
  std::vector<std::pair<std::string, PlotColor>> legend_;
  std::optional<std::pair<std::string, std::pair<double, double>>> color_bar_;
};

}  // namespace uwsfm
