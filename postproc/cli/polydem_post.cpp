// polydem-post: post-processing of polydem run directories, one subcommand per analysis.
//
// Each command is a function taking its own arguments; adding one (tables 4-6, flow zones) means
// adding a row to kCommands. Exit codes are the same for every command, so scripts can tell a broken
// run directory (2) from a result that failed its own check (3).
#include <array>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <vtkLogger.h>
#include <vtkOutputWindow.h>
#include <boost/program_options.hpp>

#include "polydem/output_contract.hpp"
#include "polydem_post/discharge.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/mass_csv.hpp"
#include "polydem_post/number_text.hpp"

namespace po = boost::program_options;

namespace polydem {

namespace {

enum class ExitCode : int {
  kOk = 0,
  kUsage = 1,         // bad options, or a request the data cannot answer
  kBadInput = 2,      // missing or corrupt file in the run directory
  kDisagreement = 3,  // the analysis ran, but its cross-check failed
};

constexpr std::string_view kExitCodesHelp =
    "Exit status: 0 success; 1 bad usage or a request the run cannot answer; 2 missing or corrupt\n"
    "input file (the message names it); 3 the frames and mass.csv disagree beyond --tolerance.\n";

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
  po::options_description hidden;
  hidden.add_options()("run-dir", po::value<std::string>());
  po::options_description all;
  all.add(visible).add(hidden);
  po::positional_options_description positional;
  positional.add("run-dir", 1);

  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
    po::notify(vm);
  } catch (const po::error& error) {
    throw RequestError(std::string(error.what()) + " (see polydem-post discharge --help)");
  }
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
  const HopperSeries series = read_hopper_series(run_dir);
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

constexpr std::array kCommands = {
    Command{"discharge",
            "mass in the hopper over time, discharge rate, residual mass; checked against mass.csv",
            run_discharge},
};

void print_general_help(std::ostream& out) {
  out << "Usage: polydem-post COMMAND RUN_DIR [options]\n"
         "       polydem-post COMMAND --help\n"
         "\n"
         "Post-processing of a polydem run directory (run.pvd, particles_NNNNNN.vtu, mass.csv).\n"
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
    return static_cast<int>(ExitCode::kUsage);
  }
  const std::string& name = words.front();
  if (name == "-h" || name == "--help" || name == "help") {
    print_general_help(std::cout);
    return static_cast<int>(ExitCode::kOk);
  }
  for (const Command& command : kCommands) {
    if (command.name != name) continue;
    const std::string prefix = "polydem-post " + name + ": ";
    try {
      return static_cast<int>(command.run(std::vector<std::string>(words.begin() + 1, words.end())));
    } catch (const InputError& error) {
      std::cerr << prefix << error.what() << '\n';
      return static_cast<int>(ExitCode::kBadInput);
    } catch (const RequestError& error) {
      std::cerr << prefix << error.what() << '\n';
      return static_cast<int>(ExitCode::kUsage);
    }
  }
  std::cerr << "polydem-post: unknown command '" << name << "' (see polydem-post --help)\n";
  return static_cast<int>(ExitCode::kUsage);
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
    return 70;
  }
}
