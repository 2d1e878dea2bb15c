#include "polydem_post/zone_output.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include <unistd.h>

#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkStringArray.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <nlohmann/json.hpp>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/text_file.hpp"

namespace polydem {

namespace {

constexpr const char* kSummaryName = "zones.json";

template <typename Writer>
void write_vtk(const std::filesystem::path& file, Writer* writer) {
  writer->SetFileName(file.c_str());
  // The solver's mode (appended raw, LZ4), so the copies cost what the originals do.
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToLZ4();
  if (writer->Write() != 1) throw RequestError(file.string() + ": VTK writer failed");
}

vtkSmartPointer<vtkDoubleArray> cell_array(const char* name, int components, std::size_t cells) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(static_cast<vtkIdType>(cells));
  return array;
}

void add_field(vtkFieldData* fields, const char* name, double value) {
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->InsertNextValue(value);
  fields->AddArray(array);
}

void write_grid(const ZoneReport& report, const ZoneGrid& grid, const std::filesystem::path& file) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(grid.nx + 1, grid.ny + 1, grid.nz + 1);
  const auto spacing = grid.spacing();
  image->SetSpacing(spacing[0], spacing[1], spacing[2]);
  // In the frames' coordinates, so the grid lies over the particles in ParaView.
  image->SetOrigin(grid.origin[0], grid.origin[1], report.probe_floor_z + grid.origin[2]);
  const std::size_t cells = grid.size();
  auto velocity = cell_array("velocity", 3, cells);
  auto downward = cell_array("downward_velocity", 1, cells);
  auto speed = cell_array("speed", 1, cells);
  auto occupancy = cell_array("occupancy", 1, cells);
  auto mass = cell_array("mass", 1, cells);
  auto band_index = cell_array("band_index", 1, cells);
  vtkNew<vtkIntArray> zone;
  zone->SetName(kZoneArray);
  zone->SetNumberOfTuples(static_cast<vtkIdType>(cells));
  for (int k = 0; k < grid.nz; ++k) {
    for (int j = 0; j < grid.ny; ++j) {
      for (int i = 0; i < grid.nx; ++i) {
        const std::size_t c = grid.index(i, j, k);
        const auto id = static_cast<vtkIdType>(c);
        const auto& u = grid.velocity[c];
        velocity->SetTuple(id, u.data());
        downward->SetValue(id, -u[2]);
        speed->SetValue(id, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
        occupancy->SetValue(id, grid.occupancy[c]);
        mass->SetValue(id, grid.mass[c]);
        band_index->SetValue(id, report.bands[static_cast<std::size_t>(k)].index);
        zone->SetValue(id, static_cast<int>(grid.zone[c]));
      }
    }
  }
  vtkCellData* data = image->GetCellData();
  for (vtkDataArray* array : {static_cast<vtkDataArray*>(velocity), static_cast<vtkDataArray*>(downward),
                              static_cast<vtkDataArray*>(speed), static_cast<vtkDataArray*>(occupancy),
                              static_cast<vtkDataArray*>(mass), static_cast<vtkDataArray*>(band_index),
                              static_cast<vtkDataArray*>(zone)}) {
    data->AddArray(array);
  }
  data->SetActiveScalars(kZoneArray);
  vtkFieldData* fields = image->GetFieldData();
  vtkNew<vtkStringArray> verdict;
  verdict->SetName("verdict");
  verdict->InsertNextValue(std::string(verdict_name(report.verdict)));
  fields->AddArray(verdict);
  add_field(fields, "index", report.index);
  add_field(fields, "mass_flow_threshold", report.options.mass_flow_threshold);
  add_field(fields, "stagnant_fraction", report.stagnant_fraction);
  add_field(fields, "stagnant_speed", report.stagnant_speed);
  add_field(fields, "orifice_velocity", report.orifice_velocity);
  add_field(fields, "core_height", report.core_height);
  add_field(fields, "bed_height", report.bed_height);
  add_field(fields, "window_start", report.window.start);
  add_field(fields, "window_end", report.window.end());
  add_field(fields, "cell_size", report.cell_size);
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  write_vtk(file, writer.Get());
}

std::string csv_number(double value) {
  return std::isfinite(value) ? shortest_text(value) : "";
}

void write_bands(const ZoneReport& report, const std::filesystem::path& file) {
  std::ostringstream csv;
  csv << "z_low_m,z_high_m,wall_bodies_per_frame,centre_bodies_per_frame,wall_downward_velocity_m_s,"
         "centre_downward_velocity_m_s,evaluated,index\n";
  for (const ZoneBand& band : report.bands) {
    csv << csv_number(band.z_low) << ',' << csv_number(band.z_high) << ',' << csv_number(band.wall_occupancy)
        << ',' << csv_number(band.centre_occupancy) << ',' << csv_number(band.wall_downward_velocity) << ','
        << csv_number(band.centre_downward_velocity) << ',' << (band.evaluated ? 1 : 0) << ','
        << csv_number(band.index) << '\n';
  }
  write_text_file(file, csv.str());
}

nlohmann::json json_number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

void write_summary(const ZoneReport& report, const std::filesystem::path& file) {
  const ZoneOptions& o = report.options;
  nlohmann::json json = {
      {"run_dir", report.run_dir.string()},
      {"verdict", std::string(verdict_name(report.verdict))},
      {"reason", report.reason},
      {"index", json_number(report.index)},
      {"stagnant_fraction", json_number(report.stagnant_fraction)},
      {"core_height_m", json_number(report.core_height)},
      {"bed_height_m", json_number(report.bed_height)},
      {"orifice_velocity_m_s", json_number(report.orifice_velocity)},
      {"orifice_bodies_per_frame", json_number(report.orifice_occupancy)},
      {"bodies_in_hopper_per_frame", json_number(report.mean_bodies_in_hopper)},
      {"stagnant_speed_m_s", json_number(report.stagnant_speed)},
      {"window",
       {{"start_s", report.window.start},
        {"end_s", report.window.end()},
        {"frames", report.frame_times.size()}}},
      {"cell_size_m", report.cell_size},
      {"wall_band_m", report.wall_band},
      {"thresholds",
       {{"mass_flow_index", o.mass_flow_threshold},
        {"stagnant_fraction_of_orifice_velocity", o.stagnant_fraction},
        {"no_flow_speed_m_s", o.no_flow_speed},
        {"min_occupancy_bodies_per_frame", o.min_occupancy},
        {"min_bodies", o.min_bodies}}},
  };
  write_text_file(file, json.dump(2) + "\n");
}

void write_frame_copies(const ZoneReport& report, const std::filesystem::path& dir,
                        const std::filesystem::path& final_dir) {
  std::ostringstream pvd;
  pvd.precision(17);
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  const std::filesystem::path final_abs = std::filesystem::absolute(final_dir).lexically_normal();
  for (std::size_t f = 0; f < report.frame_files.size(); ++f) {
    const std::filesystem::path& source = report.frame_files[f];
    ZoneFrame frame = read_zone_frame(source);
    vtkUnstructuredGrid* grid = frame.grid;
    std::vector<int> body_zone(frame.id.size());
    for (std::size_t b = 0; b < frame.id.size(); ++b)
      body_zone[b] = static_cast<int>(report.zone_at(frame.center[b]));
    vtkNew<vtkIntArray> point_zone;
    point_zone->SetName(kZoneArray);
    point_zone->SetNumberOfTuples(grid->GetNumberOfPoints());
    for (vtkIdType p = 0; p < grid->GetNumberOfPoints(); ++p) {
      point_zone->SetValue(p, body_zone[frame.body_of_point[static_cast<std::size_t>(p)]]);
    }
    grid->GetPointData()->AddArray(point_zone);
    // Every cell (a sub-sphere's vertex or a polyhedron) belongs to the body of its points.
    vtkNew<vtkIntArray> cell_zone;
    cell_zone->SetName(kZoneArray);
    cell_zone->SetNumberOfTuples(grid->GetNumberOfCells());
    for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
      vtkCell* cell = grid->GetCell(c);
      const vtkIdType point = cell->GetNumberOfPoints() > 0 ? cell->GetPointId(0) : -1;
      cell_zone->SetValue(c, point >= 0 ? body_zone[frame.body_of_point[static_cast<std::size_t>(point)]]
                                        : static_cast<int>(CellZone::kOutside));
    }
    grid->GetCellData()->AddArray(cell_zone);
    const std::string name = source.filename().string();
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetInputData(grid);
    write_vtk(dir / name, writer.Get());

    pvd << "    <DataSet timestep=\"" << report.frame_times[f] << "\" part=\"" << contract::kPvdParticlesPart
        << "\" file=\"" << name << "\"/>\n";
    // The wall frame of the same index sits beside its particle frame (output_contract.hpp).
    const std::string suffix = name.substr(contract::kParticlesPrefix.size());
    const std::filesystem::path walls = source.parent_path() / (std::string(contract::kWallsPrefix) + suffix);
    if (name.rfind(contract::kParticlesPrefix, 0) == 0 && std::filesystem::is_regular_file(walls)) {
      const auto relative = std::filesystem::absolute(walls).lexically_normal().lexically_relative(final_abs);
      pvd << "    <DataSet timestep=\"" << report.frame_times[f] << "\" part=\"" << contract::kPvdWallsPart
          << "\" file=\"" << relative.string() << "\"/>\n";
    }
  }
  pvd << "  </Collection>\n</VTKFile>\n";
  write_text_file(dir / "zones.pvd", pvd.str());
}

}  // namespace

