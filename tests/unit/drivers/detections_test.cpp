// Detection masks on the wire: run-length encoding and a decoder with a named error per reject.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "drivers/detections/rle.h"

namespace vantage::detections {
namespace {

Detection detection(int x, int y, int w, int h, std::mt19937& rng, const std::string& label) {
  Detection d;
  d.track_id = 7;
  d.label = label;
  d.score = 0.83f;
  d.box = cv::Rect(x, y, w, h);
  d.mask = cv::Mat(h, w, CV_8U, cv::Scalar(0));
  cv::ellipse(d.mask, cv::Point(w / 2, h / 2), cv::Size(w / 3, h / 3), 0, 0, 360, 255, -1);
  std::uniform_int_distribution<int> px(0, w * h - 1);
  for (int i = 0; i < 20; ++i) d.mask.data[px(rng)] ^= 255;  // ragged edges
  return d;
}

TEST(DetectionRle, EncodesRowMajorRunsStartingWithZeros) {
  cv::Mat m = (cv::Mat_<std::uint8_t>(2, 3) << 0, 0, 1, 1, 1, 0);
  const RleMask r = encodeMask(m);
  EXPECT_EQ(r.runs, (std::vector<std::uint32_t>{2, 3, 1}));
  cv::Mat starts_inside = (cv::Mat_<std::uint8_t>(1, 3) << 5, 5, 0);
  EXPECT_EQ(encodeMask(starts_inside).runs, (std::vector<std::uint32_t>{0, 2, 1}));
  EXPECT_EQ(cv::countNonZero(decodeMask(r) != (m * 255)), 0);
}

TEST(DetectionRle, RejectsRunsThatDoNotCoverTheMask) {
  RleMask r{3, 2, {2, 3}};
  EXPECT_THROW(decodeMask(r), std::invalid_argument);
}

TEST(DetectionWire, FrameRoundTrips) {
  std::mt19937 rng(3);
  DetectionFrame f;
  f.stamp = 123'456'789;
  f.detections.push_back(detection(10, 20, 40, 30, rng, "chair"));
  f.detections.push_back(detection(1900, 0, 60, 50, rng, "forklift"));  // wraps the seam
  const auto bytes = encodeDetections(f, 1920, 880);
  const DecodedDetections d = decodeDetections(bytes);
  ASSERT_EQ(d.error, DecodeError::None) << decodeErrorName(d.error);
  EXPECT_EQ(d.image_width, 1920);
  EXPECT_EQ(d.frame.stamp, f.stamp);
  ASSERT_EQ(d.frame.detections.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const Detection& a = f.detections[i];
    const Detection& b = d.frame.detections[i];
    EXPECT_EQ(b.label, a.label);
    EXPECT_EQ(b.box, a.box);
    EXPECT_EQ(b.score, a.score);
    EXPECT_EQ(b.track_id, a.track_id);
    EXPECT_EQ(cv::countNonZero((a.mask != 0) != (b.mask != 0)), 0);
    EXPECT_EQ(b.area(), a.area());
  }
  // RLE of a blob is far smaller than the raw mask.
  EXPECT_LT(bytes.size(), static_cast<std::size_t>(40 * 30 + 60 * 50) / 3);
}

TEST(DetectionWire, NamesEveryReject) {
  std::mt19937 rng(4);
  DetectionFrame f;
  f.detections.push_back(detection(5, 5, 10, 8, rng, "arm"));
  const auto good = encodeDetections(f, 100, 50);
  auto error = [](std::vector<std::uint8_t> b) { return decodeDetections(b).error; };
  EXPECT_EQ(error({}), DecodeError::Truncated);
  auto b = good;
  b[0] = 'X';
  EXPECT_EQ(error(b), DecodeError::BadMagic);
  for (std::size_t n = 4; n < good.size(); n += 3)
    EXPECT_EQ(error(std::vector<std::uint8_t>(good.begin(), good.begin() + n)),
              DecodeError::Truncated)
        << n;
  b = good;
  b.push_back(0);
  EXPECT_EQ(error(b), DecodeError::TrailingBytes);
  const std::size_t det = 4 + 8 + 4 + 4 + 4;  // first detection
  b = good;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(b.data() + det + 4, &nan, 4);
  EXPECT_EQ(error(b), DecodeError::BadScore);
  b = good;
  const std::int32_t tall = 60;
  std::memcpy(b.data() + det + 20, &tall, 4);  // y + height beyond the image
  EXPECT_EQ(error(b), DecodeError::BadBox);
  b = good;
  const std::uint16_t long_label = 300;
  std::memcpy(b.data() + det + 24, &long_label, 2);
  EXPECT_EQ(error(b), DecodeError::BadLabel);
  b = good;
  b[b.size() - 1] = static_cast<std::uint8_t>(b[b.size() - 1] + 1);  // runs no longer add up
  EXPECT_EQ(error(b), DecodeError::BadRuns);
  b = good;
  const std::uint32_t many = 5000;
  std::memcpy(b.data() + 20, &many, 4);
  EXPECT_EQ(error(b), DecodeError::TooMany);
}

TEST(DetectionWire, RandomBytesNeverCrash) {
  std::mt19937 rng(9);
  std::mt19937 mrng(5);
  DetectionFrame f;
  f.detections.push_back(detection(0, 0, 16, 16, mrng, "x"));
  const auto good = encodeDetections(f, 64, 64);
  int ok = 0;
  for (int i = 0; i < 2000; ++i) {
    auto b = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    const auto d = decodeDetections(b);
    if (d.error == DecodeError::None) {
      ++ok;
      for (const auto& det : d.frame.detections) {
        EXPECT_EQ(det.mask.rows, det.box.height);
        EXPECT_EQ(det.mask.cols, det.box.width);
      }
    } else {
      EXPECT_TRUE(d.frame.detections.empty());
    }
  }
  EXPECT_LT(ok, 2000);
}

}  // namespace
}  // namespace vantage::detections
