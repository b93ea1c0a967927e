#include "core/mapping/dense_cloud.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace vantage::mapping {

namespace {

constexpr int kBlockBits = 3;  // blocks of 8 × 8 × 8 voxels
constexpr int kBlockEdge = 1 << kBlockBits;
constexpr int kBlockVoxels = kBlockEdge * kBlockEdge * kBlockEdge;
constexpr std::uint32_t kPageBits = 10;  // voxel storage pages of 1024 voxels: no reallocation
constexpr std::uint32_t kPageVoxels = 1u << kPageBits;
constexpr int kQuantBits = 10;  // per axis: 0.1 m / 1024 ≈ 0.1 mm
constexpr float kQuantLevels = 1 << kQuantBits;
constexpr std::size_t kMallocHeader = 16;
constexpr std::uint32_t kMaxSeen = std::numeric_limits<std::uint32_t>::max() - 1;

std::uint64_t packBlockKey(int bx, int by, int bz) {
  constexpr std::int64_t kBias = 1 << 20;
  constexpr std::uint64_t kMask = (1u << 21) - 1;
  return ((static_cast<std::uint64_t>(bx + kBias) & kMask) << 42) |
         ((static_cast<std::uint64_t>(by + kBias) & kMask) << 21) |
         (static_cast<std::uint64_t>(bz + kBias) & kMask);
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

struct DenseCloud::Block {
  CellKey coord;                                   // block coordinates (voxel key >> 3)
  std::array<std::uint32_t, kBlockVoxels> slot{};  // voxel index + 1; 0 = no voxel yet
};

DenseCloud::DenseCloud(const DenseCloudConfig& config)
    : config_(config),
      inv_res_(1.0 / config.resolution_m),
      stride_(static_cast<std::uint32_t>(std::max(1, config.max_points_per_voxel))),
      rng_(config.seed) {
  assert(config.resolution_m > 0.0);
}

DenseCloud::~DenseCloud() = default;
DenseCloud::DenseCloud(DenseCloud&&) noexcept = default;
DenseCloud& DenseCloud::operator=(DenseCloud&&) noexcept = default;

std::uint32_t* DenseCloud::voxelData(std::uint32_t voxel) {
  return pages_[voxel >> kPageBits].get() +
         static_cast<std::size_t>(voxel & (kPageVoxels - 1)) * stride_;
}

const std::uint32_t* DenseCloud::voxelData(std::uint32_t voxel) const {
  return pages_[voxel >> kPageBits].get() +
         static_cast<std::size_t>(voxel & (kPageVoxels - 1)) * stride_;
}

std::uint32_t DenseCloud::newVoxel() {
  const auto v = static_cast<std::uint32_t>(num_voxels_++);
  if ((v >> kPageBits) >= pages_.size()) {
    pages_.push_back(std::make_unique_for_overwrite<std::uint32_t[]>(
        static_cast<std::size_t>(kPageVoxels) * stride_));
  }
  seen_.push_back(0);
  return v;
}

DenseCloud::Block* DenseCloud::block(std::uint64_t block_key, const CellKey& block_coord) {
  auto [it, inserted] =
      block_index_.try_emplace(block_key, static_cast<std::uint32_t>(blocks_.size()));
  if (inserted) {
    blocks_.push_back(std::make_unique<Block>());
    blocks_.back()->coord = block_coord;
  }
  return blocks_[it->second].get();
}

CellKey DenseCloud::keyOf(const Vec3& W_p) const {
  return CellKey(static_cast<int>(std::floor(W_p.x() * inv_res_)),
                 static_cast<int>(std::floor(W_p.y() * inv_res_)),
                 static_cast<int>(std::floor(W_p.z() * inv_res_)));
}

void DenseCloud::insert(const RegisteredScan& scan) {
  const float lo = static_cast<float>(config_.min_range_m);
  const float hi = static_cast<float>(config_.max_range_m);
  InsertCursor cursor;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const float r = scan.range_m[i];
    if (r >= lo && r <= hi) insertPoint(scan.W_points[i], cursor);
  }
}

void DenseCloud::insert(std::span<const Vec3f> W_points) {
  InsertCursor cursor;
  for (const Vec3f& p : W_points) insertPoint(p, cursor);
}

inline void DenseCloud::insertPoint(const Vec3f& p, InsertCursor& cursor) {
  constexpr double kMaxKey = 1 << 23;  // block keys pack 21 bits per axis
  if (!p.allFinite()) return;
  const double fx = std::floor(p.x() * inv_res_), fy = std::floor(p.y() * inv_res_),
               fz = std::floor(p.z() * inv_res_);
  if (std::abs(fx) >= kMaxKey || std::abs(fy) >= kMaxKey || std::abs(fz) >= kMaxKey) return;
  const int kx = static_cast<int>(fx), ky = static_cast<int>(fy), kz = static_cast<int>(fz);
  const int bx = kx >> kBlockBits, by = ky >> kBlockBits, bz = kz >> kBlockBits;
  const std::uint64_t bkey = packBlockKey(bx, by, bz);
  if (bkey != cursor.block_key || cursor.block == nullptr) {
    cursor.block = block(bkey, CellKey(bx, by, bz));
    cursor.block_key = bkey;
  }
  const int lx = kx & (kBlockEdge - 1), ly = ky & (kBlockEdge - 1), lz = kz & (kBlockEdge - 1);
  std::uint32_t& slot = cursor.block->slot[lx + kBlockEdge * (ly + kBlockEdge * lz)];
  if (slot == 0) slot = newVoxel() + 1;
  const std::uint32_t v = slot - 1;
  ++inserted_;
  // The counters are compact: a saturated voxel rejects most returns without its page being
  // touched.
  std::uint32_t& seen = seen_[v];
  const std::uint32_t K = stride_;
  std::uint32_t at = seen;
  if (seen >= K) {
    // Reservoir sampling (Vitter's algorithm R): every return so far is kept with equal
    // probability K / (seen + 1).
    at = static_cast<std::uint32_t>(
        ((splitmix64(rng_) >> 32) * (static_cast<std::uint64_t>(seen) + 1)) >> 32);
  }
  if (seen < kMaxSeen) ++seen;
  if (at >= K) return;
  // Position inside the voxel, 10 bits per axis.
  const auto quant = [&](float c, int k) {
    const float f = (c * static_cast<float>(inv_res_) - static_cast<float>(k)) * kQuantLevels;
    return static_cast<std::uint32_t>(std::clamp(f, 0.0f, kQuantLevels - 1.0f));
  };
  voxelData(v)[at] =
      quant(p.x(), kx) | (quant(p.y(), ky) << kQuantBits) | (quant(p.z(), kz) << (2 * kQuantBits));
}

std::size_t DenseCloud::numStored() const {
  std::size_t n = 0;
  for (std::uint32_t s : seen_) n += std::min(s, stride_);
  return n;
}

std::size_t DenseCloud::memoryBytes() const {
  std::size_t bytes = sizeof(*this);
  bytes += blocks_.capacity() * sizeof(std::unique_ptr<Block>) + kMallocHeader;
  bytes += blocks_.size() * (sizeof(Block) + kMallocHeader);
  bytes += pages_.capacity() * sizeof(std::unique_ptr<std::uint32_t[]>) + kMallocHeader;
  bytes +=
      pages_.size() *
      (static_cast<std::size_t>(kPageVoxels) * stride_ * sizeof(std::uint32_t) + kMallocHeader);
  // libstdc++ unordered_map: a bucket array of pointers and one node per entry (next pointer,
  // key, value), each node its own allocation.
  constexpr std::size_t kNode = sizeof(void*) + sizeof(std::uint64_t) + sizeof(std::uint64_t);
  bytes += block_index_.bucket_count() * sizeof(void*) + kMallocHeader;
  bytes += block_index_.size() * (kNode + kMallocHeader);
  return bytes;
}

std::uint32_t DenseCloud::seen(const CellKey& key) const {
  const int bx = key.x() >> kBlockBits, by = key.y() >> kBlockBits, bz = key.z() >> kBlockBits;
  const auto it = block_index_.find(packBlockKey(bx, by, bz));
  if (it == block_index_.end()) return 0;
  const Block& b = *blocks_[it->second];
  const int lx = key.x() & (kBlockEdge - 1), ly = key.y() & (kBlockEdge - 1),
            lz = key.z() & (kBlockEdge - 1);
  const std::uint32_t slot = b.slot[lx + kBlockEdge * (ly + kBlockEdge * lz)];
  return slot == 0 ? 0 : seen_[slot - 1];
}

namespace {

void decode(const std::uint32_t* q_data, std::uint32_t n, const CellKey& key, double res,
            std::vector<Vec3f>& out) {
  const float r = static_cast<float>(res);
  const float step = r / kQuantLevels;
  const Vec3f corner = (key.cast<double>() * res).cast<float>();
  constexpr std::uint32_t kMask = (1u << kQuantBits) - 1;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t q = q_data[i];
    out.emplace_back(corner.x() + ((q & kMask) + 0.5f) * step,
                     corner.y() + (((q >> kQuantBits) & kMask) + 0.5f) * step,
                     corner.z() + (((q >> (2 * kQuantBits)) & kMask) + 0.5f) * step);
  }
}

}  // namespace

