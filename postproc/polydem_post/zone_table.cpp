#include "polydem_post/zone_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "polydem_post/archived_run.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/study_results.hpp"
#include "polydem_post/zone_run_info.hpp"

namespace polydem {

namespace {

const std::vector<std::string> kRowOrder = {"sphere", "cls1", "cls2",   "cls3",   "ps1",
                                            "ps2",    "ps3",  "ps1 #1", "ps2 #1", "ps3 #1"};

}  // namespace

std::size_t zone_row_rank(const std::string& row) {
  const auto found = std::find(kRowOrder.begin(), kRowOrder.end(), row);
  return static_cast<std::size_t>(found - kRowOrder.begin());
}

namespace {

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string number(double value) {
  return std::isfinite(value) ? shortest_text(value) : "";
}

std::string short_verdict(FlowVerdict verdict) {
  switch (verdict) {
    case FlowVerdict::kMassFlow:
      return "mass";
    case FlowVerdict::kCoreFlow:
      return "core";
    case FlowVerdict::kNoFlow:
      return "no flow";
    case FlowVerdict::kNotEnoughBodies:
      return "not enough bodies";
  }
  return "?";
}

}  // namespace

namespace {

nlohmann::json optional_number(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json options_json(const ZoneOptions& o) {
  return {{"window_start_s", optional_number(o.window_start)},
          {"window_length_s", o.window_length},
          {"cell_size_m", optional_number(o.cell_size)},
          {"wall_band_m", optional_number(o.wall_band)},
          {"min_occupancy", o.min_occupancy},
          {"threshold", o.mass_flow_threshold},
          {"stagnant_fraction", o.stagnant_fraction},
          {"no_flow_speed_m_s", o.no_flow_speed},
          {"min_bodies", o.min_bodies}};
}

double row_number(const nlohmann::json& row, const char* key, const std::filesystem::path& file) {
  return archived_row_number(row, "zones", key, file);
}

FlowVerdict verdict_named(const std::string& name, const std::filesystem::path& file) {
  for (FlowVerdict v : {FlowVerdict::kMassFlow, FlowVerdict::kCoreFlow, FlowVerdict::kNoFlow,
                        FlowVerdict::kNotEnoughBodies}) {
    if (verdict_name(v) == name) return v;
  }
  throw InputError(file, "zones.verdict '" + name + "' is not a verdict");
}

// The archived run's row, if it answers these options; else the entry says why not.
void take_archived_row(const nlohmann::json& row, const ZoneOptions& options,
                       const std::filesystem::path& run_dir, ZoneTableEntry& entry) {
  const std::filesystem::path file = run_dir / kArchiveJsonName;
  if (row.is_null()) {
    entry.unanswered = "archived without a zones row, and its frames are not kept";
    return;
  }
  if (!row.is_object() || !row.contains("options") || row.at("options") != options_json(options)) {
    entry.unanswered =
        "archived with other zone options (" +
        (row.is_object() && row.contains("options") ? row.at("options").dump() : std::string("none")) +
        "), and its frames are not kept";
    return;
  }
  if (row.contains("unanswered")) {
    entry.unanswered = row.at("unanswered").is_string() ? row.at("unanswered").get<std::string>() : "?";
    return;
  }
  if (!row.contains("verdict") || !row.at("verdict").is_string())
    throw InputError(file, "zones.verdict is missing");
  ZoneReport r;
  r.run_dir = run_dir;
  r.options = options;
  r.verdict = verdict_named(row.at("verdict").get<std::string>(), file);
  r.reason = row.value("reason", std::string());
  r.index = row_number(row, "index", file);
  r.stagnant_fraction = row_number(row, "stagnant_fraction", file);
  r.core_height = row_number(row, "core_height_m", file);
  r.bed_height = row_number(row, "bed_height_m", file);
  r.orifice_velocity = row_number(row, "orifice_velocity_m_s", file);
  r.mean_bodies_in_hopper = row_number(row, "bodies_in_hopper", file);
  const double start = row_number(row, "window_start_s", file), end = row_number(row, "window_end_s", file);
  r.window = TimeWindow{start, end - start};
  r.cell_size = row_number(row, "cell_size_m", file);
  entry.frames = archived_row_count(row, "zones", "frames", file, 1e9);
  entry.report = std::move(r);
}

}  // namespace

nlohmann::json zone_archive_row(const std::optional<ZoneReport>& report, const std::string& unanswered,
                                const ZoneOptions& options) {
  nlohmann::json row;
  row["options"] = options_json(options);
  if (!report) {
    row["unanswered"] = unanswered;
    return row;
  }
  const ZoneReport& r = *report;
  const auto value = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  row["verdict"] = std::string(verdict_name(r.verdict));
  row["index"] = value(r.index);
  row["stagnant_fraction"] = value(r.stagnant_fraction);
  row["core_height_m"] = value(r.core_height);
  row["bed_height_m"] = value(r.bed_height);
  row["orifice_velocity_m_s"] = value(r.orifice_velocity);
  row["bodies_in_hopper"] = value(r.mean_bodies_in_hopper);
  row["window_start_s"] = value(r.window.start);
  row["window_end_s"] = value(r.window.end());
  row["frames"] = r.frame_times.size();
  row["cell_size_m"] = value(r.cell_size);
  row["reason"] = r.reason;
  return row;
}

ZoneTable build_zone_table(const std::filesystem::path& results_dir, const ZoneOptions& options) {
  const std::vector<std::filesystem::path> run_dirs = run_directories(results_dir);
  if (run_dirs.empty())
    throw InputError(results_dir, "holds no run directory (a subdirectory with run.json)");

  ZoneTable table;
  table.results_dir = results_dir;
  table.options = options;
  std::map<std::pair<std::string, int>, std::filesystem::path> seen;
  for (const auto& run_dir : run_dirs) {
    const ZoneRunInfo info = read_zone_run_info(run_dir);
    require_finished(info);
    ZoneTableEntry entry;
    entry.run_dir = run_dir;
    entry.design = info.design;
    entry.row = info.shape + (info.polyhedral() && info.contact_points == 1 ? " #1" : "");
    const auto [previous, inserted] = seen.try_emplace({entry.row, entry.design}, run_dir);
    if (!inserted) {
      throw InputError(run_dir, "is design " + std::to_string(entry.design) + ", " + entry.row + " like " +
                                    previous->second.string() + "; a table cell takes one run");
    }
    if (is_archived_run(run_dir)) {
      entry.archived = true;
      take_archived_row(read_archived_run(read_run_info(run_dir)).zones, options, run_dir, entry);
    } else {
      try {
        entry.report = analyse_zones(run_dir, info, options);
        entry.frames = entry.report->frame_times.size();
      } catch (const RequestError& error) {
        entry.unanswered = error.what();
      }
    }
    table.entries.push_back(std::move(entry));
  }
  for (const auto& entry : table.entries) {
    if (std::find(table.rows.begin(), table.rows.end(), entry.row) == table.rows.end()) {
      table.rows.push_back(entry.row);
    }
    if (std::find(table.designs.begin(), table.designs.end(), entry.design) == table.designs.end()) {
      table.designs.push_back(entry.design);
    }
  }
  std::sort(table.rows.begin(), table.rows.end(), [](const std::string& a, const std::string& b) {
    const std::size_t ra = zone_row_rank(a), rb = zone_row_rank(b);
    return ra != rb ? ra < rb : a < b;
  });
  std::sort(table.designs.begin(), table.designs.end());
  std::sort(table.entries.begin(), table.entries.end(), [](const ZoneTableEntry& a, const ZoneTableEntry& b) {
    const std::size_t ra = zone_row_rank(a.row), rb = zone_row_rank(b.row);
    if (ra != rb) return ra < rb;
    if (a.row != b.row) return a.row < b.row;
    return a.design < b.design;
  });
  return table;
}

std::string zone_table_markdown(const ZoneTable& table) {
  std::ostringstream md;
  md << "| shape |";
  for (int design : table.designs) md << " design " << design << " |";
  md << "\n|---|";
  for (std::size_t d = 0; d < table.designs.size(); ++d) md << "---|";
  md << '\n';
  std::vector<std::string> notes;
  for (const std::string& row : table.rows) {
    md << "| " << row << " |";
    for (int design : table.designs) {
      const auto entry =
          std::find_if(table.entries.begin(), table.entries.end(),
                       [&](const ZoneTableEntry& e) { return e.row == row && e.design == design; });
      if (entry == table.entries.end()) {
        md << " |";
      } else if (!entry->report) {
        notes.push_back(entry->run_dir.filename().string() + ": " + entry->unanswered);
        md << " n/a [" << notes.size() << "] |";
      } else {
        const ZoneReport& r = *entry->report;
        md << ' ' << short_verdict(r.verdict);
        if (r.verdict == FlowVerdict::kMassFlow || r.verdict == FlowVerdict::kCoreFlow) {
          md << ' ' << significant_text(r.index, 2) << ", "
             << significant_text(100.0 * r.stagnant_fraction, 2) << " %";
        }
        md << " |";
      }
    }
    md << '\n';
  }
  const ZoneOptions& o = table.options;
  md << "\nEach cell: verdict, mass-flow index (wall over centre-line downward velocity; mass flow at "
     << significant_text(o.mass_flow_threshold, 3)
     << " or more), stagnant share of the bed (mean speed below "
     << significant_text(100.0 * o.stagnant_fraction, 3) << " % of the orifice velocity). Window: "
     << (o.window_start ? shortest_text(*o.window_start) + " s" : std::string("orifice fully open + 0.5 s"))
     << " for " << shortest_text(o.window_length) << " s.\n";
  std::size_t archived = 0;
  for (const ZoneTableEntry& e : table.entries) archived += e.archived && e.report ? 1 : 0;
  if (archived > 0) {
    md << "\n"
       << archived << " of the cells are from archived runs: measured from their frames, with these "
       << "options, when they were archived.\n";
  }
  for (std::size_t n = 0; n < notes.size(); ++n) md << "\n[" << n + 1 << "] " << notes[n] << '\n';
  return md.str();
}

std::string zone_table_csv(const ZoneTable& table) {
  std::ostringstream csv;
  csv << "run,design,shape,verdict,index,stagnant_fraction,core_height_m,bed_height_m,orifice_velocity_m_s,"
         "bodies_in_hopper,window_start_s,window_end_s,frames,cell_size_m,reason\n";
  for (const ZoneTableEntry& e : table.entries) {
    csv << csv_field(e.run_dir.filename().string()) << ',' << e.design << ',' << csv_field(e.row) << ',';
    if (!e.report) {
      csv << "n/a,,,,,,,,,,," << csv_field(e.unanswered) << '\n';
      continue;
    }
    const ZoneReport& r = *e.report;
    csv << verdict_name(r.verdict) << ',' << number(r.index) << ',' << number(r.stagnant_fraction) << ','
        << number(r.core_height) << ',' << number(r.bed_height) << ',' << number(r.orifice_velocity) << ','
        << number(r.mean_bodies_in_hopper) << ',' << number(r.window.start) << ',' << number(r.window.end())
        << ',' << e.frames << ',' << number(r.cell_size) << ',' << csv_field(r.reason) << '\n';
  }
  return csv.str();
}

}  // namespace polydem
