// Steady-state detection on synthetic response series with known answers.
#include "steady_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace discsim {
namespace {

std::vector<BlockSample> series(double total, double dt, auto contacts, auto height) {
  std::vector<BlockSample> out;
  for (double t = dt; t <= total + 1e-9; t += dt) out.push_back({t, contacts(t), height(t)});
  return out;
}

TEST(SteadyState, NoisyPlateauAfterATransientIsFoundAtTheTransientsEnd) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  // Contacts fall from 2.0 to 1.4 with a 0.5 s time constant; the bed's centroid rises 10 mm with
  // the same; both carry sample noise (0.1 contacts, 3 mm) like the runs' timeseries.
  const auto s = series(
      30.0, 0.05, [&](double t) { return 1.4 + 0.6 * std::exp(-t / 0.5) + 0.1 * noise(rng); },
      [&](double t) { return -0.055 - 0.010 * std::exp(-t / 0.5) + 0.003 * noise(rng); });
  const double steady = steadyStateTime(s, 20.0, 30.0);
  ASSERT_TRUE(std::isfinite(steady));
  // exp(-t/0.5) * 0.6 falls below the block noise (~0.03 contacts, 3 sd) between 2 and 4 s.
  EXPECT_GE(steady, 1.0);
  EXPECT_LE(steady, 4.0);
}

TEST(SteadyState, DriftingBedHasNoSteadyState) {
  const auto s = series(
      10.0, 0.05, [](double t) { return 2.0 - 0.05 * t; },
      [](double t) { return -0.05 + 1e-3 * t; });
  // The window (last 3 s) itself drifts by 0.15 contacts and 3 mm: not steady.
  EXPECT_TRUE(std::isnan(steadyStateTime(s, 7.0, 10.0)));
}

TEST(SteadyState, ConstantBedIsSteadyFromTheStart) {
  const auto s = series(
      5.0, 0.05, [](double) { return 1.5; }, [](double) { return -0.05; });
  EXPECT_DOUBLE_EQ(steadyStateTime(s, 2.0, 5.0), 0.0);
  EXPECT_TRUE(std::isnan(steadyStateTime({}, 2.0, 5.0)));
}

}  // namespace
}  // namespace discsim
