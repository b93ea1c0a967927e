// Mask RLE and detection-frame (de)serialisation. The decoder bounds every count before it
// allocates, so a hostile message costs at most its own size plus the declared mask area.
#include "drivers/detections/rle.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace vantage::detections {

namespace {

constexpr char kMagic[4] = {'V', 'D', 'T', '1'};

template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

void putVarint(std::vector<std::uint8_t>& out, std::uint32_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<std::uint8_t>(v));
}

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> b) : b_(b) {}
  template <class T>
  bool get(T& v) {
    if (b_.size() - pos_ < sizeof(T)) return false;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool bytes(std::size_t n, const std::uint8_t*& p) {
    if (b_.size() - pos_ < n) return false;
    p = b_.data() + pos_;
    pos_ += n;
    return true;
  }
  // 0 = ok, 1 = truncated, 2 = malformed (more than 5 bytes or above 32 bits)
  int varint(std::uint32_t& v) {
    std::uint64_t acc = 0;
    for (int i = 0; i < 5; ++i) {
      if (pos_ >= b_.size()) return 1;
      const std::uint8_t byte = b_[pos_++];
      acc |= static_cast<std::uint64_t>(byte & 0x7F) << (7 * i);
      if (!(byte & 0x80)) {
        if (acc > 0xFFFFFFFFull) return 2;
        v = static_cast<std::uint32_t>(acc);
        return 0;
      }
    }
    return 2;
  }
  bool atEnd() const { return pos_ == b_.size(); }

 private:
  std::span<const std::uint8_t> b_;
  std::size_t pos_ = 0;
};

}  // namespace

RleMask encodeMask(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8U);
  RleMask r;
  r.width = mask.cols;
  r.height = mask.rows;
  bool inside = false;
  std::uint32_t run = 0;
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      const bool v = row[x] != 0;
      if (v != inside) {
        r.runs.push_back(run);
        run = 0;
        inside = v;
      }
      ++run;
    }
  }
  r.runs.push_back(run);
  return r;
}

cv::Mat decodeMask(const RleMask& rle) {
  if (rle.width < 0 || rle.height < 0) throw std::invalid_argument("rle: negative size");
  const std::uint64_t area = static_cast<std::uint64_t>(rle.width) * rle.height;
  std::uint64_t sum = 0;
  for (auto r : rle.runs) sum += r;
  if (sum != area)
    throw std::invalid_argument("rle: runs cover " + std::to_string(sum) + " pixels, mask has " +
                                std::to_string(area));
  cv::Mat m(rle.height, rle.width, CV_8U, cv::Scalar(0));
  std::uint8_t* p = m.ptr<std::uint8_t>(0);
  std::uint64_t pos = 0;
  bool inside = false;
  for (auto r : rle.runs) {
    if (inside) std::memset(p + pos, 255, r);
    pos += r;
    inside = !inside;
  }
  return m;
}

std::vector<std::uint8_t> encodeDetections(const DetectionFrame& frame, int image_width,
                                           int image_height) {
  std::vector<std::uint8_t> out;
  out.reserve(24 + 64 * frame.detections.size());
  for (char c : kMagic) out.push_back(static_cast<std::uint8_t>(c));
  put<std::int64_t>(out, frame.stamp);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(image_width));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(image_height));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(frame.detections.size()));
  for (const Detection& d : frame.detections) {
    if (d.label.size() > kMaxLabelBytes) throw std::invalid_argument("detections: label too long");
    if (d.mask.rows != d.box.height || d.mask.cols != d.box.width)
      throw std::invalid_argument("detections: mask size differs from its box");
    put<std::int32_t>(out, d.track_id);
    put<float>(out, d.score);
    put<std::int32_t>(out, d.box.x);
    put<std::int32_t>(out, d.box.y);
    put<std::int32_t>(out, d.box.width);
    put<std::int32_t>(out, d.box.height);
    put<std::uint16_t>(out, static_cast<std::uint16_t>(d.label.size()));
    out.insert(out.end(), d.label.begin(), d.label.end());
    const RleMask rle = encodeMask(d.mask);
    put<std::uint32_t>(out, static_cast<std::uint32_t>(rle.runs.size()));
    for (auto r : rle.runs) putVarint(out, r);
  }
  return out;
}

