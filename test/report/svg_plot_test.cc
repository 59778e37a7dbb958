// apps/report/svg_plot.cc: the tick steps of the charts' axes.
#include "apps/report/svg_plot.h"

#include <gtest/gtest.h>

namespace skygraph::report {
namespace {

TEST(NiceTicks, StepsOfOneTwoFiveCoverTheRange) {
  // 27 / 5 = 5.4 per step: the next nice step is 10.
  const std::vector<double> t = NiceTicks(0.0, 27.0, 5);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t[0], 0.0);
  EXPECT_DOUBLE_EQ(t[1], 10.0);
  EXPECT_DOUBLE_EQ(t[2], 20.0);
  // 2.7 / 5 = 0.54: step 1, from the first multiple at or above lo.
  const std::vector<double> u = NiceTicks(-0.3, 2.4, 5);
  ASSERT_EQ(u.size(), 3u);
  EXPECT_DOUBLE_EQ(u[0], 0.0);
  EXPECT_DOUBLE_EQ(u[2], 2.0);
}

TEST(NiceTicks, ALowPanelGetsAtLeastTwoTicks) {
  // A 3-tick HDOP panel over [0.62, 1.45]: step 0.5 holds only 1.0; a finer step holds more.
  const std::vector<double> t = NiceTicks(0.62, 1.45, 3);
  ASSERT_GE(t.size(), 2u);
  EXPECT_GE(t.front(), 0.62);
  EXPECT_LE(t.back(), 1.45);
  EXPECT_NEAR(t[1] - t[0], 0.2, 1e-12);
}

}  // namespace
}  // namespace skygraph::report
