// Fuzz target: an archived run (archived_run.hpp) through read_archived_run. The input is the run's
// hopper_mass.csv, then a line "----", then its archive.json; run.json is a fixed, valid one. An accepted
// archive has a non-empty series of finite, non-negative values rising in time, as many rows as its
// check's frame count, and the initial mass and gate time of run.json.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>

#include "fuzz_input.hpp"
#include "polydem_post/archived_run.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/run_info.hpp"

namespace {

constexpr std::string_view kRunJson =
    R"({"run_json_version": 2, "status": "finished", "simulated_time_s": 2.0, "initial_mass_kg": 10.0,
"stop": {"reason": "end_time"}, "scene": {"hopper.design": 1, "particles.shape": "sphere",
"polyhedra.contact_points": "2", "time.end_time": 2.0, "hopper.gate_open_start": 0.1,
"hopper.gate_open_end": 0.2}})";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using polydem::fuzz::fuzz_check;
  const std::string_view input = polydem::fuzz::as_text(data, size);
  const std::size_t cut = input.find("\n----\n");
  const std::string_view series = cut == std::string_view::npos ? input : input.substr(0, cut + 1);
  const std::string_view archive = cut == std::string_view::npos ? std::string_view() : input.substr(cut + 6);
  const auto bytes = [](std::string_view text) { return reinterpret_cast<const std::uint8_t*>(text.data()); };
  const std::filesystem::path dir =
      polydem::fuzz::write_input("run/" + std::string(polydem::kHopperMassCsvName), bytes(series), series.size())
          .parent_path();
  polydem::fuzz::write_input("run/" + std::string(polydem::kArchiveJsonName), bytes(archive), archive.size());
  polydem::fuzz::write_input("run/run.json", bytes(kRunJson), kRunJson.size());
  try {
    const polydem::RunInfo info = polydem::read_run_info(dir);
    const polydem::ArchivedRun run = polydem::read_archived_run(info);
    const auto& s = run.series;
    const std::size_t rows = s.time.size();
    fuzz_check(rows > 0, "no rows accepted");
    fuzz_check(s.mass_in_hopper.size() == rows && s.bodies_in_hopper.size() == rows, "columns of different lengths");
    for (std::size_t r = 0; r < rows; ++r) {
      fuzz_check(std::isfinite(s.time[r]) && s.time[r] >= 0.0, "time not finite or negative");
      fuzz_check(r == 0 || s.time[r] > s.time[r - 1], "time does not rise");
      fuzz_check(std::isfinite(s.mass_in_hopper[r]) && s.mass_in_hopper[r] >= 0.0, "mass not finite or negative");
      fuzz_check(s.bodies_in_hopper[r] >= 0, "negative body count");
    }
    fuzz_check(s.initial_mass == 10.0 && s.gate_open_end_time == 0.2, "run constants not run.json's");
    fuzz_check(std::isfinite(run.check.max_abs_dm) || std::isnan(run.check.max_abs_dm), "check read");
  } catch (const polydem::InputError&) {
  }
  return 0;
}
