#include "zones_command.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include <boost/program_options.hpp>

#include "command_line.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/zone_analysis.hpp"
#include "polydem_post/zone_output.hpp"
#include "polydem_post/zone_run_info.hpp"
#include "polydem_post/zone_table.hpp"

namespace po = boost::program_options;

namespace polydem {

namespace {

constexpr int kOk = 0;
constexpr int kBadInput = 2;  // bad usage, bad or unfinished input, a request the data cannot answer

constexpr const char* kUsage =
    "Usage: polydem-post zones RUN_DIR [options]\n"
    "       polydem-post zones --table RESULTS_DIR [--csv OUT.csv] [--markdown OUT.md] [options]\n"
    "\n"
    "Flow zones of a hopper run: mass flow or core (funnel) flow, from the particle frames.\n"
    "The downward velocity of the bodies is averaged over a time window (default: 0.5 s after the\n"
    "orifice is fully open, for 1 s) on square cells in x-z, each over the whole depth. Per cell row\n"
    "(height band) the mass-flow index is the mean downward velocity of the bodies next to the side\n"
    "walls over that on the centre line; pooled over the bed, an index of at least 0.3 is mass flow\n"
    "(Ketterhagen et al. 2009, after Johanson), below it core flow. Also reported: the stagnant share of\n"
    "the bed (mean speed below 1 % of the orifice velocity), the height up to which the flow is confined\n"
    "to a core, and the orifice velocity. A hopper with too few bodies gets \"not enough bodies\", not a\n"
    "verdict; a bed that does not move through the orifice gets \"no flow\". See postproc/DESIGN.md "
    "(Zones).\n"
    "\n"
    "Writes OUT (default RUN_DIR/zones): zone_grid.vti (velocity, zone, band_index per cell),\n"
    "bands.csv, zones.json, and the window's frames with a per-particle `zone` array (zones.pvd; zone\n"
    "-1 outside the grid, 0 empty cell, 1 stagnant, 2 flowing). Prints the band table and one line\n"
    "starting \"zones result:\".\n"
    "\n"
    "Options";

constexpr const char* kExitCodes =
    "Exit status: 0 a verdict (mass flow, core flow, no flow); 2 bad usage, a missing, corrupt or\n"
    "unfinished run, a window the frames do not cover, or not enough bodies for a verdict.\n";

// Through std::cout (not printf), so that a caller that redirects std::cout gets every line.
void print_bands(const ZoneReport& report) {
  char line[160];
  std::snprintf(line, sizeof line, "%9s %9s %11s %13s %12s %14s %8s\n", "z_low_m", "z_high_m", "wall_bodies",
                "centre_bodies", "wall_vdown", "centre_vdown", "index");
  std::cout << line;
  for (const ZoneBand& band : report.bands) {
    if (band.wall_occupancy == 0.0 && band.centre_occupancy == 0.0) continue;
    std::snprintf(line, sizeof line, "%9.4g %9.4g %11.4g %13.4g %12.4g %14.4g %8s\n", band.z_low, band.z_high,
                  band.wall_occupancy, band.centre_occupancy, band.wall_downward_velocity,
                  band.centre_downward_velocity,
                  band.evaluated ? significant_text(band.index, 3).c_str() : "-");
    std::cout << line;
  }
}

int run(const std::vector<std::string>& args) {
  po::options_description visible(kUsage);
  auto option = visible.add_options();
  option("help,h", "show this help");
  option("table", po::value<std::string>()->value_name("RESULTS_DIR"),
         "the table over a study results tree (one run directory per subdirectory) instead of one run");
  add_zone_analysis_options(option);
  option("3d", "also write zone_grid_3d.vti, cubic cells in x, y, z");
  option("out", po::value<std::string>()->value_name("DIR"), "output directory (default RUN_DIR/zones)");
  option("no-frames", "do not write the frame copies with the zone array");
  option("allow-unfinished",
         "analyse a run that did not finish (interrupted, failed or killed) over the frames it wrote, with a "
         "warning; without it such a run is refused (exit 2). Not with --table: a study table takes finished "
         "runs only");
  option("csv", po::value<std::string>()->value_name("OUT.csv"), "with --table: write the table as CSV");
  option("markdown", po::value<std::string>()->value_name("OUT.md"),
         "with --table: write the Markdown table to a file instead of printing it");
  const po::variables_map vm = parse_command_line("zones", visible, args, {"run-dir"});
  if (vm.count("help") != 0) {
    std::cout << visible
              << "\nExamples:\n  polydem-post zones runs/d1-sphere\n"
                 "  polydem-post zones --table study/results --csv zones.csv --markdown zones.md\n\n"
              << kExitCodes;
    return kOk;
  }

  ZoneOptions options = zone_analysis_options(vm);
  options.grid_3d = vm.count("3d") != 0;

  const bool table_mode = vm.count("table") != 0;
  if (table_mode == (vm.count("run-dir") != 0)) {
    throw RequestError("give either RUN_DIR or --table RESULTS_DIR (see polydem-post zones --help)");
  }
  if (table_mode) {
    for (const char* single : {"out", "no-frames", "3d", "allow-unfinished"}) {
      if (vm.count(single) != 0)
        throw RequestError(std::string("--") + single + " applies to one run, not --table");
    }
    const ZoneTable table = build_zone_table(vm["table"].as<std::string>(), options);
    const std::string markdown = zone_table_markdown(table);
    if (vm.count("csv") != 0) write_text_file(vm["csv"].as<std::string>(), zone_table_csv(table));
    if (vm.count("markdown") != 0) {
      write_text_file(vm["markdown"].as<std::string>(), markdown);
    } else {
      std::cout << markdown;
    }
    for (const ZoneTableEntry& entry : table.entries) {
      if (!entry.report)
        std::cerr << "polydem-post zones: " << entry.run_dir.string() << ": " << entry.unanswered << '\n';
    }
    return kOk;
  }
  for (const char* tabular : {"csv", "markdown"}) {
    if (vm.count(tabular) != 0) throw RequestError(std::string("--") + tabular + " applies to --table");
  }

  const std::filesystem::path run_dir = vm["run-dir"].as<std::string>();
  if (!std::filesystem::is_directory(run_dir)) throw InputError(run_dir, "is not a directory");
  const ZoneRunInfo info = read_zone_run_info(run_dir);
  if (vm.count("allow-unfinished") == 0) {
    require_finished(info);
  } else if (info.status != "finished") {
    options.unfinished = UnfinishedRun::kAllow;
    std::cerr << "polydem-post zones: warning: " << info.run_json.string() << " says status '" << info.status
              << "': the run did not finish; the verdict covers the frames it wrote\n";
  }
  const ZoneReport report = analyse_zones(run_dir, info, options);
  print_bands(report);
  std::cout << zones_result_line(report) << std::endl;
  if (report.verdict == FlowVerdict::kNotEnoughBodies) {
    std::cerr << "polydem-post zones: " << run_dir.string()
              << ": not enough bodies for a verdict: " << report.reason << "; nothing written\n";
    return kBadInput;
  }
  const std::filesystem::path out =
      vm.count("out") != 0 ? std::filesystem::path(vm["out"].as<std::string>()) : run_dir / "zones";
  ZoneOutputOptions output;
  output.frames = vm.count("no-frames") == 0;
  write_zone_outputs(report, out, output);
  return kOk;
}

}  // namespace

void add_zone_analysis_options(po::options_description_easy_init option) {
  option("window-start", po::value<double>()->value_name("S"),
         "start of the time window, s (default: gate_open_end_time from the frames + 0.5 s)");
  option("window-length", po::value<double>()->default_value(1.0)->value_name("S"),
         "length of the window, s");
  option("cell-size", po::value<double>()->value_name("M"),
         "side of a grid cell, m (default: the median bounding diameter in the run's first frame)");
  option("wall-band", po::value<double>()->value_name("M"),
         "width of the wall band and of the centre-line band, m (default: the cell size)");
  option("min-occupancy", po::value<double>()->default_value(1.0)->value_name("N"),
         "bodies per frame a cell or band needs to count");
  option("threshold", po::value<double>()->default_value(0.3)->value_name("X"),
         "mass-flow index at or above which the verdict is mass flow");
  option("stagnant-fraction", po::value<double>()->default_value(0.01)->value_name("F"),
         "a cell is stagnant when its mean speed is below F x the orifice velocity");
  option("no-flow-speed", po::value<double>()->default_value(0.01)->value_name("M/S"),
         "an orifice velocity below this is no flow, m/s");
  option("min-bodies", po::value<double>()->default_value(100.0)->value_name("N"),
         "mean bodies in the hopper per frame needed for a verdict");
}

ZoneOptions zone_analysis_options(const po::variables_map& vm) {
  ZoneOptions options;
  if (vm.count("window-start") != 0) options.window_start = vm["window-start"].as<double>();
  options.window_length = vm["window-length"].as<double>();
  if (vm.count("cell-size") != 0) options.cell_size = vm["cell-size"].as<double>();
  if (vm.count("wall-band") != 0) options.wall_band = vm["wall-band"].as<double>();
  options.min_occupancy = vm["min-occupancy"].as<double>();
  options.mass_flow_threshold = vm["threshold"].as<double>();
  options.stagnant_fraction = vm["stagnant-fraction"].as<double>();
  options.no_flow_speed = vm["no-flow-speed"].as<double>();
  options.min_bodies = vm["min-bodies"].as<double>();
  return options;
}

int run_zones_command(const std::vector<std::string>& args) {
  return report_input_errors("zones", [&] { return run(args); });
}

}  // namespace polydem
