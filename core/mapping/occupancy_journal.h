// The occupancy map's change journal: which cells changed state in which version, compact
// (2 bytes per change, grouped per block and scan) and shared chunk-wise with snapshots.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

namespace vantage::mapping {

// Append-only sequence of T in fixed-size chunks, trimmed by whole chunks from the front.
// Chunks are never reallocated, so a copy that shares them (a snapshot) can read its elements
// below its own end while the owner appends further elements into the same chunk. A writer's
// copy must call detachTail() before appending.
template <class T>
class ChunkedLog {
 public:
  explicit ChunkedLog(std::size_t chunk_size = 4096) : chunk_size_(chunk_size) {}

  std::uint64_t begin() const { return first_; }
  std::uint64_t end() const { return end_; }
  const T& operator[](std::uint64_t seq) const {
    assert(seq >= first_ && seq < end_);
    return chunks_[(seq - first_) / chunk_size_]->items[seq % chunk_size_];
  }

  void push(const T& v) {
    const std::size_t offset = end_ % chunk_size_;
    if (offset == 0) chunks_.push_back(newChunk());
    chunks_.back()->items[offset] = v;
    ++end_;
  }
  // Drops the chunks that lie wholly below seq.
  void dropBefore(std::uint64_t seq) {
    while (!chunks_.empty() && first_ + chunk_size_ <= seq && first_ + chunk_size_ <= end_) {
      // Keep one unshared chunk for reuse: fresh memory costs page faults on first touch.
      if (chunks_.front().use_count() == 1) spare_ = std::move(chunks_.front());
      chunks_.pop_front();
      first_ += chunk_size_;
    }
  }
  void detachTail() {
    spare_.reset();
    if (chunks_.empty() || end_ % chunk_size_ == 0) return;
    auto copy = std::make_shared<Chunk>(chunk_size_);
    std::copy_n(chunks_.back()->items.get(), end_ % chunk_size_, copy->items.get());
    chunks_.back() = std::move(copy);
  }
  // A copy for a reader: shares every chunk, never the spare.
  ChunkedLog shared() const {
    ChunkedLog c(*this);
    c.spare_.reset();
    return c;
  }

 private:
  struct Chunk {
    explicit Chunk(std::size_t n) : items(new T[n]) {}
    std::unique_ptr<T[]> items;
  };
  std::shared_ptr<Chunk> newChunk() {
    if (spare_) return std::move(spare_);
    return std::make_shared<Chunk>(chunk_size_);
  }

  std::size_t chunk_size_;
  std::deque<std::shared_ptr<Chunk>> chunks_;
  std::shared_ptr<Chunk> spare_;
  std::uint64_t first_ = 0;  // multiple of chunk_size_
  std::uint64_t end_ = 0;
};

// Changes are recorded per (version, block) group: the block's packed key once, then one
// 16-bit entry per changed cell (local index | before << 9 | after << 11).
class OccupancyJournal {
 public:
  struct Group {
    std::uint64_t block;    // packed block key
    std::uint64_t version;  // the insertScan() that made the changes
    std::uint64_t first;    // sequence number of its first cell entry
  };

  explicit OccupancyJournal(std::size_t capacity = 1 << 22)
      : capacity_(capacity),
        slack_(std::min<std::size_t>(capacity, 65536)),
        groups_(std::max<std::size_t>(64, std::min<std::size_t>(capacity / 64, 4096))),
        cells_(std::max<std::size_t>(256, std::min<std::size_t>(capacity / 4, 65536))) {}

  static std::uint16_t encode(int local, unsigned before, unsigned after) {
    return static_cast<std::uint16_t>(local | (before << 9) | (after << 11));
  }
  static void decode(std::uint16_t e, int& local, unsigned& before, unsigned& after) {
    local = e & 511;
    before = (e >> 9) & 3;
    after = (e >> 11) & 3;
  }

  // Starts the changes of one block in one version; add() then appends to it.
  void beginGroup(std::uint64_t block, std::uint64_t version) {
    groups_.push(Group{block, version, cells_.end()});
  }
  void add(std::uint16_t entry) { cells_.push(entry); }

  // Trims to about `capacity` cell entries (whole chunks); call after a scan.
  void trim() {
    if (cells_.end() - cells_.begin() < capacity_ + slack_) return;
    cells_.dropBefore(cells_.end() - capacity_);
    // Groups whose first entries are gone are incomplete: the journal no longer answers for
    // their version or any before it.
    std::uint64_t g = first_group_;
    while (g < groups_.end() && groups_[g].first < cells_.begin()) {
      floor_version_ = std::max(floor_version_, groups_[g].version);
      ++g;
    }
    first_group_ = g;
    groups_.dropBefore(first_group_);
  }

  // The oldest version whose later changes are all still recorded.
  std::uint64_t floorVersion() const { return floor_version_; }

  // Calls fn(block, entry) for every change made after `version` (oldest first); false if the
  // journal does not reach back that far.
  template <class Fn>
  bool forEachSince(std::uint64_t version, Fn&& fn) const {
    if (version < floor_version_) return false;
    // Groups are in version order: binary search for the first one newer than `version`.
    std::uint64_t lo = first_group_, hi = groups_.end();
    while (lo < hi) {
      const std::uint64_t mid = lo + (hi - lo) / 2;
      if (groups_[mid].version <= version) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    for (std::uint64_t g = lo; g < groups_.end(); ++g) {
      const Group& group = groups_[g];
      const std::uint64_t end = g + 1 < groups_.end() ? groups_[g + 1].first : cells_.end();
      for (std::uint64_t s = group.first; s < end; ++s) fn(group.block, cells_[s]);
    }
    return true;
  }
  std::uint64_t entriesSince(std::uint64_t version) const {
    std::uint64_t n = 0;
    forEachSince(version, [&](std::uint64_t, std::uint16_t) { ++n; });
    return n;
  }

  void detachTail() {
    groups_.detachTail();
    cells_.detachTail();
  }
  OccupancyJournal shared() const {
    OccupancyJournal j(*this);
    j.groups_ = groups_.shared();
    j.cells_ = cells_.shared();
    return j;
  }

 private:
  std::size_t capacity_;
  std::size_t slack_;  // trim in steps, not on every scan
  ChunkedLog<Group> groups_;
  ChunkedLog<std::uint16_t> cells_;
  std::uint64_t first_group_ = 0;  // oldest group with all its entries present
  std::uint64_t floor_version_ = 0;
};

}  // namespace vantage::mapping
