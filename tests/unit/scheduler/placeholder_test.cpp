#include <gtest/gtest.h>
#include "scheduler/channel.h"
TEST(Channel, Placeholder) { vantage::sched::Latest<int> l("x"); l.write(1); EXPECT_EQ(*l.read(), 1); }
