#include "synthetic_run.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "polydem/output_contract.hpp"

namespace polydem {

namespace {

std::string frame_name(std::string_view prefix, std::size_t index) {
  std::ostringstream name;
  name << prefix << std::setw(6) << std::setfill('0') << index << ".vtu";
  return name.str();
}

std::string exact(double value) {
  std::ostringstream text;
  text << std::setprecision(17) << value;
  return text.str();
}

void write_grid(const std::filesystem::path& file, vtkUnstructuredGrid* grid) {
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(grid);
  // Appended raw with LZ4, the mode toolchain.md recommends to the solver's writer.
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToLZ4();
  if (writer->Write() != 1) throw std::runtime_error("test setup: cannot write " + file.string());
}

vtkSmartPointer<vtkDoubleArray> double_array(std::string_view name, int components) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(std::string(name).c_str());
  array->SetNumberOfComponents(components);
  return array;
}

}  // namespace

ScratchDir::ScratchDir() {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() /
          ("polydem_post_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

void write_particle_frame(const std::filesystem::path& file, const SyntheticFrame& frame,
                          const SyntheticRunSettings& settings) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> cells;
  vtkNew<vtkTypeInt64Array> id;
  id->SetName(std::string(contract::kId).c_str());
  vtkNew<vtkTypeInt32Array> template_index;
  template_index->SetName(std::string(contract::kTemplate).c_str());
  auto mass = double_array(contract::kMass, 1);
  auto radius = double_array(contract::kRadius, 1);
  auto bounding_radius = double_array(contract::kBoundingRadius, 1);
  auto center = double_array(contract::kCenter, 3);
  auto velocity = double_array(contract::kVelocity, 3);
  auto vertical_velocity = double_array(contract::kVerticalVelocity, 1);
  auto angular_velocity = double_array(contract::kAngularVelocity, 3);
  auto force = double_array(contract::kForce, 3);

  for (const SyntheticBody& body : frame.bodies) {
    const double body_x = 0.1 * static_cast<double>(body.id);
    for (int sub = 0; sub < body.points; ++sub) {
      // Sub-spheres spread around the centre, as a cluster's would be.
      const double offset = 0.25 * body.bounding_radius * static_cast<double>(sub);
      const vtkIdType point = points->InsertNextPoint(body_x + offset, 0.0, body.center_z - offset);
      cells->InsertNextCell(1, &point);
      id->InsertNextValue(body.id);
      template_index->InsertNextValue(body.points > 1 ? 1 : 0);
      mass->InsertNextValue(body.mass);
      radius->InsertNextValue(body.bounding_radius / std::max(1, body.points));
      bounding_radius->InsertNextValue(body.bounding_radius);
      center->InsertNextTuple3(body_x, 0.0, body.center_z);
      velocity->InsertNextTuple3(0.0, 0.0, -1.0);
      vertical_velocity->InsertNextValue(-1.0);
      angular_velocity->InsertNextTuple3(0.0, 0.0, 0.0);
      force->InsertNextTuple3(0.0, 0.0, 0.0);
    }
  }

  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->SetCells(VTK_VERTEX, cells);
  for (vtkAbstractArray* array :
       std::initializer_list<vtkAbstractArray*>{id, template_index, mass, radius, bounding_radius, center,
                                                velocity, vertical_velocity, angular_velocity, force}) {
    if (settings.omitted_point_arrays.count(array->GetName()) == 0) grid->GetPointData()->AddArray(array);
  }

  const auto add_field = [&](std::string_view name, double value) {
    if (settings.omitted_field_arrays.count(std::string(name)) != 0) return;
    auto array = double_array(name, 1);
    array->InsertNextValue(value);
    grid->GetFieldData()->AddArray(array);
  };
  add_field(contract::kFieldTime, frame.time);
  if (settings.format_version_as_int32) {
    vtkNew<vtkTypeInt32Array> version;
    version->SetName(std::string(contract::kFieldFormatVersion).c_str());
    version->InsertNextValue(settings.format_version);
    grid->GetFieldData()->AddArray(version);
  } else {
    add_field(contract::kFieldFormatVersion, settings.format_version);
  }
  add_field(contract::kFieldProbeFloorZ, settings.probe_floor_z);
  add_field(contract::kFieldInitialMass, settings.initial_mass);
  double discharged = 0.0;
  for (const SyntheticBody& body : frame.bodies) {
    if (body.center_z < settings.probe_floor_z - body.bounding_radius) discharged += body.mass;
  }
  add_field(contract::kFieldDischargedMass, discharged);
  add_field(contract::kFieldGateOpenEnd, settings.gate_open_end_time);
  write_grid(file, grid);
}

namespace {

void write_wall_frame(const std::filesystem::path& file) {
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(-1.0, -1.0, 0.0);
  points->InsertNextPoint(1.0, -1.0, 0.0);
  points->InsertNextPoint(0.0, 1.0, 0.0);
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  const vtkIdType triangle[3] = {0, 1, 2};
  grid->InsertNextCell(VTK_TRIANGLE, 3, triangle);
  vtkNew<vtkIntArray> wall_id;
  wall_id->SetName(std::string(contract::kWallId).c_str());
  wall_id->InsertNextValue(0);
  grid->GetCellData()->AddArray(wall_id);
  write_grid(file, grid);
}

}  // namespace

void write_frames(const std::filesystem::path& run_dir, const std::vector<SyntheticFrame>& frames,
                  const SyntheticRunSettings& settings) {
  std::filesystem::create_directories(run_dir);
  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string particles = frame_name(contract::kParticlesPrefix, i);
    const std::string walls = frame_name(contract::kWallsPrefix, i);
    write_particle_frame(run_dir / particles, frames[i], settings);
    write_wall_frame(run_dir / walls);
    pvd << "    <DataSet timestep=\"" << exact(frames[i].time) << "\" part=\"0\" file=\"" << particles
        << "\"/>\n    <DataSet timestep=\"" << exact(frames[i].time) << "\" part=\"1\" file=\"" << walls
        << "\"/>\n";
  }
  pvd << "  </Collection>\n</VTKFile>\n";
  write_text(run_dir / contract::kPvdName, pvd.str());
}

