// The solver's high-rate record of the hopper probe, RUN_DIR/mass.csv (columns kMassCsvHeader of
// output_contract.hpp). Postproc reads it only to check its own frame-based result and to fit the same
// window on the denser record; it never takes a number from it without that check.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace polydem {

// One array per column, one entry per data row, ascending (non-decreasing) in time.
struct MassCsv {
  std::filesystem::path file;
  std::vector<double> time;             // s
  std::vector<double> mass_in_hopper;   // kg
  std::vector<double> discharged_mass;  // kg
  std::vector<std::int64_t> bodies_in_hopper;
  std::vector<std::int64_t> bodies_discharged;
};

// Throws InputError "FILE:LINE: what" for a missing file, a header other than the contract's, a row
// with the wrong number of fields, a field that is not a finite number (counts: an integer) or is negative, a
// time earlier than the row before, or a file with no data rows. Blank lines are skipped.
MassCsv read_mass_csv(const std::filesystem::path& file);

}  // namespace polydem
