// What `polydem-post zones` leaves on disk, for ParaView and for scripts. One directory (by default
// RUN_DIR/zones) holding
//   zone_grid.vti        the depth-averaged grid: per cell velocity, downward_velocity, speed, occupancy,
//                        mass, zone, band_index; the summary as field data
//   zone_grid_3d.vti     the 3-D grid, with --3d
//   bands.csv            the mass-flow index per height band
//   zones.json           the summary: verdict, index, stagnant fraction, heights, thresholds, window
//   particles_NNNNNN.vtu the window's particle frames with a `zone` array per point and per cell
//   zones.pvd            those frames (part 0) with the run's wall frames (part 1), a time series
// The directory is written under a temporary name and renamed when complete, so a failure leaves no
// half-written result; an earlier zones directory is replaced, anything else is never overwritten.
#pragma once

#include <filesystem>

#include "polydem_post/zone_analysis.hpp"

namespace polydem {

// Point and cell array added to the frame copies; CellZone values.
inline constexpr const char* kZoneArray = "zone";

struct ZoneOutputOptions {
  bool frames = true;  // write the frame copies and zones.pvd
};

// Throws RequestError when out_dir exists and is not an earlier zones output (it holds no zones.json and
// is not empty), or when a file cannot be written; InputError when a window frame cannot be read again.
void write_zone_outputs(const ZoneReport& report, const std::filesystem::path& out_dir,
                        const ZoneOutputOptions& options);

}  // namespace polydem
