#include "tools/sim/camera.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <map>

#include "tools/sim/random.h"

namespace vantage::sim {
namespace {

// Box of the columns in `used` (one flag per image column), wrapping across the seam when that
// is tighter: the box starts after the widest run of unused columns.
std::pair<int, int> wrappedColumns(const std::vector<std::uint8_t>& used) {
  const int W = static_cast<int>(used.size());
  int best_gap = 0, best_end = 0;  // gap ending just before column best_end
  int run = 0;
  for (int i = 0; i < 2 * W; ++i) {
    if (!used[i % W]) {
      if (++run > best_gap && run <= W) {
        best_gap = run;
        best_end = (i + 1) % W;
      }
    } else {
      run = 0;
    }
  }
  if (best_gap == 0) return {0, W};
  return {best_end, W - best_gap};
}

Detection cutDetection(const cv::Mat& mask_full, int x0, int width, int y0, int height) {
  Detection d;
  d.box = cv::Rect(x0, y0, width, height);
  d.mask = cv::Mat::zeros(height, width, CV_8U);
  const int W = mask_full.cols;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = mask_full.ptr<std::uint8_t>(y0 + y);
    std::uint8_t* dst = d.mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < width; ++x) dst[x] = src[(x0 + x) % W] ? 255 : 0;
  }
  return d;
}

// The detection of a full-image binary mask (nullopt when empty).
std::optional<Detection> detectionOfMask(const cv::Mat& mask) {
  const int W = mask.cols, H = mask.rows;
  std::vector<std::uint8_t> used(W, 0);
  int y0 = H, y1 = -1;
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    bool any = false;
    for (int x = 0; x < W; ++x) {
      if (row[x]) {
        used[x] = 1;
        any = true;
      }
    }
    if (any) {
      y0 = std::min(y0, y);
      y1 = y;
    }
  }
  if (y1 < 0) return std::nullopt;
  const auto [x0, width] = wrappedColumns(used);
  return cutDetection(mask, x0, width, y0, y1 - y0 + 1);
}

}  // namespace

DetectionFrame detectInstances(const World& world, const cv::Mat& instances,
                               const DetectorConfig& config, std::uint64_t seed,
                               std::uint64_t frame_index, TimeNs stamp) {
  DetectionFrame out;
  out.stamp = stamp;
  // Pixel counts per target instance.
  std::map<int, int> count;
  for (int y = 0; y < instances.rows; ++y) {
    const std::int32_t* row = instances.ptr<std::int32_t>(y);
    for (int x = 0; x < instances.cols; ++x) {
      const int id = row[x];
      if (id != kNoInstance && world.instance(id).target) ++count[id];
    }
  }
  std::vector<std::string> labels;
  for (int id : world.targets()) {
    const std::string& l = world.instance(id).label;
    if (std::find(labels.begin(), labels.end(), l) == labels.end()) labels.push_back(l);
  }
  for (const auto& [id, n] : count) {
    if (n < config.min_pixels) continue;
    if (config.false_negative_rate > 0 &&
        uniform01(hashKeys(seed, frame_index, static_cast<std::uint64_t>(id), 1)) <
            config.false_negative_rate) {
      continue;
    }
    cv::Mat mask = (instances == id);
    if (config.mask_dilate_px != 0) {
      const int r = std::abs(config.mask_dilate_px);
      const cv::Mat k =
          cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
      if (config.mask_dilate_px > 0) {
        cv::dilate(mask, mask, k);
      } else {
        cv::erode(mask, mask, k);
      }
    }
    std::optional<Detection> d = detectionOfMask(mask);
    if (!d) continue;
    d->track_id = id;
    d->label = world.instance(id).label;
    if (labels.size() > 1 && config.label_confusion_rate > 0 &&
        uniform01(hashKeys(seed, frame_index, static_cast<std::uint64_t>(id), 2)) <
            config.label_confusion_rate) {
      const auto pick =
          hashKeys(seed, frame_index, static_cast<std::uint64_t>(id), 3) % (labels.size() - 1);
      std::vector<std::string> others;
      for (const auto& l : labels) {
        if (l != d->label) others.push_back(l);
      }
      d->label = others[pick];
    }
    d->score = static_cast<float>(
        config.score_min +
        (1.0 - config.score_min) *
            uniform01(hashKeys(seed, frame_index, static_cast<std::uint64_t>(id), 4)));
    out.detections.push_back(std::move(*d));
  }
  // False positives: elliptic blobs at random places, labelled as a random target label.
  if (config.false_positives_per_frame > 0 && !labels.empty()) {
    // Poisson count by inversion on one uniform.
    const double u = uniform01(hashKeys(seed, frame_index, 0xF00D));
    int k = 0;
    double p = std::exp(-config.false_positives_per_frame), cdf = p;
    while (u > cdf && k < 100) {
      ++k;
      p *= config.false_positives_per_frame / k;
      cdf += p;
    }
    for (int i = 0; i < k; ++i) {
      auto r = [&](int key) { return uniform01(hashKeys(seed, frame_index, 0xBEEF + i, key)); };
      const int W = instances.cols, H = instances.rows;
      cv::Mat mask = cv::Mat::zeros(H, W, CV_8U);
      const cv::Point c(static_cast<int>(r(1) * W), static_cast<int>(H * (0.35 + 0.4 * r(2))));
      const cv::Size axes(static_cast<int>(8 + r(3) * W * 0.03),
                          static_cast<int>(8 + r(4) * H * 0.06));
      cv::ellipse(mask, c, axes, 0, 0, 360, cv::Scalar(255), cv::FILLED);
      std::optional<Detection> d = detectionOfMask(mask);
      if (!d) continue;
      d->track_id = -1;
      d->label = labels[static_cast<std::size_t>(r(5) * labels.size()) % labels.size()];
      d->score = static_cast<float>(0.3 + 0.6 * r(6));
      out.detections.push_back(std::move(*d));
    }
  }
  return out;
}

}  // namespace vantage::sim
