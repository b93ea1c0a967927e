// Occupancy map: hashed dense blocks, a per-scan marking window, a shared change journal.
// How a scan is integrated (insertScan):
//   1. each ray is checked and, if longer than max_range_m, cut to it (OctoMap's arithmetic);
//   2. the rays are walked (Amanatides–Woo) through a dense byte grid covering their bounding
//      box: 1 = crossed, then 2 = end point (so a hit wins); this is the per-scan deduplication
//      and costs one store per cell crossed, with no hashing in the inner loop;
//   3. the marked blocks of that grid are collected as bit sets per map block, then applied
//      once each: one log-odds update per marked cell, state changes go to the journal.
// A scan wider than the window budget is walked in several windows; step 3 merges their marks,
// so the result is the same.
#include "core/mapping/occupancy_map.h"

#include <octomap/OcTree.h>

#include <atomic>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/mapping/occupancy_journal.h"
#include "core/mapping/voxel_block_table.h"

#if defined(__x86_64__) && defined(__GNUC__)
#define VANTAGE_OCCUPANCY_AVX2 1
#include <immintrin.h>
#else
#define VANTAGE_OCCUPANCY_AVX2 0
#endif

namespace vantage::mapping {
namespace {

constexpr int kShift = OccupancyMap::kBlockShift;
constexpr int kSize = OccupancyMap::kBlockSize;
constexpr int kCells = OccupancyMap::kBlockCells;
constexpr int kMask = kSize - 1;
constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
// Cell coordinates a ray may use: packable blocks, with headroom for index arithmetic.
constexpr double kMaxCellCoord = static_cast<double>(VoxelBlockTable::kAxisBias) * kSize - 2.0;

// The same conversion as octomap::logodds, so that thresholds compare bit for bit.
float logOddsOf(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

int localIndex(int x, int y, int z) {
  return (x & kMask) | ((y & kMask) << kShift) | ((z & kMask) << (2 * kShift));
}

struct Block {
  Block() { std::fill(std::begin(lo), std::end(lo), kUnknown); }
  Block(const Block& o) : refs(1) { std::copy(std::begin(o.lo), std::end(o.lo), std::begin(lo)); }
  Block& operator=(const Block&) = delete;

  std::atomic<std::uint32_t> refs{1};  // owners (maps, copies, snapshots); see BlockRef
  float lo[kCells];                    // log-odds, NaN = unknown; index = localIndex()
};

// Shared ownership of a block, intrusive so that the copy-on-write test can be an acquire load:
// when a snapshot on another thread drops the last other reference (a release in fetch_sub),
// the writer that then sees a count of 1 is ordered after all of that snapshot's reads.
// (shared_ptr::use_count() is a relaxed load, and a fence after it is not understood by TSan.)
class BlockRef {
 public:
  BlockRef() = default;
  explicit BlockRef(Block* b) : b_(b) {}
  BlockRef(const BlockRef& o) : b_(o.b_) {
    if (b_) b_->refs.fetch_add(1, std::memory_order_relaxed);
  }
  BlockRef(BlockRef&& o) noexcept : b_(std::exchange(o.b_, nullptr)) {}
  BlockRef& operator=(BlockRef o) noexcept {
    std::swap(b_, o.b_);
    return *this;
  }
  ~BlockRef() {
    if (b_ && b_->refs.fetch_sub(1, std::memory_order_acq_rel) == 1) delete b_;
  }
  bool unique() const { return b_->refs.load(std::memory_order_acquire) == 1; }
  Block* get() const { return b_; }
  Block& operator*() const { return *b_; }
  Block* operator->() const { return b_; }

 private:
  Block* b_ = nullptr;
};

// A block's marks from the current scan, merged over windows.
struct PendingBlock {
  std::uint64_t key;
  std::uint64_t miss[kCells / 64];
  std::uint64_t hit[kCells / 64];
};

struct PreparedRay {
  float o[3];
  float e[3];
  bool hit;
};

// Amanatides–Woo walk of one prepared ray, initialised as octomap's computeRayKeys (float
// direction, double t) so that both visit the same cells, then stepped in fixed point
// (metres × 2^40, exact integer sums): branch-free with short dependency chains, where a
// double-precision walk spends most of its time on mispredicted axis choices. Fixed point
// rounds differently from OctoMap's doubles only when two crossings are within ~1e-10 m.
//
// The walk takes exactly as many steps as the end cell is away (Σ|Δkey|), so it always ends
// next to or in the end cell: when rounding at a corner makes one axis step once too often,
// another steps once too few (OctoMap then stops by distance instead). So an axis never moves
// more than one cell beyond the ray's box, and the window has a one-cell margin for it.
struct RayWalk {
  static constexpr double kScale = 1099511627776.0;              // 2^40 per metre
  static constexpr std::uint64_t kCap = std::uint64_t{1} << 56;  // beyond any windowed ray
  static constexpr std::uint64_t kNever = std::uint64_t{1} << 62;

  int ko[3], ke[3], step[3];
  std::uint64_t t[3], dt[3];
  int steps = 0;  // free cells = steps (the origin cell and every cell before the end cell)

  static int keyOf(float c, double inv_res) {
    // floor() without a libm call (baseline x86-64 has no roundsd); exact for ray coordinates,
    // which prepareRays() keeps far inside int range.
    const double v = inv_res * static_cast<double>(c);
    const int i = static_cast<int>(v);
    return i - (v < i ? 1 : 0);
  }
  static std::uint64_t fixed(double v) {
    return v <= 0.0 ? 0 : (v >= kCap / kScale ? kCap : static_cast<std::uint64_t>(v * kScale));
  }
  // False when the ray starts and ends in one cell (no free cell).
  bool init(const PreparedRay& r, double res, double inv_res) {
    for (int a = 0; a < 3; ++a) ko[a] = keyOf(r.o[a], inv_res), ke[a] = keyOf(r.e[a], inv_res);
    if (ko[0] == ke[0] && ko[1] == ke[1] && ko[2] == ke[2]) return false;
    float dir[3] = {r.e[0] - r.o[0], r.e[1] - r.o[1], r.e[2] - r.o[2]};
    const float length = static_cast<float>(
        std::sqrt(static_cast<double>(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2])));
    const double half = res * 0.5;
    for (int a = 0; a < 3; ++a) {
      dir[a] /= length;
      const int remaining = std::abs(ke[a] - ko[a]);
      step[a] = ke[a] > ko[a] ? 1 : -1;
      if (remaining == 0 || dir[a] == 0.0f) {
        t[a] = kNever;
        dt[a] = 0;
        continue;
      }
      double border = (static_cast<double>(ko[a]) + 0.5) * res;
      border += static_cast<float>(step[a] * half);
      t[a] = fixed((border - static_cast<double>(r.o[a])) / static_cast<double>(dir[a]));
      dt[a] = fixed(res / std::fabs(static_cast<double>(dir[a])));
      steps += remaining;
    }
    return true;
  }
  // All-ones masks of the axis to step along next, with OctoMap's tie-breaking:
  // t0 < t1 ? (t0 < t2 ? x : z) : (t1 < t2 ? y : z). Values are < 2^63, so the sign of a
  // difference is the comparison.
  static void choose(std::uint64_t t0, std::uint64_t t1, std::uint64_t t2, std::uint64_t& mx,
                     std::uint64_t& my, std::uint64_t& mz) {
    const std::uint64_t lt01 = static_cast<std::uint64_t>(static_cast<std::int64_t>(t0 - t1) >> 63);
    const std::uint64_t lt02 = static_cast<std::uint64_t>(static_cast<std::int64_t>(t0 - t2) >> 63);
    const std::uint64_t lt12 = static_cast<std::uint64_t>(static_cast<std::int64_t>(t1 - t2) >> 63);
    mx = lt01 & lt02;
    my = ~lt01 & lt12;
    mz = ~(mx | my);
  }
  // Steps once; returns the axis (for callers that track keys rather than indices).
  int advance() {
    std::uint64_t mx, my, mz;
    choose(t[0], t[1], t[2], mx, my, mz);
    t[0] += dt[0] & mx;
    t[1] += dt[1] & my;
    t[2] += dt[2] & mz;
    return mx ? 0 : (my ? 1 : 2);
  }
};

// One ray being walked through a window: its fixed-point state and its cell's window index.
struct WindowLane {
  std::uint64_t t0, t1, t2, d0, d1, d2;
  std::uint64_t s0, s1, s2;  // index change per step along each axis (two's complement)
  std::uint64_t i;
  int steps;

