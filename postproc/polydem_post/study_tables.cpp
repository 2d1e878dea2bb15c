#include "polydem_post/study_tables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "polydem/output_contract.hpp"
#include "polydem_post/archived_run.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/mass_csv.hpp"
#include "polydem_post/number_text.hpp"

namespace polydem {

namespace {

struct Table {
  int number;
  std::vector<int> designs;
};
const Table kTables[] = {{4, {1, 2}}, {5, {3, 4}}, {6, {5, 6}}};

std::string g(double value, int digits) {
  return significant_text(value, digits);
}

// Index of the frame at `time`, if there is one.
std::optional<std::size_t> frame_at(const HopperSeries& series, double time) {
  for (std::size_t k = 0; k < series.time.size(); ++k) {
    if (same_time(series.time[k], time)) return k;
  }
  return std::nullopt;
}

std::optional<RunResult> analyse_run(const StudyRun& run, const TableOptions& options,
                                     std::vector<std::string>& problems,
                                     std::vector<std::string>& disagreements) {
  const RunInfo& info = run.info;
  const std::string who = run.name + " (design " + std::to_string(info.design) + ", " + run.label() + ")";
  if (!info.finished()) {
    problems.push_back(who + ": " + info.file.string() + " says status '" + info.status +
                       "': the run has not finished (still running, killed or failed); rerun it");
    return std::nullopt;
  }
  RunResult result;
  result.run = &run;
  HopperSeries series;
  MassCsv csv;
  try {
    if (is_archived_run(run.dir)) {
      // Kept without frames and mass.csv (archived_run.hpp): the series they gave, and their check as
      // it was made then.
      ArchivedRun archived = read_archived_run(info);
      series = std::move(archived.series);
      csv = series_as_mass_record(series);
      result.check = archived.check;
      result.check.tolerance = options.tolerance;  // the recorded max |dm| against today's bound
      result.archived = true;
    } else {
      csv = read_mass_csv(run.dir / contract::kMassCsvName);
      series = read_hopper_series(run.dir);
      result.check = check_against_mass_csv(series, csv, options.tolerance);
    }
  } catch (const InputError& error) {
    problems.push_back(who + ": " + error.what());
    return std::nullopt;
  }
  if (series.time.empty()) {
    problems.push_back(who + ": the run has no frames");
    return std::nullopt;
  }
  if (!result.check.agrees()) {
    disagreements.push_back(
        who + ": frames and mass.csv disagree: max |dm| = " + g(result.check.max_abs_dm, 3) +
        " kg at t = " + g(result.check.time_of_max_abs_dm, 6) + " s (tolerance " + g(options.tolerance, 3) +
        " kg), " + std::to_string(result.check.unmatched_frames) + " frames without a mass.csv row, " +
        std::to_string(result.check.body_count_mismatches) + " with another body count");
  }
  result.frames = series.time.size();
  result.initial_mass = series.initial_mass;

  // Table 4's residual: at the horizon, or at the end of a run that stopped (flow stop, empty hopper)
  // before it; a run that merely reached its end time earlier cannot say what was left at the horizon.
  std::size_t residual = series.time.size() - 1;
  if (series.time.back() >= options.horizon - kTimeTolerance) {
    if (const auto k = frame_at(series, options.horizon)) {
      residual = *k;
    } else {
      problems.push_back(who + ": no frame at the Table 4 time " + shortest_text(options.horizon) + " s");
    }
  } else if (info.design <= 2 && info.stop_reason == "end_time") {
    problems.push_back(who + ": stopped at t = " + g(series.time.back(), 6) +
                       " s (its time.end_time), before the Table 4 time of " +
                       shortest_text(options.horizon) + " s; run it longer or pass --horizon");
  }
  result.residual_time = series.time[residual];
  result.residual_mass = series.mass_in_hopper[residual];

  const TimeWindow window{series.gate_open_end_time + options.window_offset, window_length_for(run, options)};
  try {
    result.fit = fit_line(series.time, series.mass_in_hopper, window, "frames");
    result.window = window;
    try {
      result.steadiness = discharge_steadiness(csv, window, series.initial_mass, options.steadiness);
    } catch (const RequestError& error) {
      // Only the steadiness table lacks this cell; the paper's tables do not need it.
      result.steadiness_problem = error.what();
    }
  } catch (const RequestError& error) {
    result.steadiness_problem = std::string("no rate window: ") + error.what();
    // Tables 5 and 6 need the rate; for the flat-bottom designs it is only reported.
    if (info.design >= 3)
      problems.push_back(who + ": " + error.what() + " (the run stopped: " + info.stop_reason + ")");
  }
  return result;
}

const RunResult* find(const StudyTables& tables, int design, const std::string& label) {
  for (const RunResult& r : tables.runs) {
    if (r.run->info.design == design && r.run->label() == label) return &r;
  }
  return nullptr;
}

// Row labels of the runs in these designs, in study order.
std::vector<std::string> labels(const StudyTables& tables, const std::vector<int>& designs) {
  std::vector<std::pair<std::pair<int, bool>, std::string>> order;
  for (const RunResult& r : tables.runs) {
    if (std::find(designs.begin(), designs.end(), r.run->info.design) == designs.end()) continue;
    const auto key = std::make_pair(std::make_pair(r.run->shape_rank(), r.run->approach_one), r.run->label());
    if (std::find(order.begin(), order.end(), key) == order.end()) order.push_back(key);
  }
  std::sort(order.begin(), order.end());
  std::vector<std::string> out;
  for (const auto& item : order) out.push_back(item.second);
  return out;
}

std::vector<int> designs_present(const StudyTables& tables, const Table& table) {
  std::vector<int> out;
  for (int d : table.designs) {
    if (std::any_of(tables.runs.begin(), tables.runs.end(),
                    [&](const RunResult& r) { return r.run->info.design == d; }))
      out.push_back(d);
  }
  return out;
}

std::string residual_cell(const RunResult& r) {
  const std::string& reason = r.run->info.stop_reason;
  std::string when = g(r.residual_time, 4) + " s";
  if (reason == "flow_stopped" && r.residual_time == r.run->info.simulated_time)
    when = "flow stopped at " + when;
  if (reason == "hopper_empty" && r.residual_time == r.run->info.simulated_time) when = "empty at " + when;
  return g(r.residual_percent(), 3) + " % (" + when + ")";
}

std::string fit_text(const RunResult& r) {
  return std::isnan(r.fit->r_squared) ? "r² n/a" : "r² " + g(r.fit->r_squared, 4);
}

std::string percent_text(double value) {
  std::string text = g(value, 3);
  if (value > 0.0) text = "+" + text;
  return text + " %";
}

std::string csv_number(double value) {
  return std::isfinite(value) ? shortest_text(value) : "";
}

// The Markdown header of a table with one column per design.
void header_rows(std::ostringstream& md, const std::vector<int>& designs) {
  md << "| shape |";
  for (int d : designs) md << " design " << d << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < designs.size(); ++k) md << "---|";
  md << "\n";
}

// Three decimals: the figures lie between 0 and about 1, and a round-off of 1e-16 should read as 0.
std::string fixed3(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", value);
  return text;
}

// Every design with a run, ascending: the steadiness table spans them all.
std::vector<int> all_designs(const StudyTables& tables) {
  std::set<int> designs;
  for (const RunResult& r : tables.runs) designs.insert(r.run->info.design);
  return {designs.begin(), designs.end()};
}

std::string steadiness_markdown(const StudyTables& tables, const TableOptions& options) {
  std::ostringstream md;
  const SteadinessOptions& s = options.steadiness;
  md << "## Steadiness of the discharge: relative Allan deviation of the discharged mass at tau = "
     << shortest_text(s.tau) << " s\n\n";
  const std::vector<int> designs = all_designs(tables);
  if (designs.empty()) {
    md << "(no runs)\n\n";
    return md.str();
  }
  header_rows(md, designs);
  for (const std::string& label : labels(tables, designs)) {
    md << "| " << label << " |";
    for (int d : designs) {
      const RunResult* r = find(tables, d, label);
      if (r == nullptr) {
        md << " — |";
      } else if (!r->steadiness) {
        md << " (n/a) |";
      } else {
        md << " " << fixed3(r->steadiness->allan_relative) << " (counting "
           << fixed3(r->steadiness->counting_level()) << ") |";
      }
    }
    md << "\n";
  }
  md << "\nFrom mass.csv: the mass leaving the hopper in bins of " << shortest_text(s.tau)
     << " s over each run's rate window (as in Tables 4-6), cut where the hopper holds less than "
     << shortest_text(100.0 * s.floor_fraction)
     << " % of its fill: sqrt(sum (D[k+1] - D[k])² / 2(K - 1)) over the mean bin mass D. 0 is a straight "
        "line; \"counting\" is the value for whole bodies leaving at random times, 1/sqrt(bodies per "
        "bin). (n/a): fewer than "
     << s.min_bins << " bins before the cut, or a record too coarse for tau (`tables` prints why).\n\n";
  return md.str();
}

}  // namespace

