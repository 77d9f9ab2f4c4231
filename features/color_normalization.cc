#include "features/color_normalization.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <mutex>
#include <unordered_map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "io/atomic_file.h"
#include "io/image_list.h"
#include "io/image_reader.h"
#include "io/navigation.h"

namespace uwsfm {
namespace {

// 256-bin histograms per grid cell and channel.
struct CellHistograms {
  int cols = 0, rows = 0;
  std::vector<std::uint32_t> counts;  // (cell * 3 + channel) * 256 + value
  void Resize(int c, int r) {
    cols = c;
    rows = r;
    counts.assign(static_cast<std::size_t>(c) * r * 3 * 256, 0);
  }
  void Add(const cv::Mat& image) {
    for (int y = 0; y < image.rows; ++y) {
      const int cy = y * rows / image.rows;
      const cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
      for (int x = 0; x < image.cols; ++x) {
        const std::size_t cell = static_cast<std::size_t>(cy) * cols + x * cols / image.cols;
        for (int c = 0; c < 3; ++c) ++counts[(cell * 3 + c) * 256 + row[x][c]];
      }
    }
  }
  void Merge(const CellHistograms& other) {
    for (std::size_t i = 0; i < counts.size(); ++i) counts[i] += other.counts[i];
  }
  // Median and spread (IQR / 1.349, the std of a normal) maps, one CV_32FC3 each at grid size.
  void Statistics(cv::Mat* median, cv::Mat* spread) const {
    *median = cv::Mat(rows, cols, CV_32FC3);
    *spread = cv::Mat(rows, cols, CV_32FC3);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        for (int channel = 0; channel < 3; ++channel) {
          const std::uint32_t* histogram = &counts[((static_cast<std::size_t>(r) * cols + c) * 3 + channel) * 256];
          std::uint64_t total = 0;
          for (int v = 0; v < 256; ++v) total += histogram[v];
          const auto quantile = [&](double q) {
            const double target = q * total;
            std::uint64_t sum = 0;
            for (int v = 0; v < 256; ++v) {
              if (sum + histogram[v] >= target && histogram[v] > 0) {
                return v + (target - sum) / histogram[v] - 0.5;  // interpolated within the bin
              }
              sum += histogram[v];
            }
            return 255.0;
          };
          median->at<cv::Vec3f>(r, c)[channel] = static_cast<float>(total ? quantile(0.5) : 128.0);
          spread->at<cv::Vec3f>(r, c)[channel] =
              static_cast<float>(total ? std::max(1.0, (quantile(0.75) - quantile(0.25)) / 1.349) : 40.0);
        }
      }
    }
    // The nuisances vary smoothly: a light blur keeps cells with few samples in line.
    cv::GaussianBlur(*median, *median, cv::Size(3, 3), 0.8, 0.8, cv::BORDER_REPLICATE);
    cv::GaussianBlur(*spread, *spread, cv::Size(3, 3), 0.8, 0.8, cv::BORDER_REPLICATE);
  }
};

// Mean grey level of 8 x 6 blocks of an image.
cv::Mat BlockMeans(const cv::Mat& image) {
  cv::Mat gray, blocks;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }
  cv::resize(gray, blocks, cv::Size(8, 6), 0, 0, cv::INTER_AREA);
  blocks.convertTo(blocks, CV_64F);
  return blocks;
}

// The non-uniformity of the sequence's mean image, from each image's block means (summed in
// image order, so the figure does not depend on the thread count).
double SequenceNonUniformity(const std::vector<cv::Mat>& block_means) {
  cv::Mat sum = cv::Mat::zeros(6, 8, CV_64F);
  for (const cv::Mat& blocks : block_means) {
    if (!blocks.empty()) sum += blocks;
  }
  return IlluminationNonUniformity(sum);
}

}  // namespace

double IlluminationNonUniformity(const cv::Mat& mean_image) {
  cv::Mat blocks;
  cv::resize(mean_image, blocks, cv::Size(8, 6), 0, 0, cv::INTER_AREA);
  cv::Scalar mean, stddev;
  cv::meanStdDev(blocks, mean, stddev);
  return mean[0] > 0 ? stddev[0] / mean[0] : 0.0;
}

