#include "polydem_post/archived_run.hpp"

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>

#include "polydem/output_contract.hpp"
#include "polydem/utc_time.hpp"
#include "polydem_post/csv_rows.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/text_file.hpp"

namespace polydem {

namespace {

constexpr std::string_view kSeriesHeader = "time_s,mass_in_hopper_kg,bodies_in_hopper";

HopperSeries read_series_csv(const std::filesystem::path& file) {
  HopperSeries series;
  const CsvRows rows =
      for_each_csv_row(file, kSeriesHeader, [&](std::size_t line_number, std::string_view text) {
        std::array<std::string_view, 3> fields{};
        const std::size_t count = split_csv_fields(text, fields);
        if (count != fields.size()) {
          throw InputError(file, line_number,
                           "expected 3 comma-separated fields, found " + std::to_string(count));
        }
        const double time = nonnegative_real_field(file, line_number, "time_s", fields[0]);
        const double mass = nonnegative_real_field(file, line_number, "mass_in_hopper_kg", fields[1]);
        const std::int64_t bodies = count_field(file, line_number, "bodies_in_hopper", fields[2]);
        if (!series.time.empty() && !(time > series.time.back())) {
          throw InputError(file, line_number,
                           "time " + shortest_text(time) + " s does not follow " +
                               shortest_text(series.time.back()) + " s: the frames rise in time");
        }
        series.time.push_back(time);
        series.mass_in_hopper.push_back(mass);
        series.bodies_in_hopper.push_back(bodies);
      });
  if (rows.count == 0) throw InputError(file, "holds no frame rows");
  return series;
}

double json_number(const nlohmann::json& j, const char* key, const std::filesystem::path& file) {
  if (!j.contains(key) || !j.at(key).is_number())
    throw InputError(file, std::string("'") + key + "' is missing or not a number");
  return j.at(key).get<double>();
}

// A count: a whole number from 0 to 2^53 (what a double holds exactly), else an error naming the key.
std::size_t json_count(const nlohmann::json& j, const char* key, const std::filesystem::path& file) {
  const double value = json_number(j, key, file);
  if (!(value >= 0.0 && value <= 9007199254740992.0) || value != std::floor(value))
    throw InputError(file, std::string("'") + key + "' is not a count");
  return static_cast<std::size_t>(value);
}

}  // namespace

bool is_archived_run(const std::filesystem::path& run_dir) {
  return std::filesystem::is_regular_file(run_dir / kArchiveJsonName) &&
         !std::filesystem::exists(run_dir / contract::kPvdName);
}

double archived_row_number(const nlohmann::json& row, const char* section, const char* key,
                           const std::filesystem::path& file) {
  const std::string name = std::string(section) + "." + key;
  if (!row.contains(key)) throw InputError(file, name + " is missing");
  const nlohmann::json& v = row.at(key);
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) throw InputError(file, name + " is not a number");
  return v.get<double>();
}

std::size_t archived_row_count(const nlohmann::json& row, const char* section, const char* key,
                               const std::filesystem::path& file, double largest) {
  const double value = archived_row_number(row, section, key, file);
  if (!(value >= 0.0 && value <= largest) || value != std::floor(value))
    throw InputError(file, std::string(section) + "." + key + " is not a count");
  return static_cast<std::size_t>(value);
}

ArchivedRun read_archived_run(const RunInfo& info) {
  const std::filesystem::path dir = info.file.parent_path();
  const std::filesystem::path json_file = dir / kArchiveJsonName;
  ArchivedRun run;
  run.series = read_series_csv(dir / kHopperMassCsvName);
  run.series.run_dir = dir;
  run.series.initial_mass = info.initial_mass;
  run.series.gate_open_end_time = info.gate_open_end;

  std::ifstream stream(json_file);
  if (!stream) throw InputError(json_file, "missing or cannot be opened");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(stream);
  } catch (const nlohmann::json::exception& error) {
    throw InputError(json_file, std::string("not JSON: ") + error.what());
  }
  if (!j.is_object() || !j.contains("archive_version") || !j.at("archive_version").is_number_integer() ||
      j.at("archive_version").get<int>() != kArchiveVersion) {
    throw InputError(json_file, "archive_version is not " + std::to_string(kArchiveVersion));
  }
  if (!j.contains("check") || !j.at("check").is_object()) throw InputError(json_file, "'check' is missing");
  const nlohmann::json& c = j.at("check");
  run.check.tolerance = json_number(c, "tolerance_kg", json_file);
  run.check.max_abs_dm = json_number(c, "max_abs_dm_kg", json_file);
  // Absent in archives made from a tables run's runs.csv, which does not record it.
  run.check.time_of_max_abs_dm = c.contains("time_of_max_abs_dm_s")
                                     ? json_number(c, "time_of_max_abs_dm_s", json_file)
                                     : std::numeric_limits<double>::quiet_NaN();
  run.check.unmatched_frames = json_count(c, "unmatched_frames", json_file);
  run.check.body_count_mismatches = json_count(c, "body_count_mismatches", json_file);
  const std::size_t frames = json_count(c, "frames", json_file);
  if (frames != run.series.time.size()) {
    throw InputError(json_file, "check.frames is " + std::to_string(frames) + " but " +
                                    std::string(kHopperMassCsvName) + " has " +
                                    std::to_string(run.series.time.size()) + " rows");
  }
  run.zones = j.value("zones", nlohmann::json());
  run.heap = j.value("heap", nlohmann::json());
  return run;
}