double window_length_for(const StudyRun& run, const TableOptions& options) {
  const bool round = run.info.shape == "sphere" || run.info.shape.rfind("cls", 0) == 0;
  return run.info.design == 5 && round ? options.short_window_length : options.window_length;
}

StudyTables analyse_study(const StudyResults& results, const TableOptions& options) {
  if (!(options.window_length > 0.0) || !(options.short_window_length > 0.0))
    throw RequestError("window lengths must be positive numbers of seconds");
  if (!(options.tolerance >= 0.0)) throw RequestError("the tolerance must be zero or more kg");
  StudyTables tables;
  for (const StudyRun& run : results.runs) {
    if (auto r = analyse_run(run, options, tables.input_problems, tables.disagreements))
      tables.runs.push_back(std::move(*r));
  }
  // Tables 5 and 6 compare with the sphere run of the same design.
  std::set<int> designs;
  for (const StudyRun& run : results.runs) designs.insert(run.info.design);
  for (int d : designs) {
    if (d < 3) continue;
    const bool sphere = std::any_of(results.runs.begin(), results.runs.end(), [&](const StudyRun& r) {
      return r.info.design == d && r.info.shape == "sphere";
    });
    if (sphere) continue;
    std::string found;
    for (const StudyRun& r : results.runs) {
      if (r.info.design == d) found += (found.empty() ? "" : ", ") + r.name;
    }
    tables.input_problems.push_back("design " + std::to_string(d) +
                                    ": no sphere run to compare with (runs of design " + std::to_string(d) +
                                    ": " + found + ")");
  }
  // A deviation is relative to the sphere's rate: a sphere run that discharged nothing in its window gives
  // no reference (the deviation would be infinite or undefined), which is a window the data cannot answer.
  for (const RunResult& r : tables.runs) {
    if (r.run->info.design < 3 || r.run->info.shape != "sphere" || !r.fit || r.rate() > 0.0) continue;
    tables.input_problems.push_back(
        r.run->name + " (design " + std::to_string(r.run->info.design) +
        ", sphere): no discharge in its rate window " + shortest_text(r.window->start) + "-" +
        shortest_text(r.window->start + r.window->length) + " s (rate " + g(r.rate(), 3) +
        " kg/s), so the deviations of design " + std::to_string(r.run->info.design) +
        " have no reference; move the window (--window-offset, --window-length, --short-window-length)");
  }
  // Runs from different binaries are not one study.
  std::map<std::string, std::vector<std::string>> by_binary;
  for (const StudyRun& run : results.runs) by_binary[run.info.binary_hash].push_back(run.name);
  if (by_binary.size() > 1 && !options.allow_mixed_binaries) {
    std::string groups;
    for (const auto& [hash, names] : by_binary) {
      groups += (groups.empty() ? "" : "; ") + (hash.empty() ? std::string("(no binary hash)") : hash) + ": ";
      for (std::size_t k = 0; k < names.size(); ++k) groups += (k ? ", " : "") + names[k];
    }
    tables.input_problems.push_back(results.root.string() + ": the runs come from " +
                                    std::to_string(by_binary.size()) + " different polydem-solve binaries (" +
                                    groups + "); rerun the older ones, or pass --allow-mixed-binaries");
  }
  return tables;
}

