#include "mgso/util/bounded_queue.h"

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace mgso {
namespace {

TEST(BoundedQueue, FifoOrderAndCapacity) {
  BoundedQueue<int> queue(2);
  EXPECT_TRUE(queue.TryPush(1));
  EXPECT_TRUE(queue.TryPush(2));
  EXPECT_FALSE(queue.TryPush(3));  // full
  EXPECT_EQ(queue.size(), 2u);
  EXPECT_EQ(queue.TryPop(), 1);
  EXPECT_EQ(queue.TryPop(), 2);
  EXPECT_EQ(queue.TryPop(), std::nullopt);
}

TEST(BoundedQueue, PushDropOldestDiscardsFront) {
  BoundedQueue<int> queue(2);
  EXPECT_EQ(queue.PushDropOldest(1), 0u);
  EXPECT_EQ(queue.PushDropOldest(2), 0u);
  EXPECT_EQ(queue.PushDropOldest(3), 1u);
  EXPECT_EQ(queue.TryPop(), 2);
  EXPECT_EQ(queue.TryPop(), 3);
}

TEST(BoundedQueue, TryMoveInKeepsTheValueWhenFullOrClosed) {
  BoundedQueue<std::unique_ptr<int>> queue(1);
  auto first = std::make_unique<int>(1);
  EXPECT_TRUE(queue.TryMoveIn(first));
  EXPECT_EQ(first, nullptr);  // moved in
  auto second = std::make_unique<int>(2);
  EXPECT_FALSE(queue.TryMoveIn(second));  // full
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(*second, 2);
  EXPECT_EQ(**queue.TryPop(), 1);
  queue.Close();
  EXPECT_FALSE(queue.TryMoveIn(second));  // closed
  EXPECT_NE(second, nullptr);
}

TEST(BoundedQueue, MovesOnlyTypes) {
  BoundedQueue<std::unique_ptr<int>> queue(1);
  EXPECT_TRUE(queue.Push(std::make_unique<int>(7)));
  auto value = queue.Pop();
  ASSERT_TRUE(value.has_value());
  EXPECT_EQ(**value, 7);
}

TEST(BoundedQueue, CloseWakesBlockedConsumerAndDrains) {
  BoundedQueue<int> queue(4);
  queue.Push(5);
  queue.Close();
  EXPECT_FALSE(queue.Push(6));
  EXPECT_FALSE(queue.TryPush(6));
  EXPECT_EQ(queue.Pop(), 5);             // what was queued is still delivered
  EXPECT_EQ(queue.Pop(), std::nullopt);  // then the end

  BoundedQueue<int> empty(1);
  std::thread consumer([&] { EXPECT_EQ(empty.Pop(), std::nullopt); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  empty.Close();
  consumer.join();
}

TEST(BoundedQueue, CloseWakesBlockedProducer) {
  BoundedQueue<int> queue(1);
  queue.Push(1);
  std::atomic<bool> result{true};
  std::thread producer([&] { result = queue.Push(2); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  queue.Close();
  producer.join();
  EXPECT_FALSE(result.load());
}

TEST(BoundedQueue, WaitUntilEmptyReturnsOnceEverythingIsTakenOrClosed) {
  BoundedQueue<int> q(4);
  EXPECT_TRUE(q.WaitUntilEmpty());  // empty already
  ASSERT_TRUE(q.Push(1));
  ASSERT_TRUE(q.Push(2));
  std::atomic<bool> returned{false};
  std::thread waiter([&] {
    EXPECT_TRUE(q.WaitUntilEmpty());
    returned = true;
  });
  EXPECT_EQ(q.Pop(), 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(returned.load());  // one item still waits
  EXPECT_EQ(q.Pop(), 2);
  waiter.join();
  EXPECT_TRUE(returned.load());

  ASSERT_TRUE(q.Push(3));
  std::thread closed_waiter([&] { EXPECT_FALSE(q.WaitUntilEmpty()); });
  q.Close();
  closed_waiter.join();
}

TEST(BoundedQueue, PopForTimesOut) {
  BoundedQueue<int> queue(1);
  EXPECT_EQ(queue.PopFor(std::chrono::milliseconds(5)), std::nullopt);
}

TEST(BoundedQueue, ManyProducersOneConsumerDeliverEverythingOnce) {
  constexpr int kProducers = 4;
  constexpr int kPerProducer = 2000;
  BoundedQueue<int> queue(8);
  std::vector<std::thread> producers;
  for (int p = 0; p < kProducers; ++p) {
    producers.emplace_back([&, p] {
      for (int i = 0; i < kPerProducer; ++i) queue.Push(p * kPerProducer + i);
    });
  }
  std::vector<int> seen(kProducers * kPerProducer, 0);
  std::vector<int> last(kProducers, -1);
  std::thread consumer([&] {
    while (auto v = queue.Pop()) {
      ++seen[*v];
      const int p = *v / kPerProducer;
      EXPECT_GT(*v, last[p]);  // per-producer order is kept
      last[p] = *v;
    }
  });
  for (auto& t : producers) t.join();
  queue.Close();
  consumer.join();
  for (int count : seen) ASSERT_EQ(count, 1);
}

}  // namespace
}  // namespace mgso
