// polydem-post-zones: `polydem-post zones` as an executable of its own, for the tests here, until the
// zones row is in polydem-post's command table. Same VTK quieting and exit codes as polydem-post.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <vtkLogger.h>
#include <vtkOutputWindow.h>

#include "zones_command.hpp"

int main(int argc, char** argv) {
  vtkOutputWindow::GetInstance()->SetDisplayModeToNever();
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  try {
    return polydem::run_zones_command(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& error) {
    std::cerr << "polydem-post zones: internal error: " << error.what() << '\n';
    return 70;
  }
}
