// The "process" record of run.json: who writes a run (pid, host, boot id, the start time of the process)
// so that a reader on the same machine can tell whether that process still runs. The solver writes the
// record and checks it on --resume; postproc's unfinished-run message reads it. The start time must be
// read the same way on both sides, so it is read here, header-only: postproc does not link the solver.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

namespace polydem {

// The first line of a file (empty when it cannot be read): /proc/sys/kernel/random/boot_id, a stat file.
inline std::string first_line_of(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  return line;
}

// Field 22 of a /proc/PID/stat file, the process's start time in clock ticks since boot; empty when there
// is no such process, or it has died and awaits reaping: a zombie, state Z or X, runs nothing, and where
// no init reaps orphans, as in some containers, a killed run's process stays one.
inline std::string process_start_ticks(const std::string& stat_file) {
  const std::string stat = first_line_of(stat_file);
  // The command name (field 2) is in parentheses and may hold spaces: count fields after its ')'.
  const std::size_t close = stat.rfind(')');
  if (close == std::string::npos) return "";
  std::istringstream fields(stat.substr(close + 1));
  std::string field;
  for (int k = 3; k <= 22 && fields >> field; ++k) {
    if (k == 3 && (field == "Z" || field == "X")) return "";
    if (k == 22) return field;
  }
  return "";
}

}  // namespace polydem
