// Fuzz target: a mass.csv through postproc's read_mass_csv. An accepted record has equal-length columns
// of finite, non-negative values in non-decreasing time.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/mass_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using polydem::fuzz::fuzz_check;
  const std::filesystem::path file = polydem::fuzz::write_input("mass.csv", data, size);
  try {
    const polydem::MassCsv csv = polydem::read_mass_csv(file);
    const std::size_t rows = csv.time.size();
    fuzz_check(rows > 0, "no rows accepted");
    fuzz_check(csv.mass_in_hopper.size() == rows && csv.discharged_mass.size() == rows &&
                   csv.bodies_in_hopper.size() == rows && csv.bodies_discharged.size() == rows,
               "columns of different lengths");
    for (std::size_t r = 0; r < rows; ++r) {
      fuzz_check(std::isfinite(csv.time[r]) && csv.time[r] >= 0.0, "time not finite or negative");
      fuzz_check(r == 0 || csv.time[r] >= csv.time[r - 1], "time goes backwards");
      fuzz_check(std::isfinite(csv.mass_in_hopper[r]) && csv.mass_in_hopper[r] >= 0.0 &&
                     std::isfinite(csv.discharged_mass[r]) && csv.discharged_mass[r] >= 0.0,
                 "mass not finite or negative");
      fuzz_check(csv.bodies_in_hopper[r] >= 0 && csv.bodies_discharged[r] >= 0, "negative body count");
    }
  } catch (const polydem::InputError&) {
  }
  return 0;
}
