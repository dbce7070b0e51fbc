// api::WriterFirstMutex, the Engine's gallery lock: a waiting writer (enroll, remove) goes before
// new readers (matchings), so that overlapping matchings cannot hold it off for ever.
#include <atomic>
#include <chrono>
#include <future>
#include <mutex>
#include <shared_mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "api/writer_first_mutex.hpp"

namespace mpuface::api {
namespace {

using namespace std::chrono_literals;

void wait_for_writer(const WriterFirstMutex& m) {
  while (m.writers_waiting() == 0) std::this_thread::yield();
}

TEST(WriterFirstMutex, AWaitingWriterStopsNewReadersAndGoesFirst) {
  WriterFirstMutex m;
  m.lock_shared();  // reader A is in
  std::atomic<bool> writer_in{false}, reader_in{false};
  auto writer = std::async(std::launch::async, [&] {
    std::unique_lock<WriterFirstMutex> w(m);
    writer_in = true;
    std::this_thread::sleep_for(50ms);
    EXPECT_FALSE(reader_in) << "a reader got in while the writer held the lock";
  });
  wait_for_writer(m);
  EXPECT_FALSE(m.try_lock_shared()) << "a new reader passed a waiting writer";
  auto reader = std::async(std::launch::async, [&] {
    std::shared_lock<WriterFirstMutex> r(m);
    reader_in = true;
    EXPECT_TRUE(writer_in) << "the new reader went before the waiting writer";
  });
  std::this_thread::sleep_for(50ms);
  EXPECT_FALSE(writer_in) << "the writer got in while reader A held the lock";
  EXPECT_FALSE(reader_in);
  m.unlock_shared();  // A leaves: the writer, then the new reader
  writer.get();
  reader.get();
  EXPECT_TRUE(writer_in);
  EXPECT_TRUE(reader_in);
}

TEST(WriterFirstMutex, ReadersShareAndTryLockRespectsHolders) {
  WriterFirstMutex m;
  ASSERT_TRUE(m.try_lock_shared());
  ASSERT_TRUE(m.try_lock_shared());  // two readers at once
  EXPECT_FALSE(m.try_lock());
  m.unlock_shared();
  m.unlock_shared();
  ASSERT_TRUE(m.try_lock());
  EXPECT_FALSE(m.try_lock_shared());
  EXPECT_FALSE(m.try_lock());
  m.unlock();
  EXPECT_TRUE(m.try_lock_shared());
  m.unlock_shared();
}

// Readers that always overlap (the reader count never drops to zero) must not keep a writer out.
// With glibc's reader-preferring std::shared_mutex this writer waits until the readers stop.
TEST(WriterFirstMutex, OverlappingReadersDoNotStarveAWriter) {
  WriterFirstMutex m;
  std::atomic<bool> stop{false};
  std::atomic<int> inside{0};
  std::vector<std::thread> readers;
  for (int i = 0; i < 4; ++i) {
    readers.emplace_back([&, i] {
      std::this_thread::sleep_for(i * 1ms);  // staggered, so that the holds overlap
      while (!stop) {
        std::shared_lock<WriterFirstMutex> r(m);
        ++inside;
        std::this_thread::sleep_for(4ms);
        --inside;
      }
    });
  }
  while (inside == 0) std::this_thread::yield();
  auto writer = std::async(std::launch::async, [&] {
    std::unique_lock<WriterFirstMutex> w(m);
    return inside.load();
  });
  const bool finished = writer.wait_for(10s) == std::future_status::ready;
  stop = true;
  for (std::thread& t : readers) t.join();
  ASSERT_TRUE(finished) << "the writer waited 10 s behind overlapping readers";
  EXPECT_EQ(writer.get(), 0) << "a reader was inside while the writer held the lock";
}

}  // namespace
}  // namespace mpuface::api
