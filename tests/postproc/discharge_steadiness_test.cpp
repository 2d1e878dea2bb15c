// The steadiness of a discharge (discharge_steadiness.hpp) on records whose answer is known by hand: a
// steady line, bins alternating about the mean, a rate that changes slowly, random arrivals of whole
// bodies against the counting level, the floor, and the records that cannot give a figure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>

#include "polydem_post/discharge_steadiness.hpp"
#include "polydem_post/errors.hpp"

namespace polydem {
namespace {

// A mass.csv record at `dt` from 0 to `end` s with the discharged mass (kg) and body count given by
// `discharged(t)`, from a fill of `fill` kg.
MassCsv record(double dt, double end, double fill,
               const std::function<std::pair<double, std::int64_t>(double)>& discharged) {
  MassCsv csv;
  csv.file = "synthetic/mass.csv";
  const auto rows = static_cast<int>(std::lround(end / dt));
  for (int i = 0; i <= rows; ++i) {
    const double t = i * dt;
    const auto [mass, bodies] = discharged(t);
    csv.time.push_back(t);
    csv.mass_in_hopper.push_back(fill - mass);
    csv.discharged_mass.push_back(mass);
    csv.bodies_in_hopper.push_back(1000000 - bodies);
    csv.bodies_discharged.push_back(bodies);
  }
  return csv;
}

TEST(DischargeSteadiness, AConstantRateIsPerfectlySteady) {
  // 2 kg/s from t = 1 s, one 0.01 kg body every 5 ms: exactly 20 bodies in every 0.1 s bin.
  const MassCsv csv = record(0.001, 4.0, 100.0, [](double t) {
    const auto n = static_cast<std::int64_t>(std::floor(std::max(0.0, t - 1.0) / 0.005 + 1e-9));
    return std::make_pair(0.01 * static_cast<double>(n), n);
  });
  const Steadiness s = discharge_steadiness(csv, TimeWindow{1.2, 2.0}, 100.0, SteadinessOptions{});
  EXPECT_EQ(s.bins, 20u);
  EXPECT_NEAR(s.mean_bin_mass, 0.2, 1e-12);
  EXPECT_NEAR(s.mean_bin_bodies, 20.0, 1e-12);
  EXPECT_NEAR(s.allan_relative, 0.0, 1e-12);
  EXPECT_NEAR(s.counting_level(), 1.0 / std::sqrt(20.0), 1e-12);
}

TEST(DischargeSteadiness, BinsAlternatingAboutTheMeanGiveRootTwoTimesTheAmplitude) {
  // Bins of 0.1 s alternate between 0.3 and 0.1 kg (mean 0.2, a = 0.5): sigma = sqrt(2) * 0.5.
  const MassCsv csv = record(0.01, 3.0, 100.0, [](double t) {
    const double bins = std::floor(t / 0.1 + 1e-9);
    const auto whole = static_cast<std::int64_t>(bins);
    const double pairs = std::floor(bins / 2.0);
    const double mass = 0.4 * pairs + (whole % 2 == 1 ? 0.3 : 0.0);
    return std::make_pair(mass, static_cast<std::int64_t>(std::lround(mass / 0.01)));
  });
  const Steadiness s = discharge_steadiness(csv, TimeWindow{0.0, 2.0}, 100.0, SteadinessOptions{});
  EXPECT_EQ(s.bins, 20u);
  EXPECT_NEAR(s.allan_relative, std::sqrt(2.0) * 0.5, 1e-9);
}

TEST(DischargeSteadiness, ASlowlyFallingRateIsNotCountedAsRoughness) {
  // The rate falls linearly from 3 to 1 kg/s over 2 s: neighbouring bins differ by 0.01 kg on a mean
  // of 0.2 kg, so sigma = 0.01 / sqrt(2) / 0.2 = 0.035, where a straight line's relative r.m.s.
  // residual over the same bins would be several times that.
  const MassCsv csv = record(0.001, 2.0, 100.0, [](double t) {
    const double mass = 3.0 * t - 0.5 * t * t;
    return std::make_pair(mass, static_cast<std::int64_t>(std::floor(mass / 0.001)));
  });
  const Steadiness s = discharge_steadiness(csv, TimeWindow{0.0, 2.0}, 100.0, SteadinessOptions{});
  EXPECT_NEAR(s.allan_relative, 0.01 / std::sqrt(2.0) / 0.2, 1e-9);
}

TEST(DischargeSteadiness, RandomArrivalsOfWholeBodiesSitAtTheCountingLevel) {
  // Bodies of 0.01 kg leave at exponentially distributed intervals, mean 5 ms (20 per bin): the
  // relative Allan deviation of Poisson counts is 1/sqrt(20) = 0.224, estimated from 200 bins to about
  // 1/sqrt(2 * 199) = 5 % of itself; 20 % is four standard errors.
  std::vector<double> arrivals;
  std::uint64_t state = 12345;
  double t = 0.0;
  while (t < 21.0) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const double u = (static_cast<double>(state >> 11) + 0.5) / 9007199254740992.0;
    t += -0.005 * std::log(u);
    arrivals.push_back(t);
  }
  const MassCsv csv = record(0.001, 21.0, 1000.0, [&](double time) {
    const auto n = static_cast<std::int64_t>(std::upper_bound(arrivals.begin(), arrivals.end(), time) -
                                             arrivals.begin());
    return std::make_pair(0.01 * static_cast<double>(n), n);
  });
  const Steadiness s = discharge_steadiness(csv, TimeWindow{0.5, 20.0}, 1000.0, SteadinessOptions{});
  EXPECT_EQ(s.bins, 200u);
  EXPECT_NEAR(s.mean_bin_bodies, 20.0, 20.0 * 0.05);
  EXPECT_NEAR(s.allan_relative / s.counting_level(), 1.0, 0.2);
}

TEST(DischargeSteadiness, TheWindowEndsWhereTheHopperIsNearlyEmpty) {
  // 10 kg at 2 kg/s from t = 0: the hopper holds less than 20 % (2 kg) after t = 4 s, in bin 40.
  const MassCsv csv = record(0.001, 6.0, 10.0, [](double t) {
    const double mass = std::min(10.0, 2.0 * t);
    return std::make_pair(mass, static_cast<std::int64_t>(std::floor(mass / 0.01 + 1e-9)));
  });
  const Steadiness s = discharge_steadiness(csv, TimeWindow{0.0, 6.0}, 10.0, SteadinessOptions{});
  EXPECT_EQ(s.bins, 41u);  // the bin that crosses the floor is the last
  EXPECT_NEAR(s.window.length, 4.1, 1e-12);
  EXPECT_NEAR(s.allan_relative, 0.0, 1e-9);
  // A window past the end of the record is fine when the floor comes first, not otherwise.
  EXPECT_EQ(discharge_steadiness(csv, TimeWindow{0.0, 8.0}, 10.0, SteadinessOptions{}).bins, 41u);
  SteadinessOptions no_floor;
  no_floor.floor_fraction = 0.0;
  EXPECT_THROW(discharge_steadiness(csv, TimeWindow{0.0, 8.0}, 10.0, no_floor), RequestError);
}

TEST(DischargeSteadiness, RecordsThatCannotGiveAFigureSayWhy) {
  const auto steady = [](double t) {
    return std::make_pair(0.1 * t, static_cast<std::int64_t>(std::floor(10.0 * t + 1e-9)));
  };
  const MassCsv coarse = record(0.03, 4.0, 100.0, steady);  // edges at 0.1 s miss the rows by up to 0.01 s
  try {
    discharge_steadiness(coarse, TimeWindow{1.2, 2.0}, 100.0, SteadinessOptions{});
    FAIL() << "a record coarser than tau / 100 was accepted";
  } catch (const RequestError& e) {
    EXPECT_NE(std::string(e.what()).find("synthetic/mass.csv: no row within"), std::string::npos) << e.what();
  }
  const MassCsv fine = record(0.001, 2.0, 100.0, steady);
  EXPECT_THROW(discharge_steadiness(fine, TimeWindow{1.2, 2.0}, 100.0, SteadinessOptions{}), RequestError);
  EXPECT_THROW(discharge_steadiness(fine, TimeWindow{1.0, 0.3}, 100.0, SteadinessOptions{}), RequestError);
  const MassCsv still =
      record(0.001, 4.0, 100.0, [](double) { return std::make_pair(0.0, std::int64_t{0}); });
  EXPECT_THROW(discharge_steadiness(still, TimeWindow{1.2, 2.0}, 100.0, SteadinessOptions{}), RequestError);
  SteadinessOptions bad;
  bad.tau = 0.0;
  EXPECT_THROW(discharge_steadiness(fine, TimeWindow{0.2, 1.0}, 100.0, bad), RequestError);
}

}  // namespace
}  // namespace polydem