std::string tables_markdown(const StudyTables& tables, const TableOptions& options) {
  std::ostringstream md;
  for (const Table& table : kTables) {
    const std::vector<int> designs = designs_present(tables, table);
    md << "## Table " << table.number << ": ";
    if (table.number == 4) {
      md << "residual mass in % of the initial fill at t = " << shortest_text(options.horizon)
         << " s, or where the run stopped before\n\n";
    } else {
      md << "deviation of the mass-flow rate from the sphere run, in %\n\n";
    }
    if (designs.empty()) {
      md << "(no runs of designs " << table.designs.front() << "-" << table.designs.back() << ")\n\n";
      continue;
    }
    header_rows(md, designs);
    for (const std::string& label : labels(tables, designs)) {
      md << "| " << label << " |";
      for (int d : designs) {
        const RunResult* r = find(tables, d, label);
        const RunResult* sphere = find(tables, d, "sphere");
        if (r == nullptr) {
          md << " — |";
        } else if (table.number == 4) {
          md << " " << residual_cell(*r) << " |";
        } else if (!r->fit) {
          md << " (no rate) |";
        } else if (r == sphere) {
          md << " " << g(r->rate(), 4) << " kg/s (" << fit_text(*r) << ") |";
        } else if (sphere == nullptr || !sphere->fit) {
          md << " " << g(r->rate(), 4) << " kg/s (" << fit_text(*r) << "; no sphere rate) |";
        } else {
          md << " " << percent_text(100.0 * (r->rate() / sphere->rate() - 1.0)) << " (" << g(r->rate(), 4)
             << " kg/s, " << fit_text(*r) << ") |";
        }
      }
      md << "\n";
    }
    if (table.number == 4) {
      md << "\nFrom the frames: the mass of the bodies not yet discharged over the initial fill.\n\n";
    } else {
      md << "\nRate: minus the least-squares slope of the frames' mass in the hopper over a window from "
         << shortest_text(options.window_offset) << " s after the orifice is fully open, "
         << shortest_text(options.window_length) << " s long";
      if (std::find(designs.begin(), designs.end(), 5) != designs.end())
        md << " (" << shortest_text(options.short_window_length)
           << " s for spheres and clusters in design 5)";
      md << "; the sphere row gives its rate, the others their deviation from it, each with the fit's "
            "r².\n\n";
    }
  }
  md << steadiness_markdown(tables, options);
  std::size_t archived = 0;
  for (const RunResult& r : tables.runs) archived += r.archived ? 1 : 0;
  if (archived > 0) {
    md << archived << " of the " << tables.runs.size()
       << " runs are archived (kept without frames and mass.csv): their numbers come from the mass in "
          "the hopper at every frame, kept in hopper_mass.csv, the steadiness from the same series "
          "(its bin edges are frame times), and their frames were checked against mass.csv when they "
          "were archived.\n";
  }
  return md.str();
}