  void start(const RayWalk& rw, std::int64_t idx, const std::int64_t* strides) {
    t0 = rw.t[0], t1 = rw.t[1], t2 = rw.t[2];
    d0 = rw.dt[0], d1 = rw.dt[1], d2 = rw.dt[2];
    s0 = static_cast<std::uint64_t>(rw.step[0] * strides[0]);
    s1 = static_cast<std::uint64_t>(rw.step[1] * strides[1]);
    s2 = static_cast<std::uint64_t>(rw.step[2] * strides[2]);
    i = static_cast<std::uint64_t>(idx);
    steps = rw.steps;
  }
};

// Marks the next n free cells of a lane (n ≤ its steps).
inline void walkLane(WindowLane& l, int n, std::uint8_t* w) {
  std::uint64_t t0 = l.t0, t1 = l.t1, t2 = l.t2, i = l.i;
  for (; n > 0; --n) {
    w[i] = 1;
    std::uint64_t mx, my, mz;
    RayWalk::choose(t0, t1, t2, mx, my, mz);
    t0 += l.d0 & mx;
    t1 += l.d1 & my;
    t2 += l.d2 & mz;
    i += (l.s0 & mx) | (l.s1 & my) | (l.s2 & mz);
  }
  l.t0 = t0, l.t1 = t1, l.t2 = t2, l.i = i;
}

// Walks every lane `feed(lane)` provides (it returns false when it has no more), one at a time.
template <class Feed>
void walkFeedScalar(Feed& feed, std::uint8_t* w) {
  WindowLane lane;
  while (feed(lane)) walkLane(lane, lane.steps, w);
}

#if VANTAGE_OCCUPANCY_AVX2
// The same walk, four rays at a time in AVX2 registers: the integer steps of walkLane() on
// 4 × 64-bit lanes, so the marked cells are identical. A step is a short chain of one-cycle
// vector operations plus four byte stores, where the scalar walk is bound by its chain.
template <class Feed>
__attribute__((target("avx2"))) void walkFeedAvx2(Feed& feed, std::uint8_t* w) {
  alignas(32) std::uint64_t t0[4], t1[4], t2[4], d0[4], d1[4], d2[4], s0[4], s1[4], s2[4], ix[4];
  int steps[4];
  bool active[4];
  auto load = [&](int l) {
    WindowLane lane;
    if (!feed(lane)) return false;
    t0[l] = lane.t0, t1[l] = lane.t1, t2[l] = lane.t2;
    d0[l] = lane.d0, d1[l] = lane.d1, d2[l] = lane.d2;
    s0[l] = lane.s0, s1[l] = lane.s1, s2[l] = lane.s2;
    ix[l] = lane.i;
    steps[l] = lane.steps;
    return true;
  };
#define VANTAGE_LD(p) _mm256_load_si256(reinterpret_cast<const __m256i*>(p))
#define VANTAGE_ST(p, v) _mm256_store_si256(reinterpret_cast<__m256i*>(p), v)
  int n_active = 0;
  for (int l = 0; l < 4; ++l) n_active += (active[l] = load(l)) ? 1 : 0;
  const __m256i ones = _mm256_set1_epi64x(-1);
  while (n_active == 4) {
    const int n = std::min(std::min(steps[0], steps[1]), std::min(steps[2], steps[3]));
    __m256i T0 = VANTAGE_LD(t0), T1 = VANTAGE_LD(t1), T2 = VANTAGE_LD(t2), I = VANTAGE_LD(ix);
    const __m256i D0 = VANTAGE_LD(d0), D1 = VANTAGE_LD(d1), D2 = VANTAGE_LD(d2);
    const __m256i S0 = VANTAGE_LD(s0), S1 = VANTAGE_LD(s1), S2 = VANTAGE_LD(s2);
    for (int k = 0; k < n; ++k) {
      VANTAGE_ST(ix, I);
      w[ix[0]] = 1;
      w[ix[1]] = 1;
      w[ix[2]] = 1;
      w[ix[3]] = 1;
      const __m256i lt01 = _mm256_cmpgt_epi64(T1, T0);
      const __m256i lt02 = _mm256_cmpgt_epi64(T2, T0);
      const __m256i lt12 = _mm256_cmpgt_epi64(T2, T1);
      const __m256i mx = _mm256_and_si256(lt01, lt02);
      const __m256i my = _mm256_andnot_si256(lt01, lt12);
      const __m256i mz = _mm256_andnot_si256(_mm256_or_si256(mx, my), ones);
      T0 = _mm256_add_epi64(T0, _mm256_and_si256(D0, mx));
      T1 = _mm256_add_epi64(T1, _mm256_and_si256(D1, my));
      T2 = _mm256_add_epi64(T2, _mm256_and_si256(D2, mz));
      I = _mm256_add_epi64(
          I, _mm256_or_si256(_mm256_or_si256(_mm256_and_si256(S0, mx), _mm256_and_si256(S1, my)),
                             _mm256_and_si256(S2, mz)));
    }
    VANTAGE_ST(t0, T0);
    VANTAGE_ST(t1, T1);
    VANTAGE_ST(t2, T2);
    VANTAGE_ST(ix, I);
    for (int l = 0; l < 4; ++l) {
      steps[l] -= n;
      if (steps[l] == 0 && !(active[l] = load(l))) --n_active;
    }
  }
  // The feed is empty: finish the lanes still walking one by one.
  for (int l = 0; l < 4; ++l) {
    if (!active[l]) continue;
    WindowLane lane{t0[l], t1[l], t2[l], d0[l], d1[l], d2[l], s0[l], s1[l], s2[l], ix[l], steps[l]};
    walkLane(lane, lane.steps, w);
  }
#undef VANTAGE_LD
#undef VANTAGE_ST
}

bool cpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#endif

struct ScanScratch {
  std::vector<std::uint8_t> window;  // all zero between scans
  std::vector<PreparedRay> rays;
  VoxelBlockTable pending_table;
  std::vector<PendingBlock> pending;
  // discretize: the cells a kept ray of this scan ends in (hits, rays cut at max range) →
  // index of that ray in `rays`, and each kept ray's rank
  VoxelBlockTable hit_ends, cut_ends;
  std::vector<std::uint32_t> ranks;
};

}  // namespace

struct OccupancyMap::Impl {
  OccupancyConfig config;
  double res = 0.1;
  double inv_res = 10.0;
  float hit_lo = 0, miss_lo = 0, clamp_min_lo = 0, clamp_max_lo = 0, threshold_lo = 0;

