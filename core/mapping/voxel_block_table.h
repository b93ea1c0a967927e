// Flat open-addressing hash table from a block's integer coordinates to a dense index, the
// look-up structure of the occupancy map's blocks: one multiply and usually one probe per query.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vantage::mapping {

// Block coordinates are packed into 63 bits (21 per axis, biased), which bounds the grid to
// ±2^20 blocks per axis; packable() says whether a block lies inside that range.
class VoxelBlockTable {
 public:
  static constexpr int kAxisBits = 21;
  static constexpr std::int64_t kAxisBias = std::int64_t{1} << (kAxisBits - 1);
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  static bool packable(int bx, int by, int bz) {
    return bx >= -kAxisBias && bx < kAxisBias && by >= -kAxisBias && by < kAxisBias &&
           bz >= -kAxisBias && bz < kAxisBias;
  }
  static std::uint64_t pack(int bx, int by, int bz) {
    return (static_cast<std::uint64_t>(bx + kAxisBias) << (2 * kAxisBits)) |
           (static_cast<std::uint64_t>(by + kAxisBias) << kAxisBits) |
           static_cast<std::uint64_t>(bz + kAxisBias);
  }
  static void unpack(std::uint64_t key, int& bx, int& by, int& bz) {
    constexpr std::uint64_t kMask = (std::uint64_t{1} << kAxisBits) - 1;
    bx = static_cast<int>(static_cast<std::int64_t>((key >> (2 * kAxisBits)) & kMask) - kAxisBias);
    by = static_cast<int>(static_cast<std::int64_t>((key >> kAxisBits) & kMask) - kAxisBias);
    bz = static_cast<int>(static_cast<std::int64_t>(key & kMask) - kAxisBias);
  }

  VoxelBlockTable() { rehash(64); }

  std::size_t size() const { return size_; }
  std::size_t bytes() const {
    return keys_.capacity() * (sizeof(std::uint64_t) + sizeof(std::uint32_t));
  }

  // Index stored for `key`, or kNone.
  std::uint32_t find(std::uint64_t key) const {
    for (std::size_t s = slot(key);; s = (s + 1) & mask_) {
      const std::uint64_t k = keys_[s];
      if (k == key) return values_[s];
      if (k == kEmpty) return kNone;
    }
  }

  // Stores key → value; the key must not be present yet.
  void insert(std::uint64_t key, std::uint32_t value) {
    assert(key != kEmpty && find(key) == kNone);
    if (2 * (size_ + 1) > keys_.size()) rehash(2 * keys_.size());
    place(key, value);
    ++size_;
  }

  void clear() {
    std::fill(keys_.begin(), keys_.end(), kEmpty);
    size_ = 0;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // pack() never sets bit 63

  std::size_t slot(std::uint64_t key) const {
    // Fibonacci hashing: the top bits of the product mix all three axes.
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  void place(std::uint64_t key, std::uint32_t value) {
    std::size_t s = slot(key);
    while (keys_[s] != kEmpty) s = (s + 1) & mask_;
    keys_[s] = key;
    values_[s] = value;
  }
  void rehash(std::size_t capacity) {
    std::vector<std::uint64_t> old_keys(capacity, kEmpty);
    std::vector<std::uint32_t> old_values(capacity, kNone);
    old_keys.swap(keys_);
    old_values.swap(values_);
    mask_ = capacity - 1;
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c >>= 1) --shift_;
    for (std::size_t i = 0; i < old_keys.size(); ++i) {
      if (old_keys[i] != kEmpty) place(old_keys[i], old_values[i]);
    }
  }

  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> values_;
  std::size_t size_ = 0;
  std::size_t mask_ = 0;
  int shift_ = 64;
};

}  // namespace vantage::mapping
