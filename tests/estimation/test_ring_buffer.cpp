#include <gtest/gtest.h>

#include "netpen/estimation/ring_buffer.hpp"

namespace netpen::estimation {
namespace {

TEST(RingBuffer, PushDropsOldestWhenFull) {
  RingBuffer<int> b(3);
  for (int i = 1; i <= 5; ++i) b.push_back(i);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0], 3);
  EXPECT_EQ(b[1], 4);
  EXPECT_EQ(b[2], 5);
  b.pop_front();
  EXPECT_EQ(b.front(), 4);
  EXPECT_EQ(b.back(), 5);
}

TEST(RingBuffer, InsertKeepsOrderAcrossTheWrap) {
  RingBuffer<int> b(5);
  for (int v : {0, 10, 20, 30}) b.push_back(v);
  b.pop_front();
  b.pop_front();
  b.push_back(40);
  b.push_back(50);  // storage wraps here
  const std::size_t at = b.insert(2, 35);
  EXPECT_EQ(at, 2u);
  const int expect[] = {20, 30, 35, 40, 50};
  ASSERT_EQ(b.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(b[i], expect[i]);
}

TEST(RingBuffer, InsertIntoFullDropsOldest) {
  RingBuffer<int> b(3);
  for (int v : {1, 2, 4}) b.push_back(v);
  const std::size_t at = b.insert(2, 3);  // before 4
  EXPECT_EQ(at, 1u);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0], 2);
  EXPECT_EQ(b[1], 3);
  EXPECT_EQ(b[2], 4);
}

TEST(RingBuffer, InsertAtEndAppends) {
  RingBuffer<int> b(4);
  b.push_back(1);
  b.insert(1, 2);
  EXPECT_EQ(b.back(), 2);
  b.clear();
  EXPECT_TRUE(b.empty());
}

}  // namespace
}  // namespace netpen::estimation