std::vector<Vec3f> DenseCloud::points(const CellKey& key) const {
  std::vector<Vec3f> out;
  const int bx = key.x() >> kBlockBits, by = key.y() >> kBlockBits, bz = key.z() >> kBlockBits;
  const auto it = block_index_.find(packBlockKey(bx, by, bz));
  if (it == block_index_.end()) return out;
  const Block& b = *blocks_[it->second];
  const int lx = key.x() & (kBlockEdge - 1), ly = key.y() & (kBlockEdge - 1),
            lz = key.z() & (kBlockEdge - 1);
  const std::uint32_t slot = b.slot[lx + kBlockEdge * (ly + kBlockEdge * lz)];
  if (slot == 0) return out;
  decode(voxelData(slot - 1), std::min(seen_[slot - 1], stride_), key, config_.resolution_m, out);
  return out;
}

void DenseCloud::forEachVoxel(
    int min_points,
    const std::function<void(const CellKey&, std::uint32_t, std::span<const Vec3f>)>& fn) const {
  std::vector<Vec3f> pts;
  const auto min_seen = static_cast<std::uint32_t>(std::max(1, min_points));
  for (const auto& b : blocks_) {
    for (int z = 0; z < kBlockEdge; ++z) {
      for (int y = 0; y < kBlockEdge; ++y) {
        for (int x = 0; x < kBlockEdge; ++x) {
          const std::uint32_t slot = b->slot[x + kBlockEdge * (y + kBlockEdge * z)];
          if (slot == 0) continue;
          const std::uint32_t seen = seen_[slot - 1];
          if (seen < min_seen) continue;
          const CellKey key(b->coord.x() * kBlockEdge + x, b->coord.y() * kBlockEdge + y,
                            b->coord.z() * kBlockEdge + z);
          pts.clear();
          decode(voxelData(slot - 1), std::min(seen, stride_), key, config_.resolution_m, pts);
          fn(key, seen, pts);
        }
      }
    }
  }
}

