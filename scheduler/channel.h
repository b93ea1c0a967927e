// Typed channels between tasks: Latest<T> (a latest-value mailbox with a version number) and
// BoundedQueue<T> (drop-oldest, counts drops). Writers never wait for readers.
//
// In realtime mode a write is visible at once. In lockstep mode a write made by a task run is
// staged with the time it becomes visible (the end of its tick, or later for a task with a
// declared latency) and the scheduler commits it then; staged writes commit in time, then
// task-table, then write order. A task run sees only what was committed before its tick began,
// even if it keeps running while later ticks commit (a task with a latency), so what every
// task sees is independent of how the OS scheduled the threads.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vantage::sched {

constexpr std::int64_t kForever = std::numeric_limits<std::int64_t>::max();

// Set by the scheduler around each task run.
struct WriterContext {
  int task_index = -1;                // index of the running task in the table; -1 = none
  bool lockstep = false;              // stage writes until commit
  std::uint64_t sequence = 0;         // writes made so far in this run (orders them)
  std::int64_t commit_at = 0;         // lockstep: when this run's writes become visible
  std::int64_t view_time = kForever;  // reads see only values committed before this time
};
WriterContext& currentWriter();

// Registry of channels; the scheduler commits them at the end of lockstep ticks, and wakes
// realtime threads waiting on data.
class ChannelBase {
 public:
  explicit ChannelBase(std::string name) : name_(std::move(name)) {}
  virtual ~ChannelBase() = default;
  ChannelBase(const ChannelBase&) = delete;
  ChannelBase& operator=(const ChannelBase&) = delete;

  const std::string& name() const { return name_; }
  // Number of committed writes so far; on-data triggers compare it with what they last saw.
  virtual std::uint64_t version() const = 0;
  // Makes the staged writes due at or before `now` visible, stamped `now`; returns true if
  // anything was committed.
  virtual bool commit(std::int64_t now) = 0;
  bool commit() { return commit(kForever - 1); }

  // Called after every visible write (realtime) so waiting threads can wake up.
  void setNotifier(std::function<void()> fn) {
    std::lock_guard<std::mutex> lk(notify_mutex_);
    notify_ = std::move(fn);
  }

 protected:
  void notify() {
    std::function<void()> fn;
    {
      std::lock_guard<std::mutex> lk(notify_mutex_);
      fn = notify_;
    }
    if (fn) fn();
  }
  template <class S>
  static void sortStaged(std::vector<S>& staged) {
    std::stable_sort(staged.begin(), staged.end(), [](const S& a, const S& b) {
      if (a.commit_at != b.commit_at) return a.commit_at < b.commit_at;
      return a.task != b.task ? a.task < b.task : a.seq < b.seq;
    });
  }

 private:
  std::string name_;
  std::mutex notify_mutex_;
  std::function<void()> notify_;
};

template <class T>
class Latest final : public ChannelBase {
 public:
  // history_ns: how far back readers with an older view (tasks still running from an earlier
  // tick) can look; longer than the longest task latency.
  explicit Latest(std::string name, std::int64_t history_ns = 2'000'000'000)
      : ChannelBase(std::move(name)), history_ns_(history_ns) {}

  void write(T value) {
    auto p = std::make_shared<const T>(std::move(value));
    WriterContext& w = currentWriter();
    {
      std::lock_guard<std::mutex> lk(mutex_);
      if (w.lockstep) {
        staged_.push_back({w.commit_at, w.task_index, w.sequence++, std::move(p)});
        return;
      }
      append(std::numeric_limits<std::int64_t>::min(), std::move(p));
    }
    notify();
  }

  // The newest value the caller may see (shared, immutable), or null before the first write.
  std::shared_ptr<const T> read() const { return readVersioned().first; }
  // That value with its version (the number of commits up to it).
  std::pair<std::shared_ptr<const T>, std::uint64_t> readVersioned() const {
    const std::int64_t view = currentWriter().view_time;
    std::lock_guard<std::mutex> lk(mutex_);
    for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
      if (it->committed < view) return {it->value, it->version};
    }
    return {nullptr, 0};
  }
  std::uint64_t version() const override {
    std::lock_guard<std::mutex> lk(mutex_);
    return version_;
  }

