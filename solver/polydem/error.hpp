// Errors that cross the library boundary. Each carries what a user needs to fix the problem: for input,
// the file, line and key; for a run that blew up, the body, the time and a suggested time step.
#pragma once

#include <stdexcept>
#include <string>

namespace polydem {

// Bad input: the scene, a mesh, a command-line override, an output directory. The CLI exits with 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Formats "file:line: key: message" leaving out the parts that are unknown (line 0, empty key).
std::string input_location(const std::string& file, int line, const std::string& key);

// The simulation became unphysical (NaN, runaway speed, excessive overlap). The CLI exits with 3.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace polydem
