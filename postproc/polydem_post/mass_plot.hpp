// Mass in the hopper against time as a PNG line chart, drawn by VTK's chart classes (vtkChartXY in a
// vtkContextView) in an off-screen render window: the study's discharge curves (the paper's Figs. 8, 9,
// 12, 14). Debian's ParaView build of VTK renders through X, so a display must exist (an Xvfb server will
// do); polydem-post plot starts one with xvfb-run when DISPLAY is not set.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace polydem {

struct MassCurve {
  std::string label;
  std::vector<double> time;  // s
  std::vector<double> mass;  // kg
  int colour = 0;            // index into the chart palette, so one shape has one colour in every chart
  bool dashed = false;
};

struct ChartSettings {
  std::string title;
  int width = 960;   // px
  int height = 640;  // px
};

// Renders and writes `png` (through a temporary file, renamed when complete). Throws RequestError when
// there is nothing to draw or the file cannot be written.
void write_mass_chart(const std::vector<MassCurve>& curves, const ChartSettings& settings,
                      const std::filesystem::path& png);

}  // namespace polydem
