// The `discharge` analysis: discharge rate as minus the least-squares slope of the mass in the hopper over
// a window after the orifice is fully open, residual mass at a given time (the paper's Table 4), and a
// frame-by-frame check of the frame-based mass against the solver's mass.csv. The same window is also
// fitted on mass.csv, whose denser record shows how much the frame interval costs the rate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/mass_csv.hpp"
#include "polydem_post/time_window.hpp"

namespace polydem {

struct DischargeOptions {
  std::optional<double> window_start;   // s; default: gate_open_end_time of the frames
  double window_length = 1.0;           // s
  std::optional<double> residual_time;  // s, must be a frame time; default: the last frame
  double tolerance = 1e-9;              // kg, largest accepted |frame mass - mass.csv mass|
};

// Each frame is matched to the mass.csv row at the same time (within kTimeTolerance).
struct MassCsvCheck {
  std::vector<std::optional<std::size_t>> row_of_frame;  // per frame, its mass.csv row if one exists
  double tolerance = 0.0;                                // kg
  double max_abs_dm = 0.0;                               // kg, over the matched frames
  double time_of_max_abs_dm = 0.0;                       // s
  std::size_t unmatched_frames = 0;                      // frames with no mass.csv row at their time
  std::size_t body_count_mismatches = 0;                 // matched frames with another bodies_in_hopper

  bool agrees() const {
    return unmatched_frames == 0 && body_count_mismatches == 0 && max_abs_dm <= tolerance;
  }
};

MassCsvCheck check_against_mass_csv(const HopperSeries& series, const MassCsv& csv, double tolerance);

struct DischargeReport {
  TimeWindow window;
  LineFit frames_fit;          // slope of the frame-based mass, kg/s
  LineFit mass_csv_fit;        // slope of mass.csv over the same window, kg/s
  double residual_time = 0.0;  // s
  double residual_mass = 0.0;  // kg
  double initial_mass = 0.0;   // kg
  std::size_t frames = 0;
  MassCsvCheck check;

  double rate() const { return -frames_fit.slope; }             // kg/s, positive while discharging
  double mass_csv_rate() const { return -mass_csv_fit.slope; }  // kg/s
  // NaN when the run started empty.
  double residual_fraction() const;
};

// Throws RequestError when the options cannot be met: a non-positive window length or negative
// tolerance, a window not covered by the frames or by mass.csv or holding fewer than 3 samples of either,
// or a residual time that is not a frame time.
DischargeReport analyse_discharge(const HopperSeries& series, const MassCsv& csv,
                                  const DischargeOptions& options);

// The one line a person or a script reads from the run, starting "design result: ".
std::string discharge_result_line(const DischargeReport& report);

}  // namespace polydem