std::vector<TextFile> tables_csv(const StudyTables& tables) {
  std::vector<TextFile> files;
  for (const Table& table : kTables) {
    const std::vector<int> designs = designs_present(tables, table);
    std::ostringstream csv;
    csv << "shape";
    for (int d : designs) {
      const std::string p = ",design" + std::to_string(d) + "_";
      if (table.number == 4) {
        csv << p << "residual_percent" << p << "residual_time_s" << p << "stop_reason";
      } else {
        csv << p << "deviation_percent" << p << "rate_kg_per_s" << p << "r_squared" << p << "window_start_s"
            << p << "window_length_s";
      }
    }
    csv << "\n";
    for (const std::string& label : labels(tables, designs)) {
      csv << label;
      for (int d : designs) {
        const RunResult* r = find(tables, d, label);
        const RunResult* sphere = find(tables, d, "sphere");
        if (table.number == 4) {
          if (r == nullptr) {
            csv << ",,,";
          } else {
            csv << "," << csv_number(r->residual_percent()) << "," << csv_number(r->residual_time) << ","
                << r->run->info.stop_reason;
          }
        } else if (r == nullptr || !r->fit) {
          csv << ",,,,,";
        } else {
          const bool deviation = sphere != nullptr && sphere->fit && r != sphere;
          csv << "," << (deviation ? csv_number(100.0 * (r->rate() / sphere->rate() - 1.0)) : "") << ","
              << csv_number(r->rate()) << "," << csv_number(r->fit->r_squared) << ","
              << csv_number(r->window->start) << "," << csv_number(r->window->length);
        }
      }
      csv << "\n";
    }
    files.push_back({"table" + std::to_string(table.number) + ".csv", csv.str()});
  }
  std::ostringstream steady;
  const std::vector<int> designs = all_designs(tables);
  steady << "shape";
  for (int d : designs) {
    const std::string p = ",design" + std::to_string(d) + "_";
    steady << p << "allan_relative" << p << "counting_level" << p << "bins" << p << "tau_s" << p
           << "window_start_s" << p << "window_length_s";
  }
  steady << "\n";
  for (const std::string& label : labels(tables, designs)) {
    steady << label;
    for (int d : designs) {
      const RunResult* r = find(tables, d, label);
      if (r == nullptr || !r->steadiness) {
        steady << ",,,,,,";
        continue;
      }
      const Steadiness& s = *r->steadiness;
      steady << "," << csv_number(s.allan_relative) << "," << csv_number(s.counting_level()) << "," << s.bins
             << "," << csv_number(s.tau) << "," << csv_number(s.window.start) << ","
             << csv_number(s.window.length);
    }
    steady << "\n";
  }
  files.push_back({"steadiness.csv", steady.str()});
  std::ostringstream runs;
  runs << "run,design,shape,approach,status,stop_reason,stop_time_s,initial_mass_kg,residual_time_s,residual_"
          "kg,"
          "residual_percent,rate_kg_per_s,rate_r_squared,rate_rms_residual_kg,window_start_s,window_length_s,"
          "frames,frames_vs_mass_csv_max_dm_kg,wall_seconds,threads,binary_hash\n";
  for (const RunResult& r : tables.runs) {
    const RunInfo& info = r.run->info;
    runs << r.run->name << "," << info.design << "," << info.shape << ","
         << (r.run->polyhedron ? (r.run->approach_one ? "1" : "2") : "") << "," << info.status << ","
         << info.stop_reason << "," << csv_number(info.simulated_time) << "," << csv_number(r.initial_mass)
         << "," << csv_number(r.residual_time) << "," << csv_number(r.residual_mass) << ","
         << csv_number(r.residual_percent()) << ",";
    if (r.fit) {
      runs << csv_number(r.rate()) << "," << csv_number(r.fit->r_squared) << ","
           << csv_number(r.fit->rms_residual) << "," << csv_number(r.window->start) << ","
           << csv_number(r.window->length);
    } else {
      runs << ",,,,";
    }
    runs << "," << r.frames << "," << csv_number(r.check.max_abs_dm) << "," << csv_number(info.wall_seconds)
         << "," << info.threads << "," << info.binary_hash << "\n";
  }
  files.push_back({"runs.csv", runs.str()});
  return files;
}

}  // namespace polydem