  VoxelBlockTable table;  // packed block key → index into keys/blocks
  std::vector<Eigen::Vector3i> block_keys;
  std::vector<BlockRef> blocks;  // shared copy-on-write with copies/snapshots

  std::uint64_t version = 0;
  std::size_t num_free = 0;
  std::size_t num_occupied = 0;
  Eigen::Vector3i known_min = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i known_max = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  OccupancyJournal journal;
  ScanStats stats;

  std::unique_ptr<ScanScratch> scratch;  // insertScan's working memory, never copied

  explicit Impl(const OccupancyConfig& c) : config(c) {
    const std::string err = c.validate();
    if (!err.empty()) throw std::invalid_argument("OccupancyConfig: " + err);
    if (!(c.resolution_m > 0.0) || !(c.prob_hit > 0.5 && c.prob_hit < 1.0) ||
        !(c.prob_miss > 0.0 && c.prob_miss < 0.5) || !(c.clamp_min > 0.0) || !(c.clamp_max < 1.0) ||
        !(c.occupied_threshold > 0.0 && c.occupied_threshold < 1.0) || c.journal_capacity < 1 ||
        c.scan_window_cells < static_cast<std::size_t>(kCells)) {
      throw std::invalid_argument(
          "OccupancyConfig: resolution_m must be > 0, prob_hit in (0.5, 1), prob_miss in (0, "
          "0.5), clamps in (0, 1), occupied_threshold in (0, 1), journal_capacity ≥ 1, "
          "scan_window_cells ≥ 512");
    }
    res = c.resolution_m;
    inv_res = 1.0 / res;
    hit_lo = logOddsOf(c.prob_hit);
    miss_lo = logOddsOf(c.prob_miss);
    clamp_min_lo = logOddsOf(c.clamp_min);
    clamp_max_lo = logOddsOf(c.clamp_max);
    threshold_lo = logOddsOf(c.occupied_threshold);
    journal = OccupancyJournal(c.journal_capacity);
  }

