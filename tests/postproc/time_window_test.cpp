#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "polydem_post/errors.hpp"
#include "polydem_post/time_window.hpp"

namespace polydem {
namespace {

std::vector<double> times(int count, double dt) {
  std::vector<double> t;
  for (int k = 0; k < count; ++k) t.push_back(k * dt);
  return t;
}

TEST(FitLine, RecoversTheSlopeOfAnExactLine) {
  const std::vector<double> t = times(11, 0.1);
  std::vector<double> y;
  for (double ti : t) y.push_back(3.0 - 2.5 * ti);
  const LineFit fit = fit_line(t, y, TimeWindow{0.0, 1.0}, "frames");
  EXPECT_NEAR(fit.slope, -2.5, 1e-12);
  EXPECT_EQ(fit.samples, 11u);
}

TEST(FitLine, UsesOnlyTheSamplesInTheWindow) {
  // Constant until t = 1, then falling at 4 per second: only a window after t = 1 sees the slope.
  const std::vector<double> t = times(31, 0.1);
  std::vector<double> y;
  for (double ti : t) y.push_back(ti < 1.0 ? 10.0 : 10.0 - 4.0 * (ti - 1.0));
  EXPECT_NEAR(fit_line(t, y, TimeWindow{1.0, 1.0}, "frames").slope, -4.0, 1e-9);
  EXPECT_GT(fit_line(t, y, TimeWindow{0.0, 2.0}, "frames").slope, -3.0);
}

TEST(FitLine, KeepsSamplesOnBothEndsDespiteRounding) {
  // 24 * 0.05 is 1.2000000000000002 and 0.2 + 1.0 is 1.2: both ends must still count.
  const std::vector<double> t = times(41, 0.05);
  const std::vector<double> y(t.size(), 1.0);
  EXPECT_EQ(fit_line(t, y, TimeWindow{0.2, 1.0}, "frames").samples, 21u);
}

TEST(FitLine, NeedsThreeSamples) {
  const std::vector<double> t = {0.0, 1.0, 2.0, 3.0};
  const std::vector<double> y = {4.0, 3.0, 2.0, 1.0};
  EXPECT_THROW(fit_line(t, y, TimeWindow{0.5, 1.0}, "frames"), RequestError);
  try {
    fit_line(t, y, TimeWindow{1.0, 1.0}, "frames");
    FAIL() << "two samples must not make a fit";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find("only 2 frames"), std::string::npos) << error.what();
  }
  EXPECT_NEAR(fit_line(t, y, TimeWindow{1.0, 2.0}, "frames").slope, -1.0, 1e-12);
}

TEST(FitLine, ReportsHowStraightTheSamplesAre) {
  const std::vector<double> t = times(5, 1.0);
  // A straight line: r^2 = 1, no residual.
  const LineFit line =
      fit_line(t, std::vector<double>{9.0, 7.0, 5.0, 3.0, 1.0}, TimeWindow{0.0, 4.0}, "frames");
  EXPECT_DOUBLE_EQ(line.r_squared, 1.0);
  EXPECT_DOUBLE_EQ(line.rms_residual, 0.0);
  // y = t^2 at t = 0..4: slope 4, residuals (2, -1, -2, -1, 2), r^2 = 160 / 174.
  const LineFit parabola =
      fit_line(t, std::vector<double>{0.0, 1.0, 4.0, 9.0, 16.0}, TimeWindow{0.0, 4.0}, "frames");
  EXPECT_DOUBLE_EQ(parabola.slope, 4.0);
  EXPECT_NEAR(parabola.rms_residual, std::sqrt(14.0 / 5.0), 1e-12);
  EXPECT_NEAR(parabola.r_squared, 160.0 / 174.0, 1e-12);
  // A constant: exact, but r^2 is undefined (0 / 0).
  const LineFit flat = fit_line(t, std::vector<double>(5, 2.0), TimeWindow{0.0, 4.0}, "frames");
  EXPECT_EQ(flat.slope, 0.0);
  EXPECT_TRUE(std::isnan(flat.r_squared));
  EXPECT_EQ(flat.rms_residual, 0.0);
}

TEST(FitLine, RejectsAWindowReachingPastTheData) {
  const std::vector<double> t = times(11, 0.1);
  const std::vector<double> y(t.size(), 1.0);
  EXPECT_THROW(fit_line(t, y, TimeWindow{0.5, 1.0}, "frames"), RequestError);
  EXPECT_THROW(fit_line(t, y, TimeWindow{-0.1, 0.5}, "frames"), RequestError);
}

TEST(SameTime, ToleratesRoundingOnly) {
  EXPECT_TRUE(same_time(1.2, 24 * 0.05));
  EXPECT_TRUE(same_time(1.0, 1.0 + 0.9e-9));
  EXPECT_FALSE(same_time(1.0, 1.0 + 1.1e-9));
}

}  // namespace
}  // namespace polydem