const char* decodeErrorName(DecodeError e) {
  switch (e) {
    case DecodeError::None:
      return "none";
    case DecodeError::Truncated:
      return "truncated";
    case DecodeError::BadMagic:
      return "bad_magic";
    case DecodeError::BadBox:
      return "bad_box";
    case DecodeError::BadScore:
      return "bad_score";
    case DecodeError::BadLabel:
      return "bad_label";
    case DecodeError::BadRuns:
      return "bad_runs";
    case DecodeError::TooMany:
      return "too_many";
    case DecodeError::TrailingBytes:
      return "trailing_bytes";
  }
  return "unknown";
}

DecodeError checkImageSize(std::int64_t image_width, std::int64_t image_height) {
  const bool ok =
      image_width > 0 && image_height > 0 && image_width <= 65536 && image_height <= 65536;
  return ok ? DecodeError::None : DecodeError::BadBox;
}

DecodeError checkDetection(std::int64_t x, std::int64_t y, std::int64_t width, std::int64_t height,
                           float score, std::size_t label_bytes, std::int64_t image_width,
                           std::int64_t image_height) {
  if (!std::isfinite(score) || score < 0.0f || score > 1.0f) return DecodeError::BadScore;
  if (width <= 0 || height <= 0 || x < 0 || y < 0 || x >= image_width ||
      y + height > image_height || x + width > 2 * image_width || width > image_width)
    return DecodeError::BadBox;
  if (label_bytes > kMaxLabelBytes) return DecodeError::BadLabel;
  return DecodeError::None;
}

DecodedDetections decodeDetections(std::span<const std::uint8_t> bytes) {
  DecodedDetections res;
  auto fail = [&](DecodeError e) {
    res.error = e;
    res.frame.detections.clear();
    return res;
  };
  Reader rd(bytes);
  const std::uint8_t* magic = nullptr;
  if (!rd.bytes(4, magic)) return fail(DecodeError::Truncated);
  if (std::memcmp(magic, kMagic, 4) != 0) return fail(DecodeError::BadMagic);
  std::uint32_t w = 0, h = 0, count = 0;
  if (!rd.get(res.frame.stamp) || !rd.get(w) || !rd.get(h) || !rd.get(count))
    return fail(DecodeError::Truncated);
  if (checkImageSize(w, h) != DecodeError::None) return fail(DecodeError::BadBox);
  if (count > kMaxDetections) return fail(DecodeError::TooMany);
  res.image_width = static_cast<int>(w);
  res.image_height = static_cast<int>(h);
  std::uint64_t total_area = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    Detection d;
    std::int32_t x, y, bw, bh;
    std::uint16_t label_len;
    if (!rd.get(d.track_id) || !rd.get(d.score) || !rd.get(x) || !rd.get(y) || !rd.get(bw) ||
        !rd.get(bh) || !rd.get(label_len))
      return fail(DecodeError::Truncated);
    if (const DecodeError e = checkDetection(x, y, bw, bh, d.score, label_len, w, h);
        e != DecodeError::None)
      return fail(e);
    const std::uint8_t* label = nullptr;
    if (!rd.bytes(label_len, label)) return fail(DecodeError::Truncated);
    d.label.assign(reinterpret_cast<const char*>(label), label_len);
    d.box = cv::Rect(x, y, bw, bh);
    const std::uint64_t area = static_cast<std::uint64_t>(bw) * static_cast<std::uint64_t>(bh);
    total_area += area;
    if (total_area > kMaxTotalMaskArea) return fail(DecodeError::TooMany);
    std::uint32_t nruns = 0;
    if (!rd.get(nruns)) return fail(DecodeError::Truncated);
    if (nruns == 0 || nruns > area + 1) return fail(DecodeError::BadRuns);
    RleMask rle;
    rle.width = bw;
    rle.height = bh;
    rle.runs.reserve(std::min<std::uint32_t>(nruns, 1u << 16));
    std::uint64_t sum = 0;
    for (std::uint32_t i = 0; i < nruns; ++i) {
      std::uint32_t r = 0;
      const int st = rd.varint(r);
      if (st == 1) return fail(DecodeError::Truncated);
      if (st == 2) return fail(DecodeError::BadRuns);
      sum += r;
      if (sum > area) return fail(DecodeError::BadRuns);
      rle.runs.push_back(r);
    }
    if (sum != area) return fail(DecodeError::BadRuns);
    d.mask = decodeMask(rle);
    res.frame.detections.push_back(std::move(d));
  }
  if (!rd.atEnd()) return fail(DecodeError::TrailingBytes);
  return res;
}

}  // namespace vantage::detections
