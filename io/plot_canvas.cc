#include "io/plot_canvas.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/fmt/fmt.h>

#include "io/atomic_file.h"
#include "io/color_ramp.h"

namespace uwsfm {
namespace {

std::string Hex(PlotColor color) { return fmt::format("#{:02x}{:02x}{:02x}", color.r, color.g, color.b); }

// PNG has no transparency per stroke: the colour as it looks over the white page.
cv::Scalar OverWhite(PlotColor color, double opacity) {
  const auto mix = [&](std::uint8_t value) { return 255.0 * (1 - opacity) + value * opacity; };
  return cv::Scalar(mix(color.b), mix(color.g), mix(color.r));
}

std::string TickLabel(double value, double step) {
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  if (std::abs(value) < 1e-9 * step) value = 0;  // no "-0"
  return fmt::format("{:.{}f}", value, decimals);
}

}  // namespace

std::string EscapeXml(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

PlotCanvas::PlotCanvas(std::string title, std::string x_label, std::string y_label, Eigen::Vector2d data_min,
                       Eigen::Vector2d data_max, bool equal_aspect, int width_px)
    : title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)), width_(width_px) {
  Eigen::Vector2d size = (data_max - data_min).cwiseMax(1e-9);
  const Eigen::Vector2d margin = 0.03 * size;
  min_ = data_min - margin;
  max_ = data_max + margin;
  size = max_ - min_;
  const double plot_width = width_ - left_ - right_;
  if (equal_aspect) {
    // At most as tall as 1.5 widths: a long survey line gets more room east-west instead.
    const double plot_height = std::clamp(plot_width * size.y() / size.x(), 200.0, 1.5 * plot_width);
    const double metres_per_px = std::max(size.x() / plot_width, size.y() / plot_height);
    const Eigen::Vector2d centre = 0.5 * (min_ + max_);
    const Eigen::Vector2d half(0.5 * plot_width * metres_per_px, 0.5 * plot_height * metres_per_px);
    min_ = centre - half;
    max_ = centre + half;
    height_ = static_cast<int>(std::lround(plot_height + top_ + bottom_));
  } else {
    height_ = static_cast<int>(std::lround(0.55 * plot_width + top_ + bottom_));
  }
}

Eigen::Vector2d PlotCanvas::ToPixel(const Eigen::Vector2d& data) const {
  const double plot_width = width_ - left_ - right_, plot_height = height_ - top_ - bottom_;
  return {left_ + (data.x() - min_.x()) / (max_.x() - min_.x()) * plot_width,
          top_ + (max_.y() - data.y()) / (max_.y() - min_.y()) * plot_height};
}

std::vector<double> PlotCanvas::Ticks(double low, double high) const {
  const double raw = (high - low) / 6;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double factor : {1.0, 2.0, 5.0, 10.0}) {
    step = factor * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double tick = std::ceil(low / step) * step; tick <= high + 1e-9 * step; tick += step) ticks.push_back(tick);
  return ticks;
}

void PlotCanvas::Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, PlotColor color, double width_px,
                      double opacity) {
  elements_.push_back({Element::Kind::kLine, {a, b}, color, width_px, opacity});
}

void PlotCanvas::Polyline(const std::vector<Eigen::Vector2d>& points, PlotColor color, double width_px, double opacity) {
  if (points.size() >= 2) elements_.push_back({Element::Kind::kLine, points, color, width_px, opacity});
}

void PlotCanvas::Dot(const Eigen::Vector2d& centre, double radius_px, PlotColor color, double opacity) {
  elements_.push_back({Element::Kind::kDot, {centre}, color, radius_px, opacity});
}

void PlotCanvas::Cross(const Eigen::Vector2d& centre, double size_px, PlotColor color, double width_px) {
  elements_.push_back({Element::Kind::kCross, {centre, Eigen::Vector2d(size_px, 0)}, color, width_px});
}

void PlotCanvas::Box(const Eigen::Vector2d& min, const Eigen::Vector2d& max, PlotColor color, double width_px,
                     bool dashed) {
  elements_.push_back({Element::Kind::kBox, {min, max}, color, width_px, 1.0, dashed});
}