MassCsv series_as_mass_record(const HopperSeries& series) {
  MassCsv csv;
  csv.file = series.run_dir / kHopperMassCsvName;
  csv.time = series.time;
  csv.mass_in_hopper = series.mass_in_hopper;
  csv.bodies_in_hopper = series.bodies_in_hopper;
  return csv;
}

HopperSeries read_run_series(const std::filesystem::path& run_dir, const RunInfo& info) {
  if (is_archived_run(run_dir)) return read_archived_run(info).series;
  return read_hopper_series(run_dir);
}

MassCsvCheck archive_run(const std::filesystem::path& run_dir, const std::filesystem::path& out_dir,
                         double tolerance, const nlohmann::json& zones, const nlohmann::json& heap) {
  const RunInfo info = read_run_info(run_dir);
  if (!info.finished()) {
    throw InputError(info.file, "says status '" + info.status + "': only a finished run is archived");
  }
  if (std::filesystem::exists(out_dir / contract::kRunJsonName)) {
    throw RequestError((out_dir / contract::kRunJsonName).string() +
                       " exists: the archive directory already holds a run");
  }
  const MassCsv csv = read_mass_csv(run_dir / contract::kMassCsvName);
  const HopperSeries series = read_hopper_series(run_dir);
  const MassCsvCheck check = check_against_mass_csv(series, csv, tolerance);
  if (!check.agrees()) {
    throw RequestError(run_dir.string() +
                       ": frames and mass.csv disagree (max |dm| = " + significant_text(check.max_abs_dm, 3) +
                       " kg at t = " + significant_text(check.time_of_max_abs_dm, 6) + " s, " +
                       std::to_string(check.unmatched_frames) + " frames without a row, " +
                       std::to_string(check.body_count_mismatches) +
                       " with another body count); not archived");
  }
  std::error_code made;
  std::filesystem::create_directories(out_dir, made);
  if (made || !std::filesystem::is_directory(out_dir))
    throw RequestError(out_dir.string() + ": cannot be made a directory" +
                       (made ? " (" + made.message() + ")" : ""));
  nlohmann::json j;
  j["archive_version"] = kArchiveVersion;
  j["what"] = std::string("a finished run kept without its frames and mass.csv (") +
              "postproc/polydem_post/archived_run.hpp): hopper_mass.csv is the mass in the hopper at every " +
              "frame; check, zones and heap were measured from the frames when the run was archived";
  j["archived_at_utc"] = utc_now();
  j["source"] = std::filesystem::absolute(run_dir).lexically_normal().string();
  j["check"] = {{"frames", series.time.size()},
                {"tolerance_kg", tolerance},
                {"max_abs_dm_kg", check.max_abs_dm},
                {"time_of_max_abs_dm_s", check.time_of_max_abs_dm},
                {"unmatched_frames", check.unmatched_frames},
                {"body_count_mismatches", check.body_count_mismatches}};
  if (!zones.is_null()) j["zones"] = zones;
  if (!heap.is_null()) j["heap"] = heap;
  // run.json last: a directory with run.json is a run, so it appears only when the rest is whole.
  write_hopper_series_csv(series, out_dir / kHopperMassCsvName);
  write_text_file(out_dir / kArchiveJsonName, j.dump(2) + "\n");
  std::ifstream source(info.file, std::ios::binary);
  std::ostringstream text;
  text << source.rdbuf();
  write_text_file(out_dir / contract::kRunJsonName, text.str());
  return check;
}

}  // namespace polydem
