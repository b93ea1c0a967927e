// Typed channels between tasks: Latest<T> (a latest-value mailbox with a version number) and
// BoundedQueue<T> (drop-oldest, counts drops). Writers never wait for readers.
//
// In realtime mode a write is visible at once. In lockstep mode a write made during a tick is
// staged and becomes visible when the scheduler commits the tick; staged writes commit in task
// table order (then in write order within a task), so what every task sees is independent of
// how the OS scheduled the threads.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vantage::sched {

class ChannelBase;

// Set by the scheduler around each task run; channels use it to stage lockstep writes.
struct WriterContext {
  int task_index = -1;         // index of the running task in the table; -1 = outside a task
  bool lockstep = false;       // stage writes until commit
  std::uint64_t sequence = 0;  // writes made so far in this run (orders writes within a task)
};
WriterContext& currentWriter();

// Registry of channels; the scheduler commits them all at the end of a lockstep tick, and
// wakes realtime threads waiting on data.
class ChannelBase {
 public:
  explicit ChannelBase(std::string name) : name_(std::move(name)) {}
  virtual ~ChannelBase() = default;
  ChannelBase(const ChannelBase&) = delete;
  ChannelBase& operator=(const ChannelBase&) = delete;

  const std::string& name() const { return name_; }
  // Number of committed writes so far; on-data triggers compare it with what they last saw.
  virtual std::uint64_t version() const = 0;
  // Makes staged (lockstep) writes visible; returns true if anything was committed.
  virtual bool commit() = 0;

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

 private:
  std::string name_;
  std::mutex notify_mutex_;
  std::function<void()> notify_;
};

template <class T>
class Latest final : public ChannelBase {
 public:
  explicit Latest(std::string name) : ChannelBase(std::move(name)) {}

  void write(T value) {
    auto p = std::make_shared<const T>(std::move(value));
    WriterContext& w = currentWriter();
    {
      std::lock_guard<std::mutex> lk(mutex_);
      if (w.lockstep) {
        staged_.push_back({w.task_index, w.sequence++, std::move(p)});
        return;
      }
      value_ = std::move(p);
      ++version_;
    }
    notify();
  }

  // The newest committed value (shared, immutable), or null before the first write.
  std::shared_ptr<const T> read() const {
    std::lock_guard<std::mutex> lk(mutex_);
    return value_;
  }
  // The newest value with its version, for readers that track what they have seen.
  std::pair<std::shared_ptr<const T>, std::uint64_t> readVersioned() const {
    std::lock_guard<std::mutex> lk(mutex_);
    return {value_, version_};
  }
  std::uint64_t version() const override {
    std::lock_guard<std::mutex> lk(mutex_);
    return version_;
  }

  bool commit() override {
    std::lock_guard<std::mutex> lk(mutex_);
    if (staged_.empty()) return false;
    std::stable_sort(staged_.begin(), staged_.end(), [](const Staged& a, const Staged& b) {
      return a.task != b.task ? a.task < b.task : a.seq < b.seq;
    });
    value_ = std::move(staged_.back().value);
    version_ += staged_.size();
    staged_.clear();
    return true;
  }

 private:
  struct Staged {
    int task;
    std::uint64_t seq;
    std::shared_ptr<const T> value;
  };
  mutable std::mutex mutex_;
  std::shared_ptr<const T> value_;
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
        staged_.push_back({w.task_index, w.sequence++, std::move(value)});
        return;
      }
      append(std::move(value));
      ++version_;
    }
    notify();
  }

  std::optional<T> pop() {
    std::lock_guard<std::mutex> lk(mutex_);
    if (items_.empty()) return std::nullopt;
    T v = std::move(items_.front());
    items_.pop_front();
    return v;
  }

  // Moves every queued element into `out` (appending); returns how many.
  std::size_t drain(std::vector<T>& out) {
    std::lock_guard<std::mutex> lk(mutex_);
    const std::size_t n = items_.size();
    for (auto& v : items_) out.push_back(std::move(v));
    items_.clear();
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

  bool commit() override {
    std::lock_guard<std::mutex> lk(mutex_);
    if (staged_.empty()) return false;
    std::stable_sort(staged_.begin(), staged_.end(), [](const Staged& a, const Staged& b) {
      return a.task != b.task ? a.task < b.task : a.seq < b.seq;
    });
    for (auto& s : staged_) append(std::move(s.value));
    version_ += staged_.size();
    staged_.clear();
    return true;
  }

 private:
  void append(T value) {
    if (items_.size() >= capacity_) {
      items_.pop_front();
      ++drops_;
    }
    items_.push_back(std::move(value));
  }
  struct Staged {
    int task;
    std::uint64_t seq;
    T value;
  };
  mutable std::mutex mutex_;
  std::size_t capacity_;
  std::deque<T> items_;
  std::vector<Staged> staged_;
  std::uint64_t version_ = 0;
  std::uint64_t drops_ = 0;
};

}  // namespace vantage::sched
