// polydem-post: post-processing of polydem run directories and study results trees, one subcommand per
// analysis.
//
// Each command is a function taking its own arguments; adding one means adding a row to kCommands. Exit
// codes are the same for every command and for polydem-solve, so scripts can tell bad input (2) from a
// result that failed its own check (3) and from a bug (70).
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <vtkLogger.h>
#include <vtkOutputWindow.h>
#include <boost/program_options.hpp>

#include "command_line.hpp"
#include "heap_command.hpp"
#include "polydem/output_contract.hpp"
#include "polydem_post/archived_run.hpp"
#include "polydem_post/discharge.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/heap_profile.hpp"
#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/mass_csv.hpp"
#include "polydem_post/mass_plot.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/study_results.hpp"
#include "polydem_post/study_tables.hpp"
#include "polydem_post/zone_analysis.hpp"
#include "polydem_post/zone_run_info.hpp"
#include "polydem_post/zone_table.hpp"
#include "zones_command.hpp"

namespace po = boost::program_options;

namespace polydem {

namespace {

enum class ExitCode : int {
  kOk = 0,
  kBadInput = 2,      // bad usage, a missing or corrupt file, a request the data cannot answer
  kDisagreement = 3,  // the analysis ran, but its cross-check failed
  kInternal = 70,     // a bug in polydem-post
};

constexpr std::string_view kExitCodesHelp =
    "Exit status: 0 success; 2 bad usage, a missing or corrupt input file, or a request the data\n"
    "cannot answer (the message names the file, run or option); 3 the frames and mass.csv disagree\n"
    "beyond --tolerance; 70 internal error (a bug in polydem-post; please report it).\n";

struct Command {
  std::string_view name;
  std::string_view summary;
  ExitCode (*run)(const std::vector<std::string>& args);
};

void print_discharge_table(const HopperSeries& series, const MassCsv& csv, const MassCsvCheck& check) {
  std::printf("%12s %18s %16s %18s %12s\n", "time_s", "mass_in_hopper_kg", "bodies_in_hopper", "mass_csv_kg",
              "dm_kg");
  for (std::size_t frame = 0; frame < series.time.size(); ++frame) {
    std::printf("%12.6g %18.10g %16lld", series.time[frame], series.mass_in_hopper[frame],
                static_cast<long long>(series.bodies_in_hopper[frame]));
    if (const auto row = check.row_of_frame[frame]) {
      std::printf(" %18.10g %12.3g\n", csv.mass_in_hopper[*row],
                  series.mass_in_hopper[frame] - csv.mass_in_hopper[*row]);
    } else {
      std::printf(" %18s %12s\n", "(no row)", "-");
    }
  }
}

ExitCode run_discharge(const std::vector<std::string>& args) {
  po::options_description visible(
      "Usage: polydem-post discharge RUN_DIR [options]\n"
      "\n"
      "Mass in the hopper over time and the discharge rate, from the particle frames alone.\n"
      "Reads RUN_DIR/run.pvd and every particle frame it lists; per frame, sums the mass of the\n"
      "bodies not yet discharged (a body is discharged once its centre is below\n"
      "probe_floor_z - bounding_radius). The discharge rate is minus the least-squares slope of\n"
      "that mass over the fit window; the same window is fitted on RUN_DIR/mass.csv, and every frame\n"
      "is checked against the mass.csv row at its time. Prints a per-frame table (or writes --csv)\n"
      "and ends with one line starting \"design result:\".\n"
      "\n"
      "Options");
  auto option = visible.add_options();
  option("help,h", "show this help");
  option("window-start", po::value<double>()->value_name("S"),
         "start of the fit window, s (default: gate_open_end_time from the frames, when the orifice is "
         "fully open)");
  option("window-length", po::value<double>()->default_value(1.0)->value_name("S"),
         "length of the fit window, s");
  option("residual-time", po::value<double>()->value_name("S"),
         "time of the residual mass; must be a frame time (default: the last frame)");
  option(
      "csv", po::value<std::string>()->value_name("OUT.csv"),
      "write time_s,mass_in_hopper_kg,bodies_in_hopper per frame to OUT.csv instead of printing the table");
  option("tolerance", po::value<double>()->default_value(1e-9, "1e-9")->value_name("KG"),
         "largest accepted |frame mass - mass.csv mass|, kg");
  option("allow-unfinished",
         "read a run that did not finish (interrupted, failed or killed) up to its last frame, with a "
         "warning; without it such a run is refused (exit 2)");
  const po::variables_map vm = parse_command_line("discharge", visible, args, {"run-dir"});
  if (vm.count("help") != 0) {
    std::cout << visible << "\nExample:\n  polydem-post discharge runs/spheres --window-length 0.8\n\n"
              << kExitCodesHelp;
    return ExitCode::kOk;
  }
  if (vm.count("run-dir") == 0) throw RequestError("missing RUN_DIR (see polydem-post discharge --help)");

  const std::filesystem::path run_dir = vm["run-dir"].as<std::string>();
  DischargeOptions options;
  if (vm.count("window-start") != 0) options.window_start = vm["window-start"].as<double>();
  options.window_length = vm["window-length"].as<double>();
  if (vm.count("residual-time") != 0) options.residual_time = vm["residual-time"].as<double>();
  options.tolerance = vm["tolerance"].as<double>();

  if (!std::filesystem::is_directory(run_dir)) throw InputError(run_dir, "is not a directory");
  // mass.csv first: it is cheap to read, and a bad line should not wait for a pass over every frame.
  const MassCsv csv = read_mass_csv(run_dir / contract::kMassCsvName);
  const UnfinishedRun unfinished =
      vm.count("allow-unfinished") != 0 ? UnfinishedRun::kAllow : UnfinishedRun::kRefuse;
  const HopperSeries series = read_hopper_series(run_dir, unfinished);
  if (!series.unfinished.empty()) {
    std::cerr << "polydem-post discharge: warning: " << series.unfinished
              << "; the figures below cover only the frames it wrote\n";
  }
  const DischargeReport report = analyse_discharge(series, csv, options);

  if (vm.count("csv") != 0) {
    write_hopper_series_csv(series, vm["csv"].as<std::string>());
  } else {
    print_discharge_table(series, csv, report.check);
  }
  std::cout << discharge_result_line(report) << std::endl;
  if (!report.check.agrees()) {
    std::cerr << "polydem-post discharge: frames and " << csv.file.string()
              << " disagree (see the result line)\n";
    return ExitCode::kDisagreement;
  }
  return ExitCode::kOk;
}

// Parses `args` with one positional RESULTS_DIR; returns false after printing the help.
bool parse_study_options(const std::string& command, po::options_description& visible,
                         const std::vector<std::string>& args, po::variables_map& vm,
                         std::string_view example) {
  vm = parse_command_line(command, visible, args, {"results-dir"});
  if (vm.count("help") != 0) {
    std::cout << visible << "\nExample:\n  " << example << "\n\n" << kExitCodesHelp;
    return false;
  }
  if (vm.count("results-dir") == 0)
    throw RequestError("missing RESULTS_DIR (see polydem-post " + command + " --help)");
  return true;
}

// Every problem on its own line; the exit code says whether any is an input problem.
ExitCode report_problems(const std::string& command, const StudyTables& tables) {
  for (const std::string& p : tables.input_problems)
    std::cerr << "polydem-post " << command << ": " << p << '\n';
  for (const std::string& p : tables.disagreements)
    std::cerr << "polydem-post " << command << ": " << p << '\n';
  if (!tables.input_problems.empty()) return ExitCode::kBadInput;
  return tables.disagreements.empty() ? ExitCode::kOk : ExitCode::kDisagreement;
}

void add_table_options(po::options_description_easy_init option, const TableOptions& d) {
  option("tolerance", po::value<double>()->default_value(d.tolerance, "1e-9")->value_name("KG"),
         "largest accepted |frame mass - mass.csv mass| of any run, kg");
  option("window-offset", po::value<double>()->default_value(d.window_offset)->value_name("S"),
         "every rate window starts this long after the orifice is fully open, s");
  option("window-length", po::value<double>()->default_value(d.window_length)->value_name("S"),
         "rate window, s: designs 3, 4 and 6, and polyhedra in design 5 (paper 5.4: 2 s; 5.3: 'the first few "
         "seconds')");
  option("short-window-length", po::value<double>()->default_value(d.short_window_length)->value_name("S"),
         "rate window of spheres and clusters in design 5, s (paper 5.4: 1 s)");
  option(
      "horizon", po::value<double>()->default_value(d.horizon)->value_name("S"),
      "time of Table 4's residual mass, s (paper 5.2: 20 s); a run that stopped earlier on its flow stop or "
      "an empty hopper gives its residual there");
  option("steadiness-tau", po::value<double>()->default_value(d.steadiness.tau)->value_name("S"),
         "bin length of the steadiness table (relative Allan deviation of the discharged mass), s");
  option("allow-mixed-binaries", "accept runs made by different polydem-solve binaries");
}

TableOptions table_options(const po::variables_map& vm) {
  TableOptions o;
  o.tolerance = vm["tolerance"].as<double>();
  o.window_offset = vm["window-offset"].as<double>();
  o.window_length = vm["window-length"].as<double>();
  o.short_window_length = vm["short-window-length"].as<double>();
  o.horizon = vm["horizon"].as<double>();
  o.allow_mixed_binaries = vm.count("allow-mixed-binaries") != 0;
  o.steadiness.tau = vm["steadiness-tau"].as<double>();
  return o;
}

ExitCode run_tables(const std::vector<std::string>& args) {
  po::options_description visible(
      "Usage: polydem-post tables RESULTS_DIR [options]\n"
      "\n"
      "Tables 4, 5 and 6 of Hoehner et al. (2012) from a study results tree: RESULTS_DIR/<run>/ is one\n"
      "polydem-solve run directory per (design, shape, variant), identified by its run.json. Table 4:\n"
      "residual mass in % of the initial fill (designs 1-2) at --horizon, or at a flow stop or empty\n"
      "hopper before it. Tables 5 and 6: deviation in % of each shape's mass-flow rate from the sphere\n"
      "run of the same design (designs 3-4 and 5-6); a rate is minus the least-squares slope of the\n"
      "frames' mass in the hopper over its window, given with the fit's r^2. Every run's frames are\n"
      "checked against its mass.csv. A fourth table gives how steady each discharge is: the relative\n"
      "Allan deviation of the mass leaving the hopper in bins of --steadiness-tau over the rate window\n"
      "(from mass.csv; see postproc/DESIGN.md). Prints the tables as Markdown; --out also writes\n"
      "tables.md, table4.csv, table5.csv, table6.csv, steadiness.csv and runs.csv (one row per run).\n"
      "Nothing is written when a run is missing something: every problem is listed, naming the run.\n"
      "\n"
      "Options");
  auto option = visible.add_options();
  option("help,h", "show this help");
  option("out", po::value<std::string>()->value_name("DIR"),
         "also write the tables as Markdown and CSV into DIR");
  add_table_options(option, TableOptions{});
  po::variables_map vm;
  if (!parse_study_options("tables", visible, args, vm,
                           "polydem-post tables study/results/full --out study/results"))
    return ExitCode::kOk;
  const TableOptions options = table_options(vm);
  const StudyResults results = find_study_runs(vm["results-dir"].as<std::string>());
  const StudyTables tables = analyse_study(results, options);
  const ExitCode code = report_problems("tables", tables);
  if (code == ExitCode::kBadInput) return code;
  // A run without a steadiness figure is a note, not a problem: the paper's tables stand without it.
  for (const RunResult& r : tables.runs) {
    if (!r.steadiness_problem.empty())
      std::cerr << "polydem-post tables: note: " << r.run->name << ": no steadiness: " << r.steadiness_problem
                << '\n';
  }
  const std::string markdown = tables_markdown(tables, options);
  std::cout << markdown;
  if (vm.count("out") != 0 && code == ExitCode::kOk) {
    const std::filesystem::path out = vm["out"].as<std::string>();
    std::filesystem::create_directories(out);
    write_text_file(out / "tables.md", markdown);
    for (const TextFile& file : tables_csv(tables)) write_text_file(out / file.name, file.text);
  }
  return code;
}

// True when `program` is an executable file in one of the PATH directories.
bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (!dir.empty() && ::access((std::filesystem::path(dir) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

// Debian's VTK renders into an X window (its off-screen mode needs one too). Under xvfb-run the window
// lives on a virtual screen, so nothing appears on the user's display and no display is needed: run
// this command again there, once. Without xvfb-run, draw on DISPLAY if there is one.
void rerun_under_xvfb(const std::vector<std::string>& args) {
  if (std::getenv("POLYDEM_POST_UNDER_XVFB") != nullptr) return;
  const char* display = std::getenv("DISPLAY");
  if (!on_path("xvfb-run")) {
    if (display != nullptr && *display != '\0') return;
    throw RequestError(
        "plot renders through X: DISPLAY is not set and xvfb-run is not installed; install xvfb "
        "(apt-get install xvfb) or run under an X server");
  }
  // The path of this executable itself: /proc/self/exe would name xvfb-run's shell once it runs.
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  std::vector<std::string> words = {"xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", self, "plot"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  ::setenv("POLYDEM_POST_UNDER_XVFB", "1", 1);
  std::cout.flush();
  std::cerr.flush();
  ::execvp("xvfb-run", argv.data());
  throw RequestError(std::string("cannot start xvfb-run: ") + std::strerror(errno));
}

ExitCode run_plot(const std::vector<std::string>& args) {
  po::options_description visible(
      "Usage: polydem-post plot RESULTS_DIR [options]\n"
      "\n"
      "Mass in the hopper against time from every run's frames, as PNG charts drawn by VTK: one per\n"
      "design with every shape (mass_designN.png), and for design 1 also approach #1 (dashed) against\n"
      "#2 for PS1-3 (approaches_design1.png, the paper's Fig. 8). The runs are checked as for\n"
      "`tables`. Rendering needs X: the command reruns itself under xvfb-run (package xvfb) when it is\n"
      "installed, else it draws on DISPLAY.\n"
      "\n"
      "Options");
  auto option = visible.add_options();
  option("help,h", "show this help");
  option("out", po::value<std::string>()->value_name("DIR"),
         "where the PNGs go (default: RESULTS_DIR/plots)");
  option("width", po::value<int>()->default_value(960)->value_name("PX"), "chart width, pixels");
  option("height", po::value<int>()->default_value(640)->value_name("PX"), "chart height, pixels");
  add_table_options(option, TableOptions{});
  po::variables_map vm;
  if (!parse_study_options("plot", visible, args, vm,
                           "polydem-post plot study/results/full --out study/results"))
    return ExitCode::kOk;
  const int width = vm["width"].as<int>(), height = vm["height"].as<int>();
  if (width < 100 || height < 100 || width > 8000 || height > 8000)
    throw RequestError("--width and --height must be 100 to 8000 pixels");
  const TableOptions options = table_options(vm);
  const std::filesystem::path root = vm["results-dir"].as<std::string>();
  const StudyResults results = find_study_runs(root);
  const StudyTables tables = analyse_study(results, options);
  // A missing sphere run or a short window does not stop the curves; anything about a run's own data does.
  StudyTables checked = tables;
  std::erase_if(checked.input_problems, [](const std::string& p) {
    return p.rfind("design ", 0) == 0 || p.find("fit window") != std::string::npos;
  });
  const ExitCode code = report_problems("plot", checked);
  if (code == ExitCode::kBadInput) return code;
  rerun_under_xvfb(args);
  const std::filesystem::path out =
      vm.count("out") ? std::filesystem::path(vm["out"].as<std::string>()) : root / "plots";
  std::filesystem::create_directories(out);
  std::map<int, std::vector<MassCurve>> by_design;
  std::vector<MassCurve> approaches;
  for (const RunResult& r : tables.runs) {
    const HopperSeries series = read_run_series(r.run->dir, r.run->info);
    MassCurve curve{r.run->label(), series.time, series.mass_in_hopper, r.run->shape_rank(),
                    r.run->approach_one};
    if (r.run->info.design == 1 && r.run->polyhedron) approaches.push_back(curve);
    if (!r.run->approach_one) by_design[r.run->info.design].push_back(std::move(curve));
  }
  for (const auto& [design, curves] : by_design) {
    const std::string name = "mass_design" + std::to_string(design) + ".png";
    write_mass_chart(
        curves, ChartSettings{"Design " + std::to_string(design) + ": mass in the hopper", width, height},
        out / name);
    std::cout << (out / name).string() << '\n';
  }
  if (std::any_of(approaches.begin(), approaches.end(), [](const MassCurve& c) { return c.dashed; })) {
    write_mass_chart(approaches,
                     ChartSettings{"Design 1: contact points, approach #1 (dashed) and #2", width, height},
                     out / "approaches_design1.png");
    std::cout << (out / "approaches_design1.png").string() << '\n';
  }
  return code;
}

// The zones command keeps its own parser and messages (zones_command.hpp) and returns the shared codes.
ExitCode run_zones(const std::vector<std::string>& args) {
  return ExitCode{run_zones_command(args)};
}

// The heap command too (heap_command.hpp).
ExitCode run_heap(const std::vector<std::string>& args) {
  return ExitCode{run_heap_command(args)};
}

ExitCode run_archive(const std::vector<std::string>& args) {
  po::options_description visible(
      "Usage: polydem-post archive RUN_DIR OUT_DIR [options]\n"
      "\n"
      "Keeps a finished run without its frames and mass.csv, for a results tree that is committed or\n"
      "moved: checks the frames against mass.csv (as discharge does) and writes OUT_DIR/run.json (a copy),\n"
      "OUT_DIR/hopper_mass.csv (the mass in the hopper at every frame, written exactly) and\n"
      "OUT_DIR/archive.json (the check, the run's zones row measured now with the zone options below, and\n"
      "for a flat bottom its heap row with the default column width). `tables`, `plot`, `zones --table`\n"
      "(with the same zone options) and `heap --table` read such a directory as they read the run, with\n"
      "the same numbers. Refuses an unfinished run, a failed check, and an OUT_DIR that holds a run.\n"
      "See postproc/DESIGN.md (Archived runs).\n"
      "\n"
      "Options");
  auto option = visible.add_options();
  option("help,h", "show this help");
  option("tolerance", po::value<double>()->default_value(1e-9, "1e-9")->value_name("KG"),
         "largest accepted |frame mass - mass.csv mass|, kg");
  // The zones row is kept for these options only: give those the zones table will be made with.
  add_zone_analysis_options(option);
  const po::variables_map vm = parse_command_line("archive", visible, args, {"run-dir", "out-dir"});
  if (vm.count("help") != 0) {
    std::cout << visible
              << "\nExample:\n  polydem-post archive study/runs/full/d1-ps1 study/results/full/d1-ps1\n\n"
              << kExitCodesHelp;
    return ExitCode::kOk;
  }
  if (vm.count("run-dir") == 0 || vm.count("out-dir") == 0)
    throw RequestError("give RUN_DIR and OUT_DIR (see polydem-post archive --help)");
  const std::filesystem::path run_dir = vm["run-dir"].as<std::string>();
  const std::filesystem::path out_dir = vm["out-dir"].as<std::string>();
  if (!std::filesystem::is_directory(run_dir)) throw InputError(run_dir, "is not a directory");
  // What the zones and heap tables need of the frames, measured now: zones with the options given, the
  // heap with its defaults (the only ones heap --table accepts for an archived run).
  const ZoneRunInfo zone_info = read_zone_run_info(run_dir);
  const ZoneOptions zone_options = zone_analysis_options(vm);
  nlohmann::json zones;
  try {
    zones = zone_archive_row(analyse_zones(run_dir, zone_info, zone_options), "", zone_options);
  } catch (const RequestError& error) {
    zones = zone_archive_row(std::nullopt, error.what(), zone_options);
  }
  nlohmann::json heap;
  if (zone_info.hopper.hopper_angle_deg == 0.0) heap = heap_archive_row(analyse_heap(run_dir, zone_info, {}));
  const MassCsvCheck check = archive_run(run_dir, out_dir, vm["tolerance"].as<double>(), zones, heap);
  std::cout << "archive result: " << out_dir.string() << ": " << check.row_of_frame.size()
            << " frames, frames vs mass.csv max |dm| = " << significant_text(check.max_abs_dm, 3) << " kg\n";
  return ExitCode::kOk;
}

constexpr std::array kCommands = {
    Command{"discharge",
            "mass in the hopper over time, discharge rate, residual mass; checked against mass.csv",
            run_discharge},
    Command{"tables", "Tables 4, 5 and 6 of Hoehner et al. (2012) from a study results tree", run_tables},
    Command{"plot", "mass in the hopper against time, one PNG chart per design, from a results tree",
            run_plot},
    Command{"zones", "mass flow or core flow of a run (or --table over a results tree), from the frames",
            run_zones},
    Command{"heap", "drained angle of the bed left in a flat-bottom hopper (or --table over a results tree)",
            run_heap},
    Command{"archive", "keep a finished run without its frames: what tables, plot, zones and heap need",
            run_archive},
};

void print_general_help(std::ostream& out) {
  out << "Usage: polydem-post COMMAND RUN_DIR|RESULTS_DIR [options]\n"
         "       polydem-post COMMAND --help\n"
         "\n"
         "Post-processing of a polydem run directory (run.pvd, particles_NNNNNN.vtu, mass.csv, run.json)\n"
         "or of a study results tree (one run directory per design, shape and variant).\n"
         "\n"
         "Commands:\n";
  for (const Command& command : kCommands) {
    out << "  " << command.name << std::string(12 - command.name.size(), ' ') << command.summary << '\n';
  }
  out << '\n' << kExitCodesHelp;
}

int run(int argc, char** argv) {
  const std::vector<std::string> words(argv + 1, argv + argc);
  if (words.empty()) {
    print_general_help(std::cerr);
    return static_cast<int>(ExitCode::kBadInput);
  }
  const std::string& name = words.front();
  if (name == "-h" || name == "--help" || name == "help") {
    print_general_help(std::cout);
    return static_cast<int>(ExitCode::kOk);
  }
  for (const Command& command : kCommands) {
    if (command.name != name) continue;
    return report_input_errors(name, [&] {
      return static_cast<int>(command.run(std::vector<std::string>(words.begin() + 1, words.end())));
    });
  }
  std::cerr << "polydem-post: unknown command '" << name << "' (see polydem-post --help)\n";
  return static_cast<int>(ExitCode::kBadInput);
}

}  // namespace

}  // namespace polydem

int main(int argc, char** argv) {
  // Every VTK failure that matters reaches the user as one line from the library's exception; VTK's own
  // multi-line copies of it (and of errors it recovers from) would bury that line.
  vtkOutputWindow::GetInstance()->SetDisplayModeToNever();
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  try {
    return polydem::run(argc, argv);
  } catch (const std::exception& error) {
    // Anything else is a bug in polydem-post, not in the run directory.
    std::cerr << "polydem-post: internal error: " << error.what() << '\n';
    return static_cast<int>(polydem::ExitCode::kInternal);
  }
}