  Impl(const Impl& o)
      : config(o.config),
        res(o.res),
        inv_res(o.inv_res),
        hit_lo(o.hit_lo),
        miss_lo(o.miss_lo),
        clamp_min_lo(o.clamp_min_lo),
        clamp_max_lo(o.clamp_max_lo),
        threshold_lo(o.threshold_lo),
        table(o.table),
        block_keys(o.block_keys),
        blocks(o.blocks),
        version(o.version),
        num_free(o.num_free),
        num_occupied(o.num_occupied),
        known_min(o.known_min),
        known_max(o.known_max),
        journal(o.journal),
        stats(o.stats) {}

  Occupancy classify(float lo) const {
    // NaN (unknown) compares false both ways; so does exactly the threshold (the contract).
    return static_cast<Occupancy>(2 * (lo > threshold_lo) + (lo < threshold_lo));
  }

  const Block* findBlock(int bx, int by, int bz) const {
    if (!VoxelBlockTable::packable(bx, by, bz)) return nullptr;
    const std::uint32_t i = table.find(VoxelBlockTable::pack(bx, by, bz));
    return i == VoxelBlockTable::kNone ? nullptr : blocks[i].get();
  }
  float cellLogOdds(const CellKey& k) const {
    const Block* b = findBlock(k.x() >> kShift, k.y() >> kShift, k.z() >> kShift);
    return b ? b->lo[localIndex(k.x(), k.y(), k.z())] : kUnknown;
  }

  // A block this map may write: created if absent, copied if shared.
  Block& writableBlock(std::uint64_t packed) {
    std::uint32_t i = table.find(packed);
    if (i == VoxelBlockTable::kNone) {
      i = static_cast<std::uint32_t>(blocks.size());
      int bx, by, bz;
      VoxelBlockTable::unpack(packed, bx, by, bz);
      table.insert(packed, i);
      block_keys.emplace_back(bx, by, bz);
      blocks.emplace_back(new Block());
      return *blocks.back();
    }
    BlockRef& b = blocks[i];
    if (!b.unique()) b = BlockRef(new Block(*b));
    return *b;
  }

  void insertScan(std::span<const Vec3f> origins, std::span<const Vec3f> points);
  void prepareRays(std::span<const Vec3f> origins, std::span<const Vec3f> points);
  // Rays [begin, end) lie in the box W_lo–W_hi (metres).
  void markWindow(std::size_t begin, std::size_t end, const float* W_lo, const float* W_hi);
  void markRayDirect(const PreparedRay& r);
  PendingBlock& pendingBlock(std::uint64_t key);
  void applyPending();
};

// ---------------------------------------------------------------------------------------------
// Scan insertion

void OccupancyMap::Impl::prepareRays(std::span<const Vec3f> origins,
                                     std::span<const Vec3f> points) {
  std::vector<PreparedRay>& rays = scratch->rays;
  rays.clear();
  rays.reserve(points.size());
  const double max_range = config.max_range_m;
  const double min_range = config.min_range_m;
  const float max_range_f = static_cast<float>(max_range);
  const double limit = kMaxCellCoord * res;
  const bool discretize = config.discretize;
  if (discretize) {
    scratch->hit_ends.clear();
    scratch->cut_ends.clear();
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3f& o = origins[i];
    const Vec3f& p = points[i];
    if (!o.allFinite() || !p.allFinite()) continue;
    const float dx = p.x() - o.x(), dy = p.y() - o.y(), dz = p.z() - o.z();
    // octomath::Vector3::norm(): float sum of squares, double square root.
    const double len = std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
    if (len < min_range) continue;
    PreparedRay r;
    r.o[0] = o.x(), r.o[1] = o.y(), r.o[2] = o.z();
    if (len <= max_range) {
      r.e[0] = p.x(), r.e[1] = p.y(), r.e[2] = p.z();
      r.hit = true;
    } else {
      // OctoMap: origin + (p - origin).normalized() * (float) maxrange, in float.
      const float l = static_cast<float>(len);
      r.e[0] = o.x() + (dx / l) * max_range_f;
      r.e[1] = o.y() + (dy / l) * max_range_f;
      r.e[2] = o.z() + (dz / l) * max_range_f;
      r.hit = false;
      ++stats.truncated;
    }
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      inside = inside && std::abs(r.o[a]) < limit && std::abs(r.e[a]) < limit;
    }
    if (!inside) continue;
    if (discretize) {
      // One ray per end cell, hits and rays cut at max_range_m apart (a cut ray marks no end),
      // so the kept hits are exactly the scan's. Which ray a cell keeps is drawn afresh each
      // scan (the least hash of map version and ray index): a robot standing still still
      // clears, over a few scans, what all of its rays cross. Cells beyond the packable ±2^20
      // (±100 km at 0.1 m) are never merged.
      const int kx = RayWalk::keyOf(r.e[0], inv_res), ky = RayWalk::keyOf(r.e[1], inv_res),
                kz = RayWalk::keyOf(r.e[2], inv_res);
      if (VoxelBlockTable::packable(kx, ky, kz)) {
        const std::uint64_t key = VoxelBlockTable::pack(kx, ky, kz);
        VoxelBlockTable& claimed = r.hit ? scratch->hit_ends : scratch->cut_ends;
        const std::uint32_t rank = discretizeRank(version, i);
        const std::uint32_t at = claimed.find(key);
        if (at != VoxelBlockTable::kNone) {
          ++stats.merged;
          if (rank < scratch->ranks[at]) {
            rays[at] = r;
            scratch->ranks[at] = rank;
          }
          continue;
        }
        claimed.insert(key, static_cast<std::uint32_t>(rays.size()));
        scratch->ranks.resize(rays.size() + 1);
        scratch->ranks[rays.size()] = rank;
      }
    }
    rays.push_back(r);
  }
}