void write_zone_outputs(const ZoneReport& report, const std::filesystem::path& out_dir,
                        const ZoneOutputOptions& options) {
  if (std::filesystem::exists(out_dir)) {
    const bool earlier =
        std::filesystem::is_directory(out_dir) &&
        (std::filesystem::is_regular_file(out_dir / kSummaryName) || std::filesystem::is_empty(out_dir));
    if (!earlier) {
      throw RequestError(out_dir.string() +
                         " exists and is not an earlier zones output (no zones.json); choose another --out");
    }
  }
  const std::filesystem::path parent = out_dir.has_parent_path() ? out_dir.parent_path() : ".";
  std::string partial_name = out_dir.filename().string();
  partial_name.insert(0, 1, '.');
  partial_name += ".partial-" + std::to_string(::getpid());
  const std::filesystem::path partial = parent / partial_name;
  std::filesystem::remove_all(partial);
  std::filesystem::create_directories(partial);
  try {
    write_grid(report, report.grid, partial / "zone_grid.vti");
    if (report.grid_3d) write_grid(report, *report.grid_3d, partial / "zone_grid_3d.vti");
    write_bands(report, partial / "bands.csv");
    if (options.frames) write_frame_copies(report, partial, out_dir);
    // Last, so that a directory holding zones.json is always complete.
    write_summary(report, partial / kSummaryName);
    std::filesystem::remove_all(out_dir);
    std::filesystem::rename(partial, out_dir);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove_all(partial, ignored);
    throw;
  }
}

}  // namespace polydem