void write_mass_csv(const std::filesystem::path& run_dir, const std::vector<MassCsvRow>& rows) {
  std::ostringstream csv;
  csv << contract::kMassCsvHeader << '\n';
  for (const MassCsvRow& row : rows) {
    csv << exact(row.time) << ',' << exact(row.mass_in_hopper) << ',' << exact(row.discharged_mass) << ','
        << row.bodies_in_hopper << ',' << row.bodies_discharged << '\n';
  }
  write_text(run_dir / contract::kMassCsvName, csv.str());
}

MassCsvRow expected_row(const SyntheticFrame& frame, const SyntheticRunSettings& settings) {
  MassCsvRow row;
  row.time = frame.time;
  for (const SyntheticBody& body : frame.bodies) {
    if (body.center_z < settings.probe_floor_z - body.bounding_radius) continue;
    row.mass_in_hopper += body.mass;
    ++row.bodies_in_hopper;
  }
  // The solver books masses in whole nanograms, so its discharged mass is never below zero; this sum of
  // doubles can exceed the initial mass by a rounding error, which the mass.csv reader rightly refuses.
  row.discharged_mass = std::max(0.0, settings.initial_mass - row.mass_in_hopper);
  return row;
}

std::vector<SyntheticFrame> LinearDischarge::frames() const {
  const int open_frame = static_cast<int>(settings.gate_open_end_time / frame_dt + 0.5);
  const double below = settings.probe_floor_z - 0.5;
  std::vector<SyntheticFrame> result;
  for (int k = 0; k < frame_count; ++k) {
    SyntheticFrame frame;
    frame.time = k * frame_dt;
    const int discharged = std::max(0, k - open_frame);
    for (int i = 0; i < bodies; ++i) {
      // Body i left the hopper at frame open_frame + i + 1; three frames later the sink removes it.
      const int left_at = open_frame + i + 1;
      if (i < discharged && k >= left_at + 3) continue;
      SyntheticBody body;
      body.id = 1000 + i;
      body.mass = body_mass;
      body.bounding_radius = 0.01;
      body.center_z = i < discharged ? below : settings.probe_floor_z + 0.1 + 0.02 * i;
      body.points = points_per_body;
      frame.bodies.push_back(body);
    }
    result.push_back(frame);
  }
  return result;
}

void write_linear_discharge_run(const std::filesystem::path& run_dir, const LinearDischarge& run) {
  LinearDischarge filled = run;
  filled.settings.initial_mass = run.bodies * run.body_mass;
  const std::vector<SyntheticFrame> frames = filled.frames();
  write_frames(run_dir, frames, filled.settings);
  std::vector<MassCsvRow> rows;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const MassCsvRow row = expected_row(frames[k], filled.settings);
    rows.push_back(row);
    if (k + 1 == frames.size()) break;
    // The solver records between frames too; halfway, the mass is halfway (the flow is steady).
    const MassCsvRow next = expected_row(frames[k + 1], filled.settings);
    MassCsvRow middle = row;
    middle.time = 0.5 * (row.time + next.time);
    middle.mass_in_hopper = 0.5 * (row.mass_in_hopper + next.mass_in_hopper);
    middle.discharged_mass = std::max(0.0, filled.settings.initial_mass - middle.mass_in_hopper);
    rows.push_back(middle);
  }
  write_mass_csv(run_dir, rows);
}

void write_run_json(const std::filesystem::path& run_dir, const SyntheticRunJson& run) {
  std::filesystem::create_directories(run_dir);
  std::ostringstream j;
  j << std::setprecision(17) << "{\n  \"run_json_version\": 2,\n  \"polydem_version\": \"0.1.0\",\n"
    << "  \"status\": \"" << run.status << "\",\n"
    << "  \"provenance\": {\"input_hash\": \"0123456789abcdef\", \"binary_hash\": \"" << run.binary_hash
    << "\"},\n  \"threads\": 1,\n  \"simulated_time_s\": " << run.simulated_time << ",\n"
    << "  \"wall_seconds\": " << run.wall_seconds << ",\n  \"initial_mass_kg\": " << run.initial_mass
    << ",\n  \"stop\": {\"enabled\": true";
  if (run.status != "running")
    j << ", \"reason\": \"" << run.stop_reason << "\", \"time_s\": " << run.simulated_time;
  j << "},\n  \"scene\": {\"time.end_time\": " << run.end_time << ", \"hopper.design\": " << run.design
    << ", \"particles.shape\": \"" << run.shape << "\", \"polyhedra.contact_points\": \""
    << run.contact_points << "\", \"hopper.gate_open_start\": " << run.gate_open_start
    << ", \"hopper.gate_open_end\": " << run.gate_open_end << "}\n}\n";
  write_text(run_dir / contract::kRunJsonName, j.str());
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream stream(file);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream stream(file);
  stream << text;
  if (!stream) throw std::runtime_error("test setup: cannot write " + file.string());
}

}  // namespace polydem
