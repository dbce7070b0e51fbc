// A shared mutex that lets a waiting writer in before new readers.
//
// glibc's std::shared_mutex prefers readers: while matchings overlap (verifies run in parallel
// with the identify batches), the reader count may never reach zero and an enroll or remove,
// waiting for the unique lock, can wait without bound. Here a writer that waits stops new
// readers; the ones already in finish, then the writer runs. Writes are rare (a gallery change),
// so readers cannot starve in turn. Meets the SharedMutex requirements that std::unique_lock and
// std::shared_lock use.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>

namespace mpuface::api {

class WriterFirstMutex {
 public:
  void lock() {
    std::unique_lock<std::mutex> g(m_);
    ++writers_waiting_;
    cv_.wait(g, [&] { return !writer_ && readers_ == 0; });
    --writers_waiting_;
    writer_ = true;
  }
  bool try_lock() {
    std::lock_guard<std::mutex> g(m_);
    if (writer_ || readers_ != 0) return false;
    writer_ = true;
    return true;
  }
  void unlock() {
    {
      std::lock_guard<std::mutex> g(m_);
      writer_ = false;
    }
    cv_.notify_all();
  }

  void lock_shared() {
    std::unique_lock<std::mutex> g(m_);
    cv_.wait(g, [&] { return !writer_ && writers_waiting_ == 0; });
    ++readers_;
  }
  bool try_lock_shared() {
    std::lock_guard<std::mutex> g(m_);
    if (writer_ || writers_waiting_ != 0) return false;
    ++readers_;
    return true;
  }
  void unlock_shared() {
    bool last = false;
    {
      std::lock_guard<std::mutex> g(m_);
      last = --readers_ == 0;
    }
    if (last) cv_.notify_all();
  }

  // For tests: writers blocked in lock().
  std::size_t writers_waiting() const {
    std::lock_guard<std::mutex> g(m_);
    return writers_waiting_;
  }

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::size_t readers_ = 0;
  std::size_t writers_waiting_ = 0;
  bool writer_ = false;
};

}  // namespace mpuface::api
