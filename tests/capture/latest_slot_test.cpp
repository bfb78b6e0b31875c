#include "capture/latest_slot.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace mother::capture {
namespace {

using namespace std::chrono_literals;

TEST(LatestSlot, NewestWinsAndOverwritesAreCounted) {
  LatestSlot<int> slot;
  for (int i = 1; i <= 5; ++i) {
    int v = i;
    slot.put(&v);
  }
  int got = 0;
  ASSERT_TRUE(slot.try_take(&got));
  EXPECT_EQ(got, 5);
  EXPECT_EQ(slot.overwritten(), 4u);
  EXPECT_EQ(slot.published(), 5u);
  EXPECT_EQ(slot.taken(), 1u);
  EXPECT_FALSE(slot.try_take(&got)) << "a value is taken at most once";
}

TEST(LatestSlot, TakeTimesOutWhenEmpty) {
  LatestSlot<int> slot;
  int v = 0;
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(slot.take(&v, 20ms));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 19ms);
}

TEST(LatestSlot, CloseWakesAWaitingConsumer) {
  LatestSlot<int> slot;
  std::thread t([&] {
    std::this_thread::sleep_for(10ms);
    slot.close();
  });
  int v = 0;
  EXPECT_FALSE(slot.take(&v, 10s));
  t.join();
  EXPECT_TRUE(slot.closed());
}

TEST(LatestSlot, BuffersAreRecycledNotReallocated) {
  LatestSlot<std::vector<int>> slot;
  std::vector<int> a(1000, 1), b(1000, 2), out;
  const int* pa = a.data();
  slot.put(&a);  // a now holds the slot's old (empty) vector
  ASSERT_TRUE(slot.try_take(&out));
  EXPECT_EQ(out.data(), pa);  // the consumer got the producer's buffer, no copy
  slot.put(&b);
  ASSERT_TRUE(slot.try_take(&out));  // swaps the previous buffer back into the slot
  std::vector<int> c(3, 3);
  slot.put(&c);
  EXPECT_EQ(c.data(), pa) << "the producer gets the consumer's old buffer back to refill";
}

TEST(LatestSlot, ConcurrentProducerConsumerSeesIncreasingValues) {
  LatestSlot<int> slot;
  constexpr int kN = 20000;
  std::thread producer([&] {
    for (int i = 1; i <= kN; ++i) {
      int v = i;
      slot.put(&v);
    }
    slot.close();
  });
  int last = 0, got = 0;
  uint64_t received = 0;
  while (slot.take(&got, 1s)) {
    ASSERT_GT(got, last);
    last = got;
    ++received;
  }
  producer.join();
  EXPECT_EQ(last, kN) << "the newest value is never lost";
  EXPECT_EQ(received + slot.overwritten(), uint64_t(kN));
}

}  // namespace
}  // namespace mother::capture
