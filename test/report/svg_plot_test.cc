// apps/report/svg_plot.cc: the tick steps of the charts' axes, named
// categories on the x axis, and points that carry their values.
#include "apps/report/svg_plot.h"

#include <cmath>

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

TEST(XyChart, CategoriesReplaceTheNumericTicks) {
  XyChart c;
  c.x_label = "--motion";
  c.x_categories = {{0.0, "cv"}, {1.0, "a<b"}};
  c.x_min = -0.5;
  c.x_max = 1.5;
  Series s;
  s.style = Series::Style::kPoints;
  s.x = {0.0, 1.0};
  s.y = {2.0, 4.0};
  c.series.push_back(s);
  const std::string svg = RenderXyChart(c);
  EXPECT_NE(svg.find("text-anchor=\"middle\">cv</text>"), std::string::npos) << svg;
  EXPECT_NE(svg.find("text-anchor=\"middle\">a&lt;b</text>"), std::string::npos);
  // No numeric x tick (0.5 would be one at 1-2-5 steps over [-0.5, 1.5]).
  EXPECT_EQ(svg.find("text-anchor=\"middle\">0.5</text>"), std::string::npos);
  EXPECT_EQ(svg.find("text-anchor=\"middle\">0</text>"), std::string::npos);
  // Without data_values the points carry no values; the default opacity is kept.
  EXPECT_EQ(svg.find("data-x"), std::string::npos);
  EXPECT_NE(svg.find("fill-opacity=\"0.7\""), std::string::npos);
}

TEST(XyChart, PointsWithValuesClassAndTitles) {
  XyChart c;
  Series s;
  s.style = Series::Style::kPoints;
  s.svg_class = "mean";
  s.data_values = true;
  s.opacity = 0.25;
  s.x = {0.3, 1.0};
  s.y = {12.3456789, std::nan("")};
  s.titles = {"run <1>", "run 2"};
  c.series.push_back(s);
  const std::string svg = RenderXyChart(c);
  EXPECT_NE(svg.find("<g class=\"mean\" fill=\"\" fill-opacity=\"0.25\">"), std::string::npos) << svg;
  EXPECT_NE(svg.find("data-x=\"0.3\" data-y=\"12.3457\"><title>run &lt;1&gt;</title></circle>"), std::string::npos);
  EXPECT_EQ(svg.find("run 2"), std::string::npos);  // NaN: no point
}

}  // namespace
}  // namespace skygraph::report