// Walks rays [begin, end) through a window covering their bounding box, then moves the window's
// marks into the pending blocks and leaves the window zeroed.
void OccupancyMap::Impl::markWindow(std::size_t begin, std::size_t end, const float* W_lo,
                                    const float* W_hi) {
  ++stats.windows;
  const std::vector<PreparedRay>& rays = scratch->rays;
  auto keyOf = [&](float c) { return RayWalk::keyOf(c, inv_res); };
  // Keys are monotonic in the coordinate: the box's keys bound every ray's keys.
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) lo[a] = keyOf(W_lo[a]), hi[a] = keyOf(W_hi[a]);
  // Block-aligned window with a one-cell margin (see RayWalk): every block row (8 cells along
  // x) is 8 consecutive bytes.
  int w0[3];
  std::int64_t n[3];
  for (int a = 0; a < 3; ++a) {
    w0[a] = (lo[a] - 1) & ~kMask;
    n[a] = ((static_cast<std::int64_t>(hi[a]) + 1 - w0[a]) | kMask) + 1;
  }
  const std::int64_t sx = 1, sy = n[0], sz = n[0] * n[1];
  const std::size_t cells = static_cast<std::size_t>(n[0] * n[1] * n[2]);
  std::vector<std::uint8_t>& window = scratch->window;
  if (window.size() < cells) window.assign(cells, 0);
  std::uint8_t* w = window.data();
  auto indexOf = [&](int x, int y, int z) {
    return (x - w0[0]) * sx + (y - w0[1]) * sy + (z - w0[2]) * sz;
  };

  const std::int64_t strides[3] = {sx, sy, sz};
  std::size_t next = begin;
  // Loads the next ray with at least one free cell into a lane; false when none is left.
  auto refill = [&](WindowLane& lane) {
    while (next < end) {
      RayWalk rw;
      if (!rw.init(rays[next++], res, inv_res)) continue;
      stats.cells_walked += static_cast<std::size_t>(rw.steps);
      lane.start(rw, indexOf(rw.ko[0], rw.ko[1], rw.ko[2]), strides);
      return true;
    }
    return false;
  };
#if VANTAGE_OCCUPANCY_AVX2
  if (config.use_simd && cpuHasAvx2()) {
    walkFeedAvx2(refill, w);
  } else {
    walkFeedScalar(refill, w);
  }
#else
  walkFeedScalar(refill, w);
#endif
  for (std::size_t i = begin; i < end; ++i) {
    const PreparedRay& r = rays[i];
    if (r.hit) w[indexOf(keyOf(r.e[0]), keyOf(r.e[1]), keyOf(r.e[2]))] = 2;
  }

  // Collect the marks block by block.
  for (std::int64_t bz = 0; bz < n[2]; bz += kSize) {
    for (std::int64_t by = 0; by < n[1]; by += kSize) {
      for (std::int64_t bx = 0; bx < n[0]; bx += kSize) {
        std::uint8_t* base = w + bx * sx + by * sy + bz * sz;
        std::uint64_t any = 0;
        std::uint64_t rows[kSize * kSize];
        for (int z = 0; z < kSize; ++z) {
          for (int y = 0; y < kSize; ++y) {
            std::uint64_t row;
            std::memcpy(&row, base + y * sy + z * sz, sizeof(row));
            rows[y + kSize * z] = row;
            any |= row;
          }
        }
        if (any == 0) continue;
        const std::uint64_t key = VoxelBlockTable::pack(static_cast<int>((w0[0] + bx) >> kShift),
                                                        static_cast<int>((w0[1] + by) >> kShift),
                                                        static_cast<int>((w0[2] + bz) >> kShift));
        PendingBlock& pb = pendingBlock(key);
        for (int row = 0; row < kSize * kSize; ++row) {
          const std::uint64_t v = rows[row];
          if (v == 0) continue;
          for (int x = 0; x < kSize; ++x) {
            const unsigned mark = (v >> (8 * x)) & 0xFF;
            if (mark == 0) continue;
            const int c = row * kSize + x;  // == localIndex(x, y, z)
            const std::uint64_t bit = std::uint64_t{1} << (c & 63);
            if (mark == 2) {
              pb.hit[c >> 6] |= bit;
            } else {
              pb.miss[c >> 6] |= bit;
            }
          }
          std::memset(base + (row % kSize) * sy + (row / kSize) * sz, 0, kSize);
        }
      }
    }
  }
}

PendingBlock& OccupancyMap::Impl::pendingBlock(std::uint64_t key) {
  std::uint32_t pi = scratch->pending_table.find(key);
  if (pi == VoxelBlockTable::kNone) {
    pi = static_cast<std::uint32_t>(scratch->pending.size());
    scratch->pending_table.insert(key, pi);
    scratch->pending.push_back(PendingBlock{key, {}, {}});
  }
  return scratch->pending[pi];
}

