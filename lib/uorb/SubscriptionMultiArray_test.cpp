#include "uorb/SubscriptionMultiArray.hpp"

#include <gtest/gtest.h>

#include "uorb/Publication.hpp"
#include "uorb/topics/cpuload.hpp"

using namespace uORB;

namespace {
struct MultiArray : ::testing::Test {
  void SetUp() override { Manager::instance().reset_for_tests(); }
  void TearDown() override { Manager::instance().reset_for_tests(); }
};
cpuload_s load(float value) {
  cpuload_s m{};
  m.timestamp = 1;
  m.load = value;
  return m;
}
}  // namespace

TEST_F(MultiArray, ElementIIsInstanceIAndBindsWhenThatInstanceAppears) {
  SubscriptionMultiArray<cpuload_s> subs{ORB_ID(cpuload)};
  static_assert(SubscriptionMultiArray<cpuload_s>::size() == ORB_MULTI_MAX_INSTANCES);
  for (uint8_t i = 0; i < subs.size(); ++i) EXPECT_EQ(subs[i].get_instance(), i);
  EXPECT_FALSE(subs.advertised());
  EXPECT_FALSE(subs.updated());

  PublicationMulti<cpuload_s> first{ORB_ID(cpuload)}, second{ORB_ID(cpuload)};
  ASSERT_TRUE(first.publish(load(0.1f)));
  EXPECT_EQ(subs.advertised_count(), 1);
  ASSERT_TRUE(second.publish(load(0.2f)));
  EXPECT_EQ(subs.advertised_count(), 2);
  EXPECT_TRUE(subs.updated());

  cpuload_s out{};
  ASSERT_TRUE(subs.update(1, &out));
  EXPECT_FLOAT_EQ(out.load, 0.2f);
  ASSERT_TRUE(subs.update(0, &out));
  EXPECT_FLOAT_EQ(out.load, 0.1f);
  EXPECT_FALSE(subs.updated());
  EXPECT_FALSE(subs.update(2, &out));
  EXPECT_FALSE(subs.update(7, &out)) << "an instance beyond the array is refused, not read out of bounds";
  EXPECT_TRUE(subs.copy(0, &out));
}

TEST_F(MultiArray, IteratesEveryInstanceAndSmallerArraysStopAtN) {
  SubscriptionMultiArray<cpuload_s, 2> subs{ORB_ID(cpuload)};
  PublicationMulti<cpuload_s> a{ORB_ID(cpuload)}, b{ORB_ID(cpuload)}, c{ORB_ID(cpuload)};
  a.publish(load(1.f));
  b.publish(load(2.f));
  c.publish(load(3.f));  // instance 2: outside a two-element array
  float sum = 0.f;
  int count = 0;
  for (Subscription &s : subs) {
    cpuload_s m{};
    if (s.update(&m)) {
      sum += m.load;
      ++count;
    }
  }
  EXPECT_EQ(count, 2);
  EXPECT_FLOAT_EQ(sum, 3.f);
  EXPECT_EQ(subs.advertised_count(), 2);
}
