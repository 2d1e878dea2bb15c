#include "heap_command.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <boost/program_options.hpp>

#include "command_line.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/heap_profile.hpp"
#include "polydem_post/zone_run_info.hpp"

namespace po = boost::program_options;

namespace polydem {

namespace {

constexpr int kOk = 0;

constexpr const char* kUsage =
    "Usage: polydem-post heap RUN_DIR [--time T] [--csv PROFILE.csv] [options]\n"
    "       polydem-post heap RUN_DIR --series [--from S] [--csv SERIES.csv] [options]\n"
    "       polydem-post heap --table RESULTS_DIR [--csv OUT.csv] [--markdown OUT.md] [options]\n"
    "\n"
    "The heap left in a flat-bottom hopper and the angle of its surface (the drained angle of repose),\n"
    "from one particle frame (default: the last). The bodies still in the hopper are sorted into vertical\n"
    "columns laid from the walls inwards; a column's surface is its highest body top above the orifice\n"
    "plane. Per row of columns at one x, the median over the columns at least the wall clearance from the\n"
    "front and back walls (which hold a heap up) is the profile. On each side of the orifice the angle\n"
    "is atan of the least-squares slope of that profile from the orifice edge outwards, leaving out the\n"
    "row against the side wall and rows with no body; it needs three rows. Sloped hoppers are refused.\n"
    "See postproc/DESIGN.md (Heap).\n"
    "\n"
    "Options";

void print_profile(const HeapReport& report) {
  char line[120];
  std::snprintf(line, sizeof line, "%5s %12s %10s %7s\n", "side", "distance_m", "height_m", "fitted");
  std::cout << line;
  for (const HeapSide* side : {&report.minus_x, &report.plus_x}) {
    for (std::size_t r = 0; r < side->distance.size(); ++r) {
      std::snprintf(line, sizeof line, "%5s %12.4g %10.4g %7s\n", side->sign < 0 ? "-x" : "+x",
                    side->distance[r], side->height[r], side->fitted[r] ? "yes" : "no");
      std::cout << line;
    }
  }
}

int run(const std::vector<std::string>& args) {
  po::options_description visible(kUsage);
  auto option = visible.add_options();
  option("help,h", "show this help");
  option("table", po::value<std::string>()->value_name("RESULTS_DIR"),
         "every flat-bottom run of a study results tree, at its last frame, instead of one run");
  option("time", po::value<double>()->value_name("S"), "the frame's time, s (default: the last frame)");
  option("series",
         "every frame (from --from on) instead of one: a table of the angles over time, to see when "
         "the heap stops changing (with --csv, written there)");
  option("from", po::value<double>()->default_value(0.0)->value_name("S"),
         "with --series: the first frame's time, s");
  option("column-width", po::value<double>()->value_name("M"),
         "side of a column, m (default: the median bounding diameter of the bodies in the hopper)");
  option("wall-clearance", po::value<double>()->value_name("M"),
         "columns nearer than this to the front or back wall are left out of the profile, m (default: one "
         "column width)");
  option("csv", po::value<std::string>()->value_name("OUT.csv"),
         "write the profile (one run) or the table (--table) as CSV");
  option("markdown", po::value<std::string>()->value_name("OUT.md"),
         "with --table: write the Markdown table to a file instead of printing it");
  option("allow-unfinished",
         "measure a run that did not finish, at a frame it wrote, with a warning (not with --table)");
  const po::variables_map vm = parse_command_line("heap", visible, args, {"run-dir"});
  if (vm.count("help") != 0) {
    std::cout
        << visible
        << "\nExamples:\n  polydem-post heap runs/d1-ps3\n"
           "  polydem-post heap --table study/results --markdown heap.md --csv heap.csv\n\n"
           "Exit status: 0 a report (a side that cannot be measured says why); 2 bad usage, a missing,\n"
           "corrupt or unfinished run, a sloped hopper, or a time that is not a frame time.\n";
    return kOk;
  }
  HeapOptions options;
  if (vm.count("time") != 0) options.time = vm["time"].as<double>();
  if (vm.count("column-width") != 0) options.column_width = vm["column-width"].as<double>();
  if (vm.count("wall-clearance") != 0) options.wall_clearance = vm["wall-clearance"].as<double>();

  const bool table_mode = vm.count("table") != 0;
  if (table_mode == (vm.count("run-dir") != 0)) {
    throw RequestError("give either RUN_DIR or --table RESULTS_DIR (see polydem-post heap --help)");
  }
  if (table_mode) {
    for (const char* single : {"time", "series", "allow-unfinished"}) {
      if (vm.count(single) != 0)
        throw RequestError(std::string("--") + single + " applies to one run, not --table");
    }
    std::vector<std::filesystem::path> skipped;
    const auto entries = build_heap_table(vm["table"].as<std::string>(), options, skipped);
    const std::string markdown = heap_table_markdown(entries);
    if (vm.count("csv") != 0) write_text_file(vm["csv"].as<std::string>(), heap_table_csv(entries));
    if (vm.count("markdown") != 0) {
      write_text_file(vm["markdown"].as<std::string>(), markdown);
    } else {
      std::cout << markdown;
    }
    if (!skipped.empty()) {
      std::cerr << "polydem-post heap: " << skipped.size() << " run" << (skipped.size() == 1 ? "" : "s")
                << " of sloped designs left out\n";
    }
    return kOk;
  }
  if (vm.count("markdown") != 0) throw RequestError("--markdown applies to --table");
  if (vm.count("series") == 0 && !vm["from"].defaulted()) throw RequestError("--from applies to --series");

  const std::filesystem::path run_dir = vm["run-dir"].as<std::string>();
  if (!std::filesystem::is_directory(run_dir)) throw InputError(run_dir, "is not a directory");
  const ZoneRunInfo info = read_zone_run_info(run_dir);
  if (vm.count("allow-unfinished") == 0) {
    require_finished(info);
  } else if (info.status != "finished") {
    options.unfinished = UnfinishedRun::kAllow;
    std::cerr << "polydem-post heap: warning: " << info.run_json.string() << " says status '" << info.status
              << "': the run did not finish; this is its bed at a frame it wrote, not its final one\n";
  }
  if (vm.count("series") != 0) {
    if (vm.count("time") != 0) throw RequestError("--time and --series: give one");
    const auto series = analyse_heap_series(run_dir, info, options, vm["from"].as<double>());
    const std::string csv = heap_series_csv(series);
    if (vm.count("csv") != 0) {
      write_text_file(vm["csv"].as<std::string>(), csv);
    } else {
      std::cout << csv;
    }
    std::cout << heap_result_line(series.back()) << std::endl;
    return kOk;
  }
  const HeapReport report = analyse_heap(run_dir, info, options);
  print_profile(report);
  std::cout << heap_result_line(report) << std::endl;
  if (vm.count("csv") != 0) write_text_file(vm["csv"].as<std::string>(), heap_profile_csv(report));
  return kOk;
}

}  // namespace

int run_heap_command(const std::vector<std::string>& args) {
  return report_input_errors("heap", [&] { return run(args); });
}

}  // namespace polydem