void PlotCanvas::FilledBox(const Eigen::Vector2d& min, const Eigen::Vector2d& max, PlotColor color) {
  elements_.push_back({Element::Kind::kFilledBox, {min, max}, color});
}

void PlotCanvas::LegendEntry(const std::string& label, PlotColor color) { legend_.emplace_back(label, color); }

void PlotCanvas::ColorBar(const std::string& label, double low, double high) {
  color_bar_ = std::make_pair(label, std::make_pair(low, high));
}

std::string PlotCanvas::Svg() const {
  std::ostringstream svg;
  svg << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
                     "font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
                     width_, height_, width_, height_);
  const double plot_right = width_ - right_, plot_bottom = height_ - bottom_;
  svg << fmt::format("<text x=\"{}\" y=\"30\" font-size=\"16\" font-weight=\"bold\">{}</text>\n", left_, EscapeXml(title_));
  // Axes, ticks and grid.
  svg << "<g stroke=\"#dddddd\" stroke-width=\"1\">\n";
  std::ostringstream labels;
  const auto x_ticks = Ticks(min_.x(), max_.x()), y_ticks = Ticks(min_.y(), max_.y());
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1, y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1;
  for (const double tick : x_ticks) {
    const double x = ToPixel({tick, 0}).x();
    svg << fmt::format("<line x1=\"{:.1f}\" y1=\"{}\" x2=\"{:.1f}\" y2=\"{}\"/>\n", x, top_, x, plot_bottom);
    labels << fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">{}</text>\n", x,
                          plot_bottom + 16, TickLabel(tick, x_step));
  }
  for (const double tick : y_ticks) {
    const double y = ToPixel({0, tick}).y();
    svg << fmt::format("<line x1=\"{}\" y1=\"{:.1f}\" x2=\"{}\" y2=\"{:.1f}\"/>\n", left_, y, plot_right, y);
    labels << fmt::format("<text x=\"{}\" y=\"{:.1f}\" font-size=\"12\" text-anchor=\"end\">{}</text>\n", left_ - 6,
                          y + 4, TickLabel(tick, y_step));
  }
  svg << "</g>\n" << labels.str();
  svg << fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n", left_, top_,
                     plot_right - left_, plot_bottom - top_);
  svg << fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\">{}</text>\n",
                     0.5 * (left_ + plot_right), height_ - 12, EscapeXml(x_label_));
  svg << fmt::format("<text x=\"16\" y=\"{:.1f}\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 16 "
                     "{:.1f})\">{}</text>\n",
                     0.5 * (top_ + plot_bottom), 0.5 * (top_ + plot_bottom), EscapeXml(y_label_));
  // The data, clipped to the frame; the clip's id from the title, unique among the figures of a page.
  std::string clip_id = "clip-";
  for (const char c : title_) clip_id += std::isalnum(static_cast<unsigned char>(c)) ? c : '-';
  svg << fmt::format("<clipPath id=\"{}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n<g "
                     "clip-path=\"url(#{})\">\n",
                     clip_id, left_, top_, plot_right - left_, plot_bottom - top_, clip_id);
  for (const Element& element : elements_) {
    const std::string color = Hex(element.color);
    switch (element.kind) {
      case Element::Kind::kLine: {
        svg << "<polyline fill=\"none\" points=\"";
        for (const Eigen::Vector2d& point : element.points) {
          const Eigen::Vector2d pixel = ToPixel(point);
          svg << fmt::format("{:.1f},{:.1f} ", pixel.x(), pixel.y());
        }
        svg << fmt::format("\" stroke=\"{}\" stroke-width=\"{}\" stroke-opacity=\"{:.2f}\"/>\n", color, element.size,
                           element.opacity);
        break;
      }
      case Element::Kind::kDot: {
        const Eigen::Vector2d pixel = ToPixel(element.points[0]);
        svg << fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{}\" fill=\"{}\" fill-opacity=\"{:.2f}\"/>\n",
                           pixel.x(), pixel.y(), element.size, color, element.opacity);
        break;
      }
      case Element::Kind::kCross: {
        const Eigen::Vector2d pixel = ToPixel(element.points[0]);
        const double h = element.points[1].x();
        svg << fmt::format("<path d=\"M{:.1f} {:.1f}L{:.1f} {:.1f}M{:.1f} {:.1f}L{:.1f} {:.1f}\" stroke=\"{}\" "
                           "stroke-width=\"{}\"/>\n",
                           pixel.x() - h, pixel.y() - h, pixel.x() + h, pixel.y() + h, pixel.x() - h, pixel.y() + h,
                           pixel.x() + h, pixel.y() - h, color, element.size);
        break;
      }
      case Element::Kind::kBox:
      case Element::Kind::kFilledBox: {
        const Eigen::Vector2d a = ToPixel(element.points[0]), b = ToPixel(element.points[1]);
        const bool filled = element.kind == Element::Kind::kFilledBox;
        svg << fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\" "
                           "stroke=\"{}\" stroke-width=\"{}\"{}/>\n",
                           std::min(a.x(), b.x()), std::min(a.y(), b.y()), std::abs(b.x() - a.x()),
                           std::abs(b.y() - a.y()), filled ? color : "none", filled ? "none" : color, element.size,
                           element.dashed ? " stroke-dasharray=\"6 4\"" : "");
        break;
      }
    }
  }
  svg << "</g>\n";
  // Legend and colour bar, right of the frame.
  double y = top_ + 10;
  for (const auto& [label, color] : legend_) {
    svg << fmt::format("<rect x=\"{}\" y=\"{:.1f}\" width=\"12\" height=\"12\" fill=\"{}\"/><text x=\"{}\" y=\"{:.1f}\" "
                       "font-size=\"12\">{}</text>\n",
                       plot_right + 10, y, Hex(color), plot_right + 28, y + 10, EscapeXml(label));
    y += 20;
  }
  if (color_bar_) {
    const auto& [label, range] = *color_bar_;
    svg << fmt::format("<text x=\"{}\" y=\"{:.1f}\" font-size=\"12\">{}</text>\n", plot_right + 10, y + 10, EscapeXml(label));
    y += 18;
    const int steps = 20;
    for (int i = 0; i < steps; ++i) {
      const auto ramp = RampColor(1 - i / double(steps - 1));  // high at the top
      svg << fmt::format("<rect x=\"{}\" y=\"{:.1f}\" width=\"16\" height=\"8\" fill=\"{}\"/>\n", plot_right + 10,
                         y + 8 * i, Hex(PlotColor{ramp[0], ramp[1], ramp[2]}));
    }
    svg << fmt::format("<text x=\"{}\" y=\"{:.1f}\" font-size=\"11\">{:.3g}</text>\n", plot_right + 30, y + 8, range.second);
    svg << fmt::format("<text x=\"{}\" y=\"{:.1f}\" font-size=\"11\">{:.3g}</text>\n", plot_right + 30, y + 8 * steps, range.first);
  }
  svg << "</svg>\n";
  return svg.str();
}

