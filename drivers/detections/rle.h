// Run-length encoding of instance masks and the byte layout of a detection frame on the wire
// (the payload a DDS or socket transport carries). Decoding is a pure parser with a named error.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "core/sensors/camera_frame.h"

namespace vantage::detections {

// A binary mask as alternating run lengths in row-major order, starting with a run of zeros
// (which may be 0 long): {2, 3, 1} over a 2×3 mask is 0 0 1 / 1 1 0.
struct RleMask {
  int width = 0;
  int height = 0;
  std::vector<std::uint32_t> runs;
};

RleMask encodeMask(const cv::Mat& mask);  // CV_8U; nonzero = inside
// Throws std::invalid_argument when the runs do not add up to width × height.
cv::Mat decodeMask(const RleMask& rle);

// Wire layout, little endian:
//   "VDT1" | stamp i64 | image_width u32 | image_height u32 | count u32 | count × detection
//   detection: track_id i32 | score f32 | box x,y,w,h i32 | label_len u16 | label bytes |
//              runs u32 | runs × LEB128 varint
std::vector<std::uint8_t> encodeDetections(const DetectionFrame& frame, int image_width,
                                           int image_height);

enum class DecodeError {
  None,
  Truncated,  // ended inside a field
  BadMagic,
  BadBox,         // empty, negative, or outside the image (x may wrap: x + w ≤ 2 × width)
  BadScore,       // not finite or outside [0, 1]
  BadLabel,       // longer than 256 bytes
  BadRuns,        // runs that do not add up to the box area, or a malformed varint
  TooMany,        // more than 4096 detections, or masks over 64 Mpx in total
  TrailingBytes,  // data after the last detection
};
const char* decodeErrorName(DecodeError e);

// Limits every decoder of detections applies (this wire layout, the DDS message).
inline constexpr std::uint32_t kMaxDetections = 4096;
inline constexpr std::uint64_t kMaxTotalMaskArea = 64ull << 20;  // px, over a frame's masks
inline constexpr std::size_t kMaxLabelBytes = 256;
// The image a frame of detections was made on: BadBox unless both sides are in [1, 65536].
DecodeError checkImageSize(std::int64_t image_width, std::int64_t image_height);
// One detection on that image: its score in [0, 1] (BadScore), its box inside the image, x
// wrapping around the 360° seam up to twice the width (BadBox), its label's length (BadLabel).
DecodeError checkDetection(std::int64_t x, std::int64_t y, std::int64_t width, std::int64_t height,
                           float score, std::size_t label_bytes, std::int64_t image_width,
                           std::int64_t image_height);

struct DecodedDetections {
  DecodeError error = DecodeError::None;
  DetectionFrame frame;
  int image_width = 0;
  int image_height = 0;
};

DecodedDetections decodeDetections(std::span<const std::uint8_t> bytes);

}  // namespace vantage::detections