// The same walk as markWindow() for a ray too long for any window: cell keys instead of window
// indices, marks straight into the pending blocks. Slow, and only for absurd rays (e.g. 200 m
// at 2 cm).
void OccupancyMap::Impl::markRayDirect(const PreparedRay& r) {
  auto mark = [&](const int* k, bool hit) {
    PendingBlock& pb =
        pendingBlock(VoxelBlockTable::pack(k[0] >> kShift, k[1] >> kShift, k[2] >> kShift));
    const int c = localIndex(k[0], k[1], k[2]);
    (hit ? pb.hit : pb.miss)[c >> 6] |= std::uint64_t{1} << (c & 63);
  };
  RayWalk rw;
  if (rw.init(r, res, inv_res)) {
    int k[3] = {rw.ko[0], rw.ko[1], rw.ko[2]};
    stats.cells_walked += static_cast<std::size_t>(rw.steps);
    for (int steps = rw.steps; steps > 0; --steps) {
      mark(k, false);
      const int dim = rw.advance();
      k[dim] += rw.step[dim];
    }
  }
  if (r.hit) mark(rw.ke, true);
}

void OccupancyMap::Impl::applyPending() {
  for (const PendingBlock& pb : scratch->pending) {
    Block& block = writableBlock(pb.key);
    int bx, by, bz;
    VoxelBlockTable::unpack(pb.key, bx, by, bz);
    bool group_open = false;
    for (int wi = 0; wi < kCells / 64; ++wi) {
      for (int kind = 0; kind < 2; ++kind) {
        const bool is_hit = kind == 0;
        std::uint64_t bits = is_hit ? pb.hit[wi] : (pb.miss[wi] & ~pb.hit[wi]);
        const float update = is_hit ? hit_lo : miss_lo;
        while (bits != 0) {
          ++stats.cells_updated;
          const int c = wi * 64 + std::countr_zero(bits);
          bits &= bits - 1;
          float& cell = block.lo[c];
          const float old = cell;
          // OctoMap: a new node starts at log-odds 0; updateNodeLogOdds adds, then clamps.
          float v = std::isnan(old) ? 0.0f : old;
          v += update;
          if (v < clamp_min_lo) {
            v = clamp_min_lo;
          } else if (v > clamp_max_lo) {
            v = clamp_max_lo;
          }
          cell = v;
          const Occupancy before = classify(old);
          const Occupancy after = classify(v);
          if (before == after) continue;
          if (before == Occupancy::Free) --num_free;
          if (before == Occupancy::Occupied) --num_occupied;
          if (after == Occupancy::Free) ++num_free;
          if (after == Occupancy::Occupied) ++num_occupied;
          if (before == Occupancy::Unknown) {
            const CellKey key((bx << kShift) | (c & kMask),
                              (by << kShift) | ((c >> kShift) & kMask),
                              (bz << kShift) | (c >> (2 * kShift)));
            known_min = known_min.cwiseMin(key);
            known_max = known_max.cwiseMax(key);
          }
          if (!group_open) {
            journal.beginGroup(pb.key, version);
            group_open = true;
          }
          journal.add(OccupancyJournal::encode(c, static_cast<unsigned>(before),
                                               static_cast<unsigned>(after)));
          ++stats.changes;
        }
      }
    }
  }
  scratch->pending.clear();
  scratch->pending_table.clear();
  journal.trim();
}

void OccupancyMap::Impl::insertScan(std::span<const Vec3f> origins, std::span<const Vec3f> points) {
  if (origins.size() != points.size()) {
    throw std::invalid_argument("OccupancyMap::insertScan: " + std::to_string(origins.size()) +
                                " origins for " + std::to_string(points.size()) + " points");
  }
  ++version;
  stats = ScanStats{};
  stats.rays = points.size();
  if (!scratch) scratch = std::make_unique<ScanScratch>();
  prepareRays(origins, points);
  stats.skipped = points.size() - scratch->rays.size() - stats.merged;

  // Split into windows within the cell budget; consecutive rays are close (one sweep), so a
  // normal scan is one window. Windowed rays are [begin, i), except those walked directly.
  const double budget = static_cast<double>(config.scan_window_cells);
  auto windowCells = [&](const float* a, const float* b) {
    double cells = 1.0;
    for (int k = 0; k < 3; ++k) cells *= (b[k] - a[k]) * inv_res + 5.0 + 2 * kSize;
    return cells;
  };
  // No ray is longer than max_range_m: if such a ray fits, the per-ray check can be skipped.
  const double longest = config.max_range_m * 1.001;
  const float longest_box[3] = {static_cast<float>(longest), static_cast<float>(longest),
                                static_cast<float>(longest)};
  const float zero[3] = {0, 0, 0};
  const bool every_ray_fits = windowCells(zero, longest_box) <= budget;
  std::vector<PreparedRay>& list = scratch->rays;
  std::size_t begin = 0;
  std::size_t kept = 0;  // rays of the current window, compacted to [begin, begin + kept)
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (std::size_t i = 0; i < list.size(); ++i) {
    const PreparedRay r = list[i];
    float rlo[3], rhi[3];
    for (int a = 0; a < 3; ++a)
      rlo[a] = std::min(r.o[a], r.e[a]), rhi[a] = std::max(r.o[a], r.e[a]);
    if (!every_ray_fits && windowCells(rlo, rhi) > budget) {
      markRayDirect(r);
      ++stats.direct_rays;
      continue;
    }
    float nlo[3], nhi[3];
    for (int a = 0; a < 3; ++a) {
      nlo[a] = kept == 0 ? rlo[a] : std::min(lo[a], rlo[a]);
      nhi[a] = kept == 0 ? rhi[a] : std::max(hi[a], rhi[a]);
    }
    if (kept > 0 && windowCells(nlo, nhi) > budget) {
      markWindow(begin, begin + kept, lo, hi);
      begin += kept;
      kept = 0;
      std::copy_n(rlo, 3, nlo);
      std::copy_n(rhi, 3, nhi);
    }
    list[begin + kept++] = r;
    std::copy_n(nlo, 3, lo);
    std::copy_n(nhi, 3, hi);
  }
  if (kept > 0) markWindow(begin, begin + kept, lo, hi);
  applyPending();
}