NormalizeSummary RunNormalize(const NormalizeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const Workspace& workspace = options.workspace;
  const std::vector<std::string> names = ListImages(workspace.Images());
  if (names.empty()) throw InputError(workspace.Images().string() + ": no images found");
  NormalizeSummary summary;
  summary.num_images = names.size();

  // Altitude bins from nav.csv, by quantiles so that each holds about as many images.
  std::vector<double> altitude(names.size(), 0.0);
  int bins = 1;
  std::vector<double> bin_centres{0.0};
  if (options.altitude_bins > 1 && std::filesystem::exists(workspace.Navigation())) {
    const Navigation navigation = ReadNavigation(workspace.Navigation().string());
    std::unordered_map<std::string, double> altitude_of;
    for (const NavRecord& record : navigation.records) {
      if (record.altitude_m) altitude_of[record.image] = *record.altitude_m;
    }
    if (!altitude_of.empty()) {
      std::vector<double> sorted;
      for (std::size_t i = 0; i < names.size(); ++i) {
        const auto it = altitude_of.find(names[i]);
        altitude[i] = it != altitude_of.end() ? it->second : NAN;
        if (std::isfinite(altitude[i])) sorted.push_back(altitude[i]);
      }
      std::sort(sorted.begin(), sorted.end());
      bins = std::min<int>(options.altitude_bins, std::max<std::size_t>(1, sorted.size() / 20));
      bin_centres.assign(bins, 0.0);
      for (int b = 0; b < bins; ++b) bin_centres[b] = sorted[(2 * b + 1) * sorted.size() / (2 * bins)];
      const double median = sorted[sorted.size() / 2];
      for (double& a : altitude) {
        if (!std::isfinite(a)) a = median;  // no altitude: the typical one
      }
    } else {
      spdlog::warn("{}: no altitude column; one set of lighting statistics for all images",
                   workspace.Navigation().string());
    }
  }
  summary.altitude_bins = bins;
  // The two bins an altitude falls between, and the weight of the upper one.
  const auto bin_weights = [&](double a) -> std::pair<int, double> {
    if (bins == 1 || a <= bin_centres.front()) return {0, 0.0};
    if (a >= bin_centres.back()) return {bins - 2, 1.0};
    int b = 0;
    while (a > bin_centres[b + 1]) ++b;
    return {b, (a - bin_centres[b]) / (bin_centres[b + 1] - bin_centres[b])};
  };
  const auto nearest_bin = [&](double a) {
    const auto [b, w] = bin_weights(a);
    return bins == 1 ? 0 : b + (w > 0.5 ? 1 : 0);
  };

  // Pass 1: histograms, per thread and bin, merged in a fixed order.
  const int threads = std::min<int>(EffectiveNumThreads(options.threads), static_cast<int>(names.size()));
  cv::Size size;
  {
    std::string error;
    const cv::Mat first = ReadImage(workspace.Images() / names.front(), cv::IMREAD_COLOR, &error);
    if (first.empty()) throw InputError((workspace.Images() / names.front()).string() + ": " + error);
    size = first.size();
  }
  const int grid_cols = std::max(1, std::min(options.grid_cols, size.width));
  const int grid_rows = std::max(1, grid_cols * size.height / size.width);
  std::vector<std::vector<CellHistograms>> histograms(threads, std::vector<CellHistograms>(bins));
  for (auto& per_thread : histograms) {
    for (CellHistograms& h : per_thread) h.Resize(grid_cols, grid_rows);
  }
  // Block means per image, for the non-uniformity of the sequence's mean image.
  std::vector<cv::Mat> before(names.size()), after(names.size());
  std::vector<char> usable(names.size(), 0);
  std::mutex mutex;
  {
    Progress progress("normalize: statistics", names.size(), "images");
    ParallelFor(threads, threads, [&](std::size_t t) {
      for (std::size_t i = t * names.size() / threads; i < (t + 1) * names.size() / threads; ++i) {
        std::string error;
        const cv::Mat image = ReadImage(workspace.Images() / names[i], cv::IMREAD_COLOR, &error);
        if (image.empty() || image.size() != size) {
          const std::string why = image.empty() ? error : "size differs from the first image's";
          spdlog::warn("{}: {}; skipped", (workspace.Images() / names[i]).string(), why);
          std::lock_guard lock(mutex);
          summary.failed.push_back(names[i] + ": " + why);
        } else {
          histograms[t][nearest_bin(altitude[i])].Add(image);
          before[i] = BlockMeans(image);
          usable[i] = 1;
        }
        progress.Advance();
      }
    });
  }
  std::vector<cv::Mat> medians(bins), spreads(bins);
  for (int b = 0; b < bins; ++b) {
    for (int t = 1; t < threads; ++t) histograms[0][b].Merge(histograms[t][b]);
    cv::Mat median, spread;
    histograms[0][b].Statistics(&median, &spread);
    cv::resize(median, medians[b], size, 0, 0, cv::INTER_LINEAR);
    cv::resize(spread, spreads[b], size, 0, 0, cv::INTER_LINEAR);
  }
  histograms.clear();

  // Pass 2: normalize and write, same names and formats, under WS/normalized/.
  {
    Progress progress("normalize: write", names.size(), "images");
    ParallelFor(names.size(), options.threads, [&](std::size_t i) {
      progress.Advance();
      if (!usable[i]) return;
      const std::filesystem::path output = PathInside(workspace.Normalized(), names[i]);
      std::string error;
      const cv::Mat image = ReadImage(workspace.Images() / names[i], cv::IMREAD_COLOR, &error);
      if (image.empty()) return;
      const auto [b, w] = bin_weights(altitude[i]);
      cv::Mat median = medians[b], spread = spreads[b];
      if (bins > 1 && w > 0) {
        cv::addWeighted(medians[b], 1 - w, medians[b + 1], w, 0, median);
        cv::addWeighted(spreads[b], 1 - w, spreads[b + 1], w, 0, spread);
      }
      cv::Mat value;
      image.convertTo(value, CV_32FC3);
      // (Scalar::all: a bare double would shift the first channel only.)
      cv::Mat normalized = (value - median) / spread * options.target_std + cv::Scalar::all(options.target_mean);
      cv::Mat result;
      normalized.convertTo(result, CV_8UC3);  // rounds and saturates
      after[i] = BlockMeans(result);
      if (!options.overwrite && std::filesystem::exists(output)) {
        std::lock_guard lock(mutex);
        ++summary.already_done;
        return;
      }
      std::filesystem::create_directories(output.parent_path());
      std::vector<unsigned char> bytes;
      cv::imencode(output.extension().string(), result, bytes, {cv::IMWRITE_JPEG_QUALITY, 95, cv::IMWRITE_PNG_COMPRESSION, 3});
      WriteFileAtomically(output, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      std::lock_guard lock(mutex);
      ++summary.written;
    });
  }
  summary.uniformity_before = SequenceNonUniformity(before);
  summary.uniformity_after = SequenceNonUniformity(after);
  std::sort(summary.failed.begin(), summary.failed.end());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace uwsfm