void PlotCanvas::Write(const std::filesystem::path& stem, int png_width_px) const {
  std::filesystem::create_directories(stem.parent_path());
  WriteFileAtomically(stem.string() + ".svg", Svg());

  const double scale = png_width_px > 0 ? png_width_px / double(width_) : 1.0;
  cv::Mat image(static_cast<int>(std::lround(height_ * scale)), static_cast<int>(std::lround(width_ * scale)), CV_8UC3,
                cv::Scalar(255, 255, 255));
  const auto px = [&](const Eigen::Vector2d& pixel) { return cv::Point2d(pixel.x() * scale, pixel.y() * scale); };
  const auto thickness = [&](double width) { return std::max(1, static_cast<int>(std::lround(width * scale))); };
  const double plot_right = width_ - right_, plot_bottom = height_ - bottom_;
  const cv::Rect frame(px({left_, top_}), px({plot_right, plot_bottom}));
  const auto text = [&](const std::string& line, Eigen::Vector2d at, double size, bool centred = false) {
    const double font = size / 22.0 * scale;
    if (centred) at.x() -= cv::getTextSize(line, cv::FONT_HERSHEY_SIMPLEX, font, 1, nullptr).width / (2 * scale);
    cv::putText(image, line, px(at), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  const auto x_ticks = Ticks(min_.x(), max_.x()), y_ticks = Ticks(min_.y(), max_.y());
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1, y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1;
  for (const double tick : x_ticks) {
    const double x = ToPixel({tick, 0}).x();
    cv::line(image, px({x, top_}), px({x, plot_bottom}), cv::Scalar(221, 221, 221), 1);
    text(TickLabel(tick, x_step), {x, plot_bottom + 16}, 12, true);
  }
  for (const double tick : y_ticks) {
    const double y = ToPixel({0, tick}).y();
    cv::line(image, px({left_, y}), px({plot_right, y}), cv::Scalar(221, 221, 221), 1);
    const std::string label = TickLabel(tick, y_step);
    text(label, {left_ - 8 - 7.0 * label.size(), y + 4}, 12);
  }
  cv::Mat plot = image(frame);  // the data, clipped to the frame
  const cv::Point2d offset = px({left_, top_});
  const auto in_plot = [&](const Eigen::Vector2d& data) { return px(ToPixel(data)) - offset; };
  for (const Element& element : elements_) {
    const cv::Scalar color = OverWhite(element.color, element.opacity);
    switch (element.kind) {
      case Element::Kind::kLine: {
        std::vector<cv::Point> points;
        for (const Eigen::Vector2d& point : element.points) points.push_back(in_plot(point));
        cv::polylines(plot, points, false, color, thickness(element.size), cv::LINE_AA);
        break;
      }
      case Element::Kind::kDot:
        cv::circle(plot, in_plot(element.points[0]), std::max(1, static_cast<int>(std::lround(element.size * scale))),
                   color, cv::FILLED, cv::LINE_AA);
        break;
      case Element::Kind::kCross: {
        const cv::Point2d centre = in_plot(element.points[0]);
        const double h = element.points[1].x() * scale;
        cv::line(plot, centre + cv::Point2d(-h, -h), centre + cv::Point2d(h, h), color, thickness(element.size), cv::LINE_AA);
        cv::line(plot, centre + cv::Point2d(-h, h), centre + cv::Point2d(h, -h), color, thickness(element.size), cv::LINE_AA);
        break;
      }
      case Element::Kind::kBox:
      case Element::Kind::kFilledBox:
        cv::rectangle(plot, cv::Rect(in_plot(element.points[0]), in_plot(element.points[1])), color,
                      element.kind == Element::Kind::kFilledBox ? cv::FILLED : thickness(element.size), cv::LINE_AA);
        break;
    }
  }
  cv::rectangle(image, frame, cv::Scalar(0, 0, 0), 1);
  // The title's baseline one glyph height below the top edge (Hershey glyphs rise above the
  // size asked for), the y label's on its own line between it and the frame.
  const int title_height = cv::getTextSize(title_, cv::FONT_HERSHEY_SIMPLEX, 16 / 22.0, 1, nullptr).height;
  text(title_, {left_, 10.0 + title_height}, 16);
  text(x_label_, {0.5 * (left_ + plot_right), height_ - 12.0}, 13, true);
  text(y_label_, {8, top_ - 8}, 13);  // above the axis: OpenCV draws no rotated text
  double y = top_ + 10;
  for (const auto& [label, color] : legend_) {
    cv::rectangle(image, cv::Rect(px({plot_right + 10, y}), px({plot_right + 22, y + 12})), OverWhite(color, 1), cv::FILLED);
    text(label, {plot_right + 28, y + 10}, 12);
    y += 20;
  }
  if (color_bar_) {
    const auto& [label, range] = *color_bar_;
    text(label, {plot_right + 10, y + 10}, 12);
    y += 18;
    for (int i = 0; i < 20; ++i) {
      const auto ramp = RampColor(1 - i / 19.0);
      cv::rectangle(image, cv::Rect(px({plot_right + 10, y + 8 * i}), px({plot_right + 26, y + 8 * i + 8})),
                    cv::Scalar(ramp[2], ramp[1], ramp[0]), cv::FILLED);
    }
    text(fmt::format("{:.3g}", range.second), {plot_right + 30, y + 8}, 11);
    text(fmt::format("{:.3g}", range.first), {plot_right + 30, y + 160}, 11);
  }
  std::vector<std::uint8_t> png;
  cv::imencode(".png", image, png);
  WriteFileAtomically(stem.string() + ".png", std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace uwsfm
