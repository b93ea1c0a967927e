// A bounded, thread-safe hand-over queue for push-style transports (DDS callbacks, the
// simulator) feeding the pull-style driver interfaces. The writer never blocks: when full, the
// oldest item is dropped and counted.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

namespace vantage::drivers {

template <class T>
class PushQueue {
 public:
  explicit PushQueue(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}

  void push(T v) {
    {
      std::lock_guard<std::mutex> lk(m_);
      if (closed_) return;
      if (q_.size() >= capacity_) {
        q_.pop_front();
        ++dropped_;
      }
      q_.push_back(std::move(v));
      ++pushed_;
    }
    cv_.notify_one();
  }
  // Ends the stream: pop() returns nullopt once the queue has drained.
  void close() {
    {
      std::lock_guard<std::mutex> lk(m_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  // Waits up to timeout_ms (0 = do not wait) for an item.
  std::optional<T> pop(int timeout_ms = 0) {
    std::unique_lock<std::mutex> lk(m_);
    if (q_.empty() && !closed_ && timeout_ms > 0)
      cv_.wait_for(lk, std::chrono::milliseconds(timeout_ms),
                   [&] { return !q_.empty() || closed_; });
    if (q_.empty()) return std::nullopt;
    T v = std::move(q_.front());
    q_.pop_front();
    return v;
  }
  bool closedAndEmpty() const {
    std::lock_guard<std::mutex> lk(m_);
    return closed_ && q_.empty();
  }
  std::uint64_t dropped() const {
    std::lock_guard<std::mutex> lk(m_);
    return dropped_;
  }
  std::uint64_t pushed() const {
    std::lock_guard<std::mutex> lk(m_);
    return pushed_;
  }

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<T> q_;
  std::size_t capacity_;
  bool closed_ = false;
  std::uint64_t dropped_ = 0, pushed_ = 0;
};

}  // namespace vantage::drivers