// ---------------------------------------------------------------------------------------------
// OccupancyMap

std::uint32_t discretizeRank(std::uint64_t scan_version, std::size_t ray) {
  std::uint64_t x = (scan_version << 32) ^ ray;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;  // splitmix64's finaliser
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return static_cast<std::uint32_t>((x ^ (x >> 31)) >> 32);
}

OccupancyMap::OccupancyMap(const OccupancyConfig& config) : impl_(std::make_shared<Impl>(config)) {}
OccupancyMap::OccupancyMap(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
OccupancyMap::~OccupancyMap() = default;

OccupancyMap::OccupancyMap(const OccupancyMap& other)
    : impl_(std::make_shared<Impl>(*other.impl_)) {
  impl_->journal.detachTail();
}

OccupancyMap& OccupancyMap::operator=(const OccupancyMap& other) {
  if (this != &other) {
    auto impl = std::make_shared<Impl>(*other.impl_);
    impl->journal.detachTail();
    impl_ = std::move(impl);
  }
  return *this;
}

const OccupancyConfig& OccupancyMap::config() const { return impl_->config; }
double OccupancyMap::resolution() const { return impl_->res; }

void OccupancyMap::insertScan(std::span<const Vec3f> W_origins, std::span<const Vec3f> W_points) {
  impl_->insertScan(W_origins, W_points);
}
const ScanStats& OccupancyMap::lastScanStats() const { return impl_->stats; }

Occupancy OccupancyMap::state(const CellKey& key) const {
  return impl_->classify(impl_->cellLogOdds(key));
}

float OccupancyMap::logOdds(const CellKey& key) const {
  const float lo = impl_->cellLogOdds(key);
  return std::isnan(lo) ? 0.0f : lo;
}

CellKey OccupancyMap::keyOf(const Vec3& W_p) const {
  const double f = impl_->inv_res;
  auto k = [f](double c) {
    const double v = std::floor(f * c);
    return static_cast<int>(std::clamp(v, -kMaxCellCoord, kMaxCellCoord));
  };
  return CellKey(k(W_p.x()), k(W_p.y()), k(W_p.z()));
}

Vec3 OccupancyMap::centerOf(const CellKey& key) const {
  return (key.cast<double>().array() + 0.5).matrix() * impl_->res;
}

std::uint64_t OccupancyMap::version() const { return impl_->version; }
std::uint64_t OccupancyMap::journalFloor() const { return impl_->journal.floorVersion(); }

bool OccupancyMap::changesSince(std::uint64_t version, std::vector<CellChange>& out) const {
  if (version >= impl_->version) return true;
  return impl_->journal.forEachSince(version, [&](std::uint64_t block, std::uint16_t entry) {
    int bx, by, bz, c;
    unsigned before, after;
    VoxelBlockTable::unpack(block, bx, by, bz);
    OccupancyJournal::decode(entry, c, before, after);
    out.push_back(
        CellChange{CellKey((bx << kShift) | (c & kMask), (by << kShift) | ((c >> kShift) & kMask),
                           (bz << kShift) | (c >> (2 * kShift))),
                   static_cast<Occupancy>(before), static_cast<Occupancy>(after)});
  });
}

std::shared_ptr<const OccupancyMap> OccupancyMap::snapshot() const {
  // Shares the blocks and the journal chunks (a snapshot never appends).
  auto impl = std::make_shared<Impl>(*impl_);
  impl->journal = impl_->journal.shared();
  return std::shared_ptr<const OccupancyMap>(new OccupancyMap(std::move(impl)));
}

bool OccupancyMap::isFrontier(const CellKey& key) const {
  if (state(key) != Occupancy::Free) return false;
  Accessor acc(*this);
  for (int a = 0; a < 3; ++a) {
    for (int s = -1; s <= 1; s += 2) {
      CellKey n = key;
      n[a] += s;
      if (acc.state(n) == Occupancy::Unknown) return true;
    }
  }
  return false;
}

namespace {
// Frontier test of a free cell at local index c of block `cells`, reading in-block neighbours
// directly and the others through the accessor.
bool hasUnknownNeighbour(const float* cells, const CellKey& key, int c,
                         OccupancyMap::Accessor& acc) {
  const int local[3] = {key.x() & kMask, key.y() & kMask, key.z() & kMask};
  constexpr int kStride[3] = {1, kSize, kSize * kSize};
  for (int a = 0; a < 3; ++a) {
    for (int s = -1; s <= 1; s += 2) {
      const int l = local[a] + s;
      float lo;
      if (l >= 0 && l < kSize) {
        lo = cells[c + s * kStride[a]];
        if (std::isnan(lo)) return true;
        continue;
      }
      CellKey n = key;
      n[a] += s;
      if (acc.state(n) == Occupancy::Unknown) return true;
    }
  }
  return false;
}
}  // namespace

std::vector<CellKey> OccupancyMap::frontierCells() const {
  Aabb3 all;
  all.min = Vec3::Constant(-std::numeric_limits<double>::infinity());
  all.max = Vec3::Constant(std::numeric_limits<double>::infinity());
  return frontierCells(all);
}

std::vector<CellKey> OccupancyMap::frontierCells(const Aabb3& W_box) const {
  std::vector<CellKey> out;
  const Impl& m = *impl_;
  Accessor acc(*this);
  const double block_edge = kSize * m.res;
  for (std::size_t b = 0; b < m.blocks.size(); ++b) {
    const Eigen::Vector3i& bk = m.block_keys[b];
    const Vec3 lo = bk.cast<double>() * block_edge;
    const Aabb3 box{lo, lo + Vec3::Constant(block_edge)};
    if (intersection(box, W_box).empty()) continue;
    const float* cells = m.blocks[b]->lo;
    for (int c = 0; c < kCells; ++c) {
      if (m.classify(cells[c]) != Occupancy::Free) continue;
      const CellKey key((bk.x() << kShift) | (c & kMask),
                        (bk.y() << kShift) | ((c >> kShift) & kMask),
                        (bk.z() << kShift) | (c >> (2 * kShift)));
      if (!hasUnknownNeighbour(cells, key, c, acc)) continue;
      if (W_box.contains(centerOf(key))) out.push_back(key);
    }
  }
  return out;
}

std::optional<CellKey> OccupancyMap::firstAlong(const Vec3& W_a, const Vec3& W_b,
                                                unsigned stop_mask) const {
  Accessor acc(*this);
  for (VoxelRay ray(W_a, W_b, impl_->res); !ray.done(); ray.next()) {
    if (stop_mask & (1u << static_cast<unsigned>(acc.state(ray.key())))) return ray.key();
  }
  return std::nullopt;
}

std::size_t OccupancyMap::numFree() const { return impl_->num_free; }
std::size_t OccupancyMap::numOccupied() const { return impl_->num_occupied; }
std::size_t OccupancyMap::numBlocks() const { return impl_->blocks.size(); }

std::size_t OccupancyMap::memoryBytes() const {
  const Impl& m = *impl_;
  return m.blocks.size() * (sizeof(Block) + sizeof(BlockRef) + sizeof(Eigen::Vector3i)) +
         m.table.bytes();
}

Aabb3 OccupancyMap::knownBounds() const {
  const Impl& m = *impl_;
  if ((m.known_max.array() < m.known_min.array()).any()) return Aabb3{};
  return Aabb3{m.known_min.cast<double>() * m.res,
               (m.known_max.cast<double>().array() + 1.0).matrix() * m.res};
}

void OccupancyMap::forEachKnown(const std::function<void(const CellKey&, Occupancy)>& fn) const {
  const Impl& m = *impl_;
  for (std::size_t b = 0; b < m.blocks.size(); ++b) {
    const Eigen::Vector3i& bk = m.block_keys[b];
    const float* cells = m.blocks[b]->lo;
    for (int c = 0; c < kCells; ++c) {
      const Occupancy s = m.classify(cells[c]);
      if (s == Occupancy::Unknown) continue;
      fn(CellKey((bk.x() << kShift) | (c & kMask), (bk.y() << kShift) | ((c >> kShift) & kMask),
                 (bk.z() << kShift) | (c >> (2 * kShift))),
         s);
    }
  }
}

void OccupancyMap::states(std::span<const CellKey> keys, std::span<Occupancy> out) const {
  assert(keys.size() == out.size());
  Accessor acc(*this);
  const std::size_t n = std::min(keys.size(), out.size());
  for (std::size_t i = 0; i < n; ++i) out[i] = acc.state(keys[i]);
}

void OccupancyMap::writeBinaryOctomap(std::ostream& out) const {
  const Impl& m = *impl_;
  octomap::OcTree tree(m.res);
  tree.setProbHit(m.config.prob_hit);
  tree.setProbMiss(m.config.prob_miss);
  tree.setClampingThresMin(m.config.clamp_min);
  tree.setClampingThresMax(m.config.clamp_max);
  tree.setOccupancyThres(m.config.occupied_threshold);
  // Our cell k is OctoMap's key k + 2^15 (same grid); cells OctoMap cannot address are left out.
  constexpr int kOctoOffset = 32768;
  forEachKnown([&](const CellKey& k, Occupancy) {
    for (int a = 0; a < 3; ++a) {
      if (k[a] < -kOctoOffset || k[a] >= kOctoOffset) return;
    }
    const octomap::OcTreeKey key(static_cast<octomap::key_type>(k.x() + kOctoOffset),
                                 static_cast<octomap::key_type>(k.y() + kOctoOffset),
                                 static_cast<octomap::key_type>(k.z() + kOctoOffset));
    tree.setNodeValue(key, m.cellLogOdds(k), /*lazy_eval=*/true);
  });
  tree.updateInnerOccupancy();
  tree.toMaxLikelihood();
  tree.prune();
  // OctoMap's writeBinaryConst() writes this header and then the data, but reports " done." on
  // stderr from inside the library (checkpoints would litter the log); same bytes, no chatter.
  out << "# Octomap OcTree binary file\n";
  out << "# (feel free to add / change comments, but leave the first line as it is!)\n";
  out << "id " << tree.getTreeType() << "\n";
  out << "size " << tree.size() << "\n";
  out << "res " << tree.getResolution() << "\n";
  out << "data\n";
  tree.writeBinaryData(out);
  if (!out.good()) throw std::runtime_error("occupancy map: writing the OctoMap stream failed");
}

// ---------------------------------------------------------------------------------------------
// Accessor

OccupancyMap::Accessor::Accessor(const OccupancyMap& map)
    : map_(&map),
      threshold_(map.impl_->threshold_lo),
      // Any key's block index is within ±2^28, so this never matches before the first query.
      block_(Eigen::Vector3i::Constant(std::numeric_limits<int>::min())) {}

const float* OccupancyMap::blockCells(const Eigen::Vector3i& block) const {
  const Block* b = impl_->findBlock(block.x(), block.y(), block.z());
  return b ? b->lo : nullptr;
}

}  // namespace vantage::mapping
