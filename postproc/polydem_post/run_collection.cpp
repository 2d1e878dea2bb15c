#include "polydem_post/run_collection.hpp"

#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>

#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/time_window.hpp"
#include "polydem_post/vtk_error_capture.hpp"

namespace polydem {

namespace {

// output_contract.hpp documents the parts in prose (particles part 0, walls part 1) but names no
// constant for them.
constexpr std::int64_t kParticlesPart = 0;

std::string required_attribute(const std::filesystem::path& pvd, vtkXMLDataElement* element, int index,
                               const char* name) {
  const char* value = element->GetAttribute(name);
  if (value == nullptr) {
    throw InputError(pvd, "DataSet " + std::to_string(index + 1) + " has no '" + name + "' attribute");
  }
  return value;
}

}  // namespace

RunCollection read_run_collection(const std::filesystem::path& run_dir) {
  RunCollection collection;
  collection.pvd = run_dir / contract::kPvdName;
  const std::filesystem::path& pvd = collection.pvd;
  if (!std::filesystem::is_directory(run_dir)) throw InputError(run_dir, "is not a directory");
  if (!std::filesystem::is_regular_file(pvd)) {
    throw InputError(pvd, "missing; a run directory holds the run.pvd the solver writes");
  }

  vtkNew<vtkXMLDataParser> parser;
  vtkNew<VtkErrorCapture> errors;
  parser->AddObserver(vtkCommand::ErrorEvent, errors);
  parser->SetFileName(pvd.c_str());
  if (parser->Parse() == 0 || errors->failed()) {
    throw InputError(pvd, "is not readable XML: " + (errors->failed() ? errors->message() : "parse failed"));
  }
  vtkXMLDataElement* root = parser->GetRootElement();
  const char* type = root != nullptr ? root->GetAttribute("type") : nullptr;
  if (root == nullptr || std::string_view(root->GetName()) != "VTKFile" || type == nullptr ||
      std::string_view(type) != "Collection") {
    throw InputError(pvd, "is not a VTK collection (expected <VTKFile type=\"Collection\">)");
  }
  vtkXMLDataElement* list = root->FindNestedElementWithName("Collection");
  if (list == nullptr) throw InputError(pvd, "has no <Collection> element");

  for (int i = 0; i < list->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* element = list->GetNestedElement(i);
    if (std::string_view(element->GetName()) != "DataSet") continue;
    const std::string time_text = required_attribute(pvd, element, i, "timestep");
    const std::string part_text = required_attribute(pvd, element, i, "part");
    const std::string file_text = required_attribute(pvd, element, i, "file");
    const auto time = parse_double(time_text);
    const auto part = parse_int64(part_text);
    if (!time)
      throw InputError(pvd,
                       "DataSet " + std::to_string(i + 1) + ": timestep '" + time_text + "' is not a number");
    if (!part)
      throw InputError(pvd,
                       "DataSet " + std::to_string(i + 1) + ": part '" + part_text + "' is not an integer");
    if (*part != kParticlesPart) continue;
    const std::filesystem::path file(file_text);
    collection.particle_frames.push_back(FrameEntry{*time, file.is_absolute() ? file : run_dir / file});
  }

  auto& frames = collection.particle_frames;
  if (frames.empty()) throw InputError(pvd, "lists no particle frames (DataSet part=\"0\")");
  std::stable_sort(frames.begin(), frames.end(),
                   [](const FrameEntry& a, const FrameEntry& b) { return a.time < b.time; });
  for (std::size_t i = 1; i < frames.size(); ++i) {
    if (same_time(frames[i - 1].time, frames[i].time)) {
      throw InputError(pvd, "lists two particle frames at t = " + shortest_text(frames[i].time) + " s (" +
                                frames[i - 1].file.filename().string() + " and " +
                                frames[i].file.filename().string() + ")");
    }
  }
  return collection;
}

}  // namespace polydem
