#include "polydem_post/mass_plot.hpp"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <array>
#include <system_error>

#include "polydem_post/errors.hpp"
#include "polydem_post/vtk_error_capture.hpp"

namespace polydem {

namespace {

// Seven distinguishable colours (the shapes of the study), from the Okabe-Ito palette plus black.
constexpr std::array<std::array<unsigned char, 3>, 8> kPalette = {{{0, 0, 0},
                                                                   {230, 159, 0},
                                                                   {86, 180, 233},
                                                                   {0, 158, 115},
                                                                   {213, 94, 0},
                                                                   {0, 114, 178},
                                                                   {204, 121, 167},
                                                                   {240, 228, 66}}};

}  // namespace

void write_mass_chart(const std::vector<MassCurve>& curves, const ChartSettings& settings,
                      const std::filesystem::path& png) {
  if (curves.empty()) throw RequestError(png.string() + ": no curve to draw");
  vtkNew<vtkContextView> view;
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  view->GetRenderWindow()->SetSize(settings.width, settings.height);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetTitle(settings.title);
  chart->GetTitleProperties()->SetFontSize(16);
  chart->SetShowLegend(true);
  chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle("time (s)");
  chart->GetAxis(vtkAxis::LEFT)->SetTitle("mass in the hopper (kg)");
  chart->GetAxis(vtkAxis::LEFT)->SetMinimum(0.0);
  chart->GetAxis(vtkAxis::LEFT)->SetBehavior(vtkAxis::FIXED);
  double top = 0.0;
  std::vector<vtkSmartPointer<vtkTable>> tables;
  for (const MassCurve& curve : curves) {
    vtkNew<vtkDoubleArray> time, mass;
    time->SetName("time");
    mass->SetName(curve.label.c_str());
    for (std::size_t k = 0; k < curve.time.size(); ++k) {
      time->InsertNextValue(curve.time[k]);
      mass->InsertNextValue(curve.mass[k]);
      top = std::max(top, curve.mass[k]);
    }
    auto table = vtkSmartPointer<vtkTable>::New();
    table->AddColumn(time);
    table->AddColumn(mass);
    tables.push_back(table);
    vtkPlot* line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    const auto& c = kPalette[static_cast<std::size_t>(curve.colour) % kPalette.size()];
    line->SetColor(c[0], c[1], c[2], 255);
    line->SetWidth(2.0);
    line->SetLabel(curve.label);
    if (curve.dashed) line->GetPen()->SetLineType(vtkPen::DASH_LINE);
  }
  chart->GetAxis(vtkAxis::LEFT)->SetMaximum(top > 0.0 ? 1.05 * top : 1.0);

  view->GetRenderWindow()->Render();
  vtkNew<vtkWindowToImageFilter> image;
  image->SetInput(view->GetRenderWindow());
  image->ReadFrontBufferOff();
  image->Update();
  const std::filesystem::path partial = png.string() + ".tmp";
  vtkNew<vtkPNGWriter> writer;
  vtkNew<VtkErrorCapture> errors;
  writer->AddObserver(vtkCommand::ErrorEvent, errors);
  writer->SetFileName(partial.c_str());
  writer->SetInputConnection(image->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0 || errors->failed()) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw RequestError(png.string() + ": cannot be written" +
                       (errors->failed() ? " (" + errors->message() + ")" : ""));
  }
  std::filesystem::rename(partial, png);
}

}  // namespace polydem
