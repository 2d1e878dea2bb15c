#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "polydem/output_contract.hpp"
#include "polydem_post/discharge.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/mass_csv.hpp"
#include "synthetic_run.hpp"

namespace polydem {
namespace {

// Replaces the mass.csv line starting with `time_prefix` by `replacement` ("" removes it).
void edit_mass_csv_line(const std::filesystem::path& run_dir, const std::string& time_prefix,
                        const std::string& replacement) {
  std::istringstream in(read_text(run_dir / contract::kMassCsvName));
  std::string out;
  std::string line;
  bool found = false;
  while (std::getline(in, line)) {
    if (line.rfind(time_prefix, 0) == 0) {
      found = true;
      if (!replacement.empty()) out += replacement + "\n";
      continue;
    }
    out += line + "\n";
  }
  ASSERT_TRUE(found) << "no mass.csv line starts with " << time_prefix;
  write_text(run_dir / contract::kMassCsvName, out);
}

class Discharge : public ::testing::Test {
 protected:
  void write(const LinearDischarge& run) { write_linear_discharge_run(dir_.path(), run); }
  DischargeReport analyse(const DischargeOptions& options = {}) {
    return analyse_discharge(read_hopper_series(dir_.path()),
                             read_mass_csv(dir_.path() / contract::kMassCsvName), options);
  }

  ScratchDir dir_;
};

TEST_F(Discharge, FramesGiveTheMassInTheHopper) {
  LinearDischarge run;
  write(run);
  const HopperSeries series = read_hopper_series(dir_.path());
  ASSERT_EQ(series.time.size(), 41u);
  EXPECT_EQ(series.initial_mass, 10.0);
  EXPECT_EQ(series.gate_open_end_time, 0.2);
  for (std::size_t k = 0; k < series.time.size(); ++k) {
    const int discharged = std::max(0, static_cast<int>(k) - 4);
    EXPECT_EQ(series.bodies_in_hopper[k], 40 - discharged) << "frame " << k;
    EXPECT_EQ(series.mass_in_hopper[k], 10.0 - 0.25 * discharged) << "frame " << k;
  }
}

TEST_F(Discharge, RecoversTheKnownRateExactly) {
  LinearDischarge run;
  write(run);
  const DischargeReport report = analyse();
  EXPECT_EQ(report.window.start, 0.2) << "default window starts when the gate is fully open";
  EXPECT_EQ(report.window.length, 1.0);
  EXPECT_NEAR(report.rate(), run.rate(), 1e-9);
  EXPECT_EQ(report.frames_fit.samples, 21u);
  EXPECT_NEAR(report.mass_csv_rate(), run.rate(), 1e-9);
  EXPECT_EQ(report.mass_csv_fit.samples, 41u);
  EXPECT_TRUE(report.check.agrees());
  EXPECT_EQ(report.check.max_abs_dm, 0.0);
}

TEST_F(Discharge, ClustersCountOncePerBody) {
  LinearDischarge run;
  run.points_per_body = 4;
  write(run);
  const DischargeReport report = analyse();
  EXPECT_NEAR(report.rate(), run.rate(), 1e-9);
  EXPECT_EQ(report.residual_mass, 1.0);
  EXPECT_TRUE(report.check.agrees());
}

TEST_F(Discharge, WindowCanBeChosen) {
  LinearDischarge run;
  write(run);
  DischargeOptions options;
  options.window_start = 0.5;
  options.window_length = 0.5;
  EXPECT_NEAR(analyse(options).rate(), run.rate(), 1e-9);
  // A window that starts before the gate is open includes the flat part and underestimates the rate.
  options.window_start = 0.0;
  options.window_length = 1.0;
  EXPECT_LT(analyse(options).rate(), 0.95 * run.rate());
  options.window_length = 0.05;
  EXPECT_THROW(analyse(options), RequestError);
  options.window_length = -1.0;
  EXPECT_THROW(analyse(options), RequestError);
}

TEST_F(Discharge, ResidualMassAtAFrameTime) {
  LinearDischarge run;
  write(run);
  const DischargeReport last = analyse();
  EXPECT_EQ(last.residual_time, 2.0);
  EXPECT_EQ(last.residual_mass, 1.0);
  EXPECT_DOUBLE_EQ(last.residual_fraction(), 0.1);
  DischargeOptions options;
  options.residual_time = 1.0;
  const DischargeReport at_one = analyse(options);
  EXPECT_EQ(at_one.residual_mass, 10.0 - 0.25 * 16);
  options.residual_time = 1.01;
  try {
    analyse(options);
    FAIL() << "1.01 s is not a frame time";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find("nearest frames: 1 s and 1.05 s"), std::string::npos)
        << error.what();
  }
}

TEST_F(Discharge, DetectsAMassMismatch) {
  LinearDischarge run;
  write(run);
  // At t = 1 s the frames hold 6 kg in 24 bodies; mass.csv now says 6.25 kg with the same count.
  edit_mass_csv_line(dir_.path(), "1,", "1,6.25,3.75,24,16");
  DischargeReport report = analyse();
  EXPECT_FALSE(report.check.agrees());
  EXPECT_EQ(report.check.max_abs_dm, 0.25);
  EXPECT_EQ(report.check.time_of_max_abs_dm, 1.0);
  EXPECT_EQ(report.check.body_count_mismatches, 0u);
  DischargeOptions loose;
  loose.tolerance = 0.3;
  EXPECT_TRUE(analyse(loose).check.agrees());
}

TEST_F(Discharge, DetectsABodyCountMismatch) {
  LinearDischarge run;
  write(run);
  edit_mass_csv_line(dir_.path(), "1,", "1,6,4,25,16");
  const DischargeReport report = analyse();
  EXPECT_EQ(report.check.max_abs_dm, 0.0);
  EXPECT_EQ(report.check.body_count_mismatches, 1u);
  EXPECT_FALSE(report.check.agrees());
}

TEST_F(Discharge, DetectsAFrameWithoutAMassCsvRow) {
  LinearDischarge run;
  write(run);
  edit_mass_csv_line(dir_.path(), "1,", "");
  const DischargeReport report = analyse();
  EXPECT_EQ(report.check.unmatched_frames, 1u);
  EXPECT_FALSE(report.check.row_of_frame[20].has_value());
  EXPECT_FALSE(report.check.agrees());
}

TEST_F(Discharge, ResultLineStatesEveryNumber) {
  LinearDischarge run;
  write(run);
  EXPECT_EQ(
      discharge_result_line(analyse()),
      "design result: discharge rate 5 kg/s (window 0.2-1.2 s, 21 frames; mass.csv 5 kg/s from 41 rows), "
      "residual 1 kg (10 % of 10 kg) at t = 2 s, frames vs mass.csv max |dm| = 0 kg over 41 frames");
  edit_mass_csv_line(dir_.path(), "1,", "1,6.25,3.75,24,16");
  EXPECT_EQ(
      discharge_result_line(analyse()),
      "design result: discharge rate 5 kg/s (window 0.2-1.2 s, 21 frames; mass.csv 4.979 kg/s from 41 rows), "
      "residual 1 kg (10 % of 10 kg) at t = 2 s, frames vs mass.csv DISAGREE: max |dm| = 0.25 kg at t = 1 s "
      "(tolerance 1e-09 kg) over 41 frames");
}

}  // namespace
}  // namespace polydem
