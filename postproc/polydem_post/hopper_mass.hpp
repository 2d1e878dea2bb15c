// Mass in the hopper, computed from the frames alone with the probe rule of output_contract.hpp, so that
// it can be checked against the solver's own record (mass.csv) instead of trusting it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "polydem_post/particle_frame.hpp"
#include "polydem_post/run_collection.hpp"

namespace polydem {

// The contract's rule: a body is discharged once its centre is below probe_floor_z - bounding_radius,
// i.e. it has passed the orifice plane completely. A body exactly on that level is still in the hopper.
bool is_discharged(double center_z, double bounding_radius, double probe_floor_z);

struct HopperContent {
  double mass = 0.0;  // kg
  std::int64_t bodies = 0;
};

// Sum over the frame's bodies (already one entry per id) that are not discharged.
HopperContent hopper_content(const ParticleFrame& frame);

// The hopper content of every particle frame of a run, ascending in time; one array per field.
struct HopperSeries {
  std::filesystem::path run_dir;
  // From the frames' field data. The gate time is checked identical in every frame; the initial mass is
  // the whole fill, the last frame's (a pour adds to it before the gate opens; hopper_mass.cpp).
  double initial_mass = 0.0;        // kg
  double gate_open_end_time = 0.0;  // s

  std::vector<std::filesystem::path> file;
  std::vector<double> time;            // s, the frame's field data (exact), not run.pvd's text
  std::vector<double> mass_in_hopper;  // kg
  std::vector<std::int64_t> bodies_in_hopper;
  // Empty for a finished run; else why it did not finish (read with UnfinishedRun::kAllow), to warn with.
  std::string unfinished;
};

// Reads run.pvd and then each particle frame in turn. Throws InputError naming the offending file for
// a missing or corrupt frame, a frame whose time disagrees with run.pvd, or run constants that change
// between frames. A run whose run.json does not say finished is refused (InputError naming run.json)
// unless `unfinished` allows it.
HopperSeries read_hopper_series(const std::filesystem::path& run_dir,
                                UnfinishedRun unfinished = UnfinishedRun::kRefuse);

// CSV with the header time_s,mass_in_hopper_kg,bodies_in_hopper (the column names of mass.csv), numbers
// written so that they read back exactly. Throws RequestError when the file cannot be written.
void write_hopper_series_csv(const HopperSeries& series, const std::filesystem::path& out);

}  // namespace polydem
