// VTK's readers report a malformed file on stderr, several lines per input; at thousands of inputs per
// second that buries libFuzzer's own report. The harnesses turn VTK's messages off, as polydem-post's
// command line does: the entry points under test see failures through their own checks, not the console.
#pragma once

#include <vtkObject.h>

namespace polydem::fuzz {

inline void silence_vtk() {
  static const bool silenced = [] {
    vtkObject::GlobalWarningDisplayOff();
    return true;
  }();
  (void)silenced;
}

}  // namespace polydem::fuzz