  using ChannelBase::commit;
  bool commit(std::int64_t now) override {
    std::lock_guard<std::mutex> lk(mutex_);
    if (staged_.empty()) return false;
    sortStaged(staged_);
    std::size_t n = 0;
    for (; n < staged_.size() && staged_[n].commit_at <= now; ++n) {
      append(now, std::move(staged_[n].value));
    }
    staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(n));
    return n > 0;
  }

 private:
  struct Staged {
    std::int64_t commit_at;
    int task;
    std::uint64_t seq;
    std::shared_ptr<const T> value;
  };
  struct Entry {
    std::int64_t committed;
    std::uint64_t version;
    std::shared_ptr<const T> value;
  };
  void append(std::int64_t committed, std::shared_ptr<const T> v) {
    ++version_;
    history_.push_back({committed, version_, std::move(v)});
    while (history_.size() > 1 && history_.front().committed < committed - history_ns_ &&
           history_[1].committed < committed - history_ns_) {
      history_.pop_front();
    }
    if (committed == std::numeric_limits<std::int64_t>::min()) {
      while (history_.size() > 1) history_.pop_front();  // realtime: only the newest matters
    }
  }
  mutable std::mutex mutex_;
  std::int64_t history_ns_;
  std::deque<Entry> history_;
  std::uint64_t version_ = 0;
  std::vector<Staged> staged_;
};

template <class T>
class BoundedQueue final : public ChannelBase {
 public:
  BoundedQueue(std::string name, std::size_t capacity)
      : ChannelBase(std::move(name)), capacity_(std::max<std::size_t>(1, capacity)) {}

  // Appends; when full the oldest element is dropped and counted.
  void push(T value) {
    WriterContext& w = currentWriter();
    {
      std::lock_guard<std::mutex> lk(mutex_);
      if (w.lockstep) {
        staged_.push_back({w.commit_at, w.task_index, w.sequence++, std::move(value)});
        return;
      }
      append(std::numeric_limits<std::int64_t>::min(), std::move(value));
      ++version_;
    }
    notify();
  }

  // The oldest element the caller may see.
  std::optional<T> pop() {
    const std::int64_t view = currentWriter().view_time;
    std::lock_guard<std::mutex> lk(mutex_);
    if (items_.empty() || items_.front().committed >= view) return std::nullopt;
    T v = std::move(items_.front().value);
    items_.pop_front();
    return v;
  }

  // Moves every element the caller may see into `out` (appending); returns how many.
  std::size_t drain(std::vector<T>& out) {
    const std::int64_t view = currentWriter().view_time;
    std::lock_guard<std::mutex> lk(mutex_);
    std::size_t n = 0;
    while (!items_.empty() && items_.front().committed < view) {
      out.push_back(std::move(items_.front().value));
      items_.pop_front();
      ++n;
    }
    return n;
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lk(mutex_);
    return items_.size();
  }
  std::size_t capacity() const { return capacity_; }
  std::uint64_t drops() const {
    std::lock_guard<std::mutex> lk(mutex_);
    return drops_;
  }
  std::uint64_t version() const override {
    std::lock_guard<std::mutex> lk(mutex_);
    return version_;
  }

  using ChannelBase::commit;
  bool commit(std::int64_t now) override {
    std::lock_guard<std::mutex> lk(mutex_);
    if (staged_.empty()) return false;
    sortStaged(staged_);
    std::size_t n = 0;
    for (; n < staged_.size() && staged_[n].commit_at <= now; ++n) {
      append(now, std::move(staged_[n].value));
    }
    staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(n));
    version_ += n;
    return n > 0;
  }

 private:
  struct Item {
    std::int64_t committed;
    T value;
  };
  void append(std::int64_t committed, T value) {
    if (items_.size() >= capacity_) {
      items_.pop_front();
      ++drops_;
    }
    items_.push_back({committed, std::move(value)});
  }
  struct Staged {
    std::int64_t commit_at;
    int task;
    std::uint64_t seq;
    T value;
  };
  mutable std::mutex mutex_;
  std::size_t capacity_;
  std::deque<Item> items_;
  std::vector<Staged> staged_;
  std::uint64_t version_ = 0;
  std::uint64_t drops_ = 0;
};

}  // namespace vantage::sched