bool projectOntoPlane(std::span<Vec3f> points, double planarity) {
  constexpr std::size_t kMinPoints = 8;
  if (planarity <= 0.0 || points.size() < kMinPoints) return false;
  Vec3 mean = Vec3::Zero();
  for (const Vec3f& p : points) mean += p.cast<double>();
  mean /= static_cast<double>(points.size());
  Mat3 cov = Mat3::Zero();
  for (const Vec3f& p : points) {
    const Vec3 d = p.cast<double>() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);  // eigenvalues ascending
  const Vec3 lambda = eig.eigenvalues();
  if (!(lambda(1) > 0.0) || lambda(0) > planarity * lambda(1)) return false;
  const Vec3 n = eig.eigenvectors().col(0);
  for (Vec3f& p : points) {
    const Vec3 q = p.cast<double>();
    p = (q - n * n.dot(q - mean)).cast<float>();
  }
  return true;
}

std::vector<Vec3f> DenseCloud::extract(const DenseExtractOptions& options,
                                       const std::function<bool(const CellKey&)>& keep) const {
  std::vector<Vec3f> out;
  const int min_points = options.min_points_per_voxel >= 0 ? options.min_points_per_voxel
                                                           : config_.min_points_per_voxel;
  const std::size_t cap = options.max_points_per_voxel > 0
                              ? static_cast<std::size_t>(options.max_points_per_voxel)
                              : std::numeric_limits<std::size_t>::max();
  const double planarity = options.planarity >= 0.0 ? options.planarity : config_.planarity;
  std::vector<Vec3f> scratch;
  forEachVoxel(min_points, [&](const CellKey& key, std::uint32_t, std::span<const Vec3f> kept) {
    if (keep && !keep(key)) return;
    std::span<const Vec3f> pts = kept;
    if (planarity > 0.0) {
      scratch.assign(kept.begin(), kept.end());
      projectOntoPlane(scratch, planarity);
      pts = scratch;
    }
    if (pts.size() <= cap) {
      out.insert(out.end(), pts.begin(), pts.end());
      return;
    }
    // Slots are filled in arrival order before the reservoir starts replacing: an even stride
    // through them spans all the scans that reached the voxel.
    for (std::size_t i = 0; i < cap; ++i) out.push_back(pts[i * pts.size() / cap]);
  });
  return out;
}

}  // namespace vantage::mapping
