#include "zone_run_writer.hpp"

#include <fstream>
#include <initializer_list>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "polydem/output_contract.hpp"

namespace polydem::test {

namespace {

std::string exact(double value) {
  std::ostringstream text;
  text << std::setprecision(17) << value;
  return text.str();
}

}  // namespace

void write_disk_frame(const std::filesystem::path& file, double time, const std::vector<DiskBody>& bodies,
                      double gate_open_end) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> cells;
  vtkNew<vtkTypeInt64Array> id;
  id->SetName(std::string(contract::kId).c_str());
  const auto array = [](std::string_view name, int components) {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(std::string(name).c_str());
    a->SetNumberOfComponents(components);
    return a;
  };
  auto mass = array(contract::kMass, 1), radius = array(contract::kRadius, 1);
  auto bounding = array(contract::kBoundingRadius, 1), center = array(contract::kCenter, 3);
  auto velocity = array(contract::kVelocity, 3);
  for (const DiskBody& body : bodies) {
    for (int sub = 0; sub < body.points; ++sub) {
      const vtkIdType p =
          points->InsertNextPoint(body.center[0] + 0.001 * sub, body.center[1], body.center[2] - 0.001 * sub);
      cells->InsertNextCell(1, &p);
      id->InsertNextValue(body.id);
      mass->InsertNextValue(body.mass);
      radius->InsertNextValue(0.8 * body.bounding_radius);
      bounding->InsertNextValue(body.bounding_radius);
      center->InsertNextTuple(body.center.data());
      velocity->InsertNextTuple(body.velocity.data());
    }
  }
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->SetCells(VTK_VERTEX, cells);
  for (vtkAbstractArray* a :
       std::initializer_list<vtkAbstractArray*>{id, mass, radius, bounding, center, velocity}) {
    grid->GetPointData()->AddArray(a);
  }
  for (const auto& [name, value] :
       std::vector<std::pair<std::string_view, double>>{{contract::kFieldTime, time},
                                                        {contract::kFieldFormatVersion, 2.0},
                                                        {contract::kFieldProbeFloorZ, 0.0},
                                                        {contract::kFieldInitialMass, 1.0},
                                                        {contract::kFieldDischargedMass, 0.0},
                                                        {contract::kFieldGateOpenEnd, gate_open_end}}) {
    auto a = array(name, 1);
    a->InsertNextValue(value);
    grid->GetFieldData()->AddArray(a);
  }
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  if (writer->Write() != 1) throw std::runtime_error(file.string() + ": VTK could not write the frame");
}

void write_disk_frames(const std::filesystem::path& dir, int frame_count, const std::vector<DiskBody>& bodies,
                       double gate_open_end, int empty_from) {
  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (int f = 0; f < frame_count; ++f) {
    std::ostringstream name;
    name << "particles_" << std::setw(6) << std::setfill('0') << f << ".vtu";
    write_disk_frame(dir / name.str(), 0.05 * f,
                     empty_from >= 0 && f >= empty_from ? std::vector<DiskBody>{} : bodies, gate_open_end);
    pvd << "<DataSet timestep=\"" << exact(0.05 * f) << "\" part=\"0\" file=\"" << name.str() << "\"/>\n";
  }
  pvd << "</Collection>\n</VTKFile>\n";
  std::ofstream(dir / "run.pvd") << pvd.str();
}

void write_disk_run_json(const std::filesystem::path& dir, const DiskRunJson& json) {
  std::vector<std::pair<std::string, std::string>> scene = {
      {"hopper.design", "1"},
      {"particles.shape", "cls1"},
      {"polyhedra.contact_points", "2"},
      {"time.end_time", "2.2"},
      {"hopper.gate_open_start", "0.5"},
      {"hopper.gate_open_end", exact(json.gate_open_end)},
      {"hopper.width", "0.4"},
      {"hopper.depth", "0.2"},
      {"hopper.height", "1.0"},
      {"hopper.hopper_angle_deg", "0"},
      {"hopper.orifice_width", "0.15"},
      {"hopper.orifice_depth", "0.15"}};
  for (const auto& [key, value] : json.set) {
    bool replaced = false;
    for (auto& entry : scene) {
      if (entry.first == key) {
        entry.second = value;
        replaced = true;
      }
    }
    if (!replaced) scene.emplace_back(key, value);
  }
  std::ostringstream text;
  text << "{\"status\": \"" << json.status
       << "\", \"simulated_time_s\": 2.2, \"initial_mass_kg\": 1.0, \"scene\": {";
  const char* separator = "";
  for (const auto& [key, value] : scene) {
    if (key == json.omit) continue;
    text << separator << '"' << key << "\": \"" << value << '"';
    separator = ", ";
  }
  text << "}}\n";
  std::ofstream(dir / "run.json") << text.str();
}

void write_disk_archive(const std::filesystem::path& live, const std::filesystem::path& dir,
                        const nlohmann::json& zones, const nlohmann::json& heap) {
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(live / "run.json", dir / "run.json",
                             std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir / "hopper_mass.csv") << "time_s,mass_in_hopper_kg,bodies_in_hopper\n0,1,16\n";
  nlohmann::json archive = {{"archive_version", 1},
                            {"check",
                             {{"frames", 1},
                              {"tolerance_kg", 1e-9},
                              {"max_abs_dm_kg", 0.0},
                              {"unmatched_frames", 0},
                              {"body_count_mismatches", 0}}}};
  if (!zones.is_null()) archive["zones"] = zones;
  if (!heap.is_null()) archive["heap"] = heap;
  std::ofstream(dir / "archive.json") << archive.dump(2);
}

}  // namespace polydem::test
