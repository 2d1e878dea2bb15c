#include "polydem/frame_writer.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkLongLongArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "polydem/atomic_file.hpp"
#include "polydem/body_pose.hpp"
#include "polydem/output_contract.hpp"

namespace polydem {

namespace {

namespace c = contract;

vtkNew<vtkDoubleArray> scalar_array(std::string_view name, std::size_t n) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(std::string(name).c_str());
  a->SetNumberOfComponents(1);
  a->SetNumberOfTuples(static_cast<vtkIdType>(n));
  return a;
}

vtkNew<vtkDoubleArray> vector_array(std::string_view name, std::size_t n) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(std::string(name).c_str());
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(static_cast<vtkIdType>(n));
  return a;
}

void add_field(vtkFieldData* fd, std::string_view name, double value) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(std::string(name).c_str());
  a->SetNumberOfTuples(1);
  a->SetValue(0, value);
  fd->AddArray(a);
}

// Writes the grid to the staged file's temporary name. VTK's writer is told to write into memory and
// the bytes go out through StagedFile::write_text: measured (output_test), VTK 9.2 writing to a file
// under a file-size limit returns success and leaves a truncated file, so its own file output cannot be
// trusted to report a full disk. A frame is at most a few MB; the copy costs nothing next to the step.
void write_grid(const StagedFile& file, vtkUnstructuredGrid* grid) {
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->WriteToOutputStringOn();
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  // LZ4: about the speed of uncompressed output at two thirds of the size.
  writer->SetCompressorTypeToLZ4();
  // The error code's text needs VTK's CommonMisc module, which the library does not link for one message.
  if (writer->Write() != 1)
    throw OutputError(file.path(), "cannot write: VTK writer failed (vtkErrorCode " +
                                       std::to_string(writer->GetErrorCode()) + ")");
  file.write_text(writer->GetOutputString());
}

void fill_particles(vtkUnstructuredGrid* grid, const Solver& solver) {
  const World& w = solver.world();
  const std::vector<ShapeTemplate>& templates = solver.scene().templates;
  const std::size_t bodies = w.body_count();
  // Spheres and clusters: one point (a VTK_VERTEX cell) per contact sphere at its world position, so
  // ParaView's Glyph filter scaled by `radius` draws the real geometry. Polyhedra: one VTK_POLYHEDRON cell
  // per body on its world vertices, rendered as the solid itself (radius 0 on those points).
  std::size_t n = 0;
  for (std::size_t i = 0; i < bodies; ++i) {
    const ShapeTemplate& t = templates[w.template_index[i]];
    n += t.kind == ShapeKind::kPolyhedron ? t.polyhedron->vertices().size() : t.sphere_radii.size();
  }
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  vtkNew<vtkLongLongArray> id;
  id->SetName(std::string(c::kId).c_str());
  id->SetNumberOfTuples(static_cast<vtkIdType>(n));
  vtkNew<vtkIntArray> templ;
  templ->SetName(std::string(c::kTemplate).c_str());
  templ->SetNumberOfTuples(static_cast<vtkIdType>(n));
  auto mass = scalar_array(c::kMass, n);
  auto radius = scalar_array(c::kRadius, n);
  auto bounding = scalar_array(c::kBoundingRadius, n);
  auto center = vector_array(c::kCenter, n);
  auto orientation = vector_array(c::kOrientation, n);
  orientation->SetNumberOfComponents(4);
  orientation->SetNumberOfTuples(static_cast<vtkIdType>(n));
  auto velocity = vector_array(c::kVelocity, n);
  auto vz = scalar_array(c::kVerticalVelocity, n);
  auto omega = vector_array(c::kAngularVelocity, n);
  auto force = vector_array(c::kForce, n);
  // Body values per cell as well, for colouring the polyhedron solids and for filters (Threshold on
  // `template`, a force histogram) that work on cells.
  vtkNew<vtkLongLongArray> cell_id;
  cell_id->SetName(std::string(c::kId).c_str());
  vtkNew<vtkIntArray> cell_template;
  cell_template->SetName(std::string(c::kTemplate).c_str());
  auto cell_mass = scalar_array(c::kMass, 0);
  auto cell_orientation = vector_array(c::kOrientation, 0);
  cell_orientation->SetNumberOfComponents(4);
  auto cell_velocity = vector_array(c::kVelocity, 0);
  auto cell_vz = scalar_array(c::kVerticalVelocity, 0);
  auto cell_omega = vector_array(c::kAngularVelocity, 0);
  auto cell_force = vector_array(c::kForce, 0);
  std::vector<int> cell_types;
  vtkNew<vtkCellArray> cells;
  std::vector<vtkIdType> vertex_ids, face_stream;
  std::vector<Vec3> vertex_scratch;
  vtkIdType k = 0;
  auto body_values = [&](std::size_t i, const ShapeTemplate& t, vtkIdType point, double r) {
    id->SetValue(point, w.id[i]);
    templ->SetValue(point, w.template_index[i]);
    mass->SetValue(point, w.mass[i]);
    radius->SetValue(point, r);
    bounding->SetValue(point, w.radius[i]);
    center->SetTuple(point, w.position[i].data());
    const Quat& q = w.orientation[i];
    const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
    orientation->SetTuple(point, wxyz);
    velocity->SetTuple(point, w.velocity[i].data());
    vz->SetValue(point, w.velocity[i].z());
    omega->SetTuple(point, w.angular_velocity[i].data());
    force->SetTuple(point, w.contact_force[i].data());
    (void)t;
  };
  auto cell_values = [&](std::size_t i) {
    cell_id->InsertNextValue(w.id[i]);
    cell_template->InsertNextValue(w.template_index[i]);
    cell_mass->InsertNextValue(w.mass[i]);
    const Quat& q = w.orientation[i];
    const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
    cell_orientation->InsertNextTuple(wxyz);
    cell_velocity->InsertNextTuple(w.velocity[i].data());
    cell_vz->InsertNextValue(w.velocity[i].z());
    cell_omega->InsertNextTuple(w.angular_velocity[i].data());
    cell_force->InsertNextTuple(w.contact_force[i].data());
  };
  for (std::size_t i = 0; i < bodies; ++i) {
    const ShapeTemplate& t = templates[w.template_index[i]];
    if (t.kind == ShapeKind::kPolyhedron) {
      const PolyhedronShape& shape = *t.polyhedron;
      const vtkIdType first = k;
      vertex_ids.clear();
      const std::span<const Vec3> world_vertices = current_vertices(w, t, i, vertex_scratch);
      for (int v = 0; v < shape.vertex_count(); ++v, ++k) {
        points->SetPoint(k, world_vertices[v].data());
        body_values(i, t, k, 0.0);
        vertex_ids.push_back(k);
      }
      // Face stream: per face its corner count, then the corners (global point ids), outward order.
      face_stream.clear();
      for (int f = 0; f < shape.face_count(); ++f) {
        const std::span<const int> loop = shape.face_loop(f);
        face_stream.push_back(static_cast<vtkIdType>(loop.size()));
        for (int v : loop) face_stream.push_back(first + v);
      }
      grid->InsertNextCell(VTK_POLYHEDRON, static_cast<vtkIdType>(vertex_ids.size()), vertex_ids.data(),
                           shape.face_count(), face_stream.data());
      cell_values(i);
      continue;
    }
    for (std::size_t e = 0; e < t.sphere_radii.size(); ++e, ++k) {
      const Vec3& p =
          w.kind[i] != ShapeKind::kCluster ? w.position[i] : w.element_position[w.element_begin[i] + e];
      points->SetPoint(k, p.data());
      body_values(i, t, k, t.sphere_radii[e]);
      grid->InsertNextCell(VTK_VERTEX, 1, &k);
      cell_values(i);
    }
  }
  grid->SetPoints(points);
  vtkPointData* pd = grid->GetPointData();
  pd->AddArray(id);
  pd->AddArray(templ);
  pd->AddArray(mass);
  pd->AddArray(radius);
  pd->AddArray(bounding);
  pd->AddArray(center);
  pd->AddArray(orientation);
  pd->AddArray(velocity);
  pd->AddArray(vz);
  pd->AddArray(omega);
  pd->AddArray(force);
  pd->SetActiveScalars(std::string(c::kRadius).c_str());
  vtkCellData* cd = grid->GetCellData();
  cd->AddArray(cell_id);
  cd->AddArray(cell_template);
  cd->AddArray(cell_mass);
  cd->AddArray(cell_orientation);
  cd->AddArray(cell_velocity);
  cd->AddArray(cell_vz);
  cd->AddArray(cell_omega);
  cd->AddArray(cell_force);

  vtkFieldData* fd = grid->GetFieldData();
  add_field(fd, c::kFieldTime, w.time);
  add_field(fd, c::kFieldFormatVersion, c::kFrameFormatVersion);
  add_field(fd, c::kFieldProbeFloorZ, solver.scene().probe.floor_z);
  add_field(fd, c::kFieldInitialMass, ng_to_kg(w.initial_mass_ng));
  add_field(fd, c::kFieldDischargedMass, ng_to_kg(w.discharged_mass_ng));
  add_field(fd, c::kFieldGateOpenEnd, solver.scene().probe.gate_open_end);
}

void fill_walls(vtkUnstructuredGrid* grid, const Solver& solver) {
  const Scene& scene = solver.scene();
  const World& w = solver.world();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> cells;
  vtkNew<vtkIntArray> wall_id;
  wall_id->SetName(std::string(c::kWallId).c_str());
  for (std::size_t k = 0; k < scene.walls.size(); ++k) {
    const Wall& wall = scene.walls[k];
    const vtkIdType base = points->GetNumberOfPoints();
    for (const Vec3& v : wall.vertices) {
      const Vec3 p = v + w.wall_offset[k];
      points->InsertNextPoint(p.data());
    }
    for (const auto& tri : wall.triangles) {
      const vtkIdType ids[3] = {base + tri[0], base + tri[1], base + tri[2]};
      cells->InsertNextCell(3, ids);
      wall_id->InsertNextValue(static_cast<int>(k));
    }
  }
  grid->SetPoints(points);
  grid->SetCells(VTK_TRIANGLE, cells);
  grid->GetCellData()->AddArray(wall_id);
  add_field(grid->GetFieldData(), c::kFieldTime, w.time);
}

}  // namespace

void write_particles_vtu(const std::filesystem::path& path, const Solver& solver) {
  vtkNew<vtkUnstructuredGrid> grid;
  fill_particles(grid, solver);
  StagedFile file(path);
  write_grid(file, grid);
  file.commit();
}

void write_walls_vtu(const std::filesystem::path& path, const Solver& solver) {
  vtkNew<vtkUnstructuredGrid> grid;
  fill_walls(grid, solver);
  StagedFile file(path);
  write_grid(file, grid);
  file.commit();
}

// The three collections listing `times`, staged; commit() puts run.pvd in place last.
class FrameWriter::Collections {
 public:
  Collections(const std::filesystem::path& directory, const std::vector<double>& times)
      : run_(directory / c::kPvdName),
        particles_(directory / kParticlesPvdName),
        walls_(directory / kWallsPvdName) {
    run_.write_text(collection_text(times, Parts::kBoth));
    particles_.write_text(collection_text(times, Parts::kParticles));
    walls_.write_text(collection_text(times, Parts::kWalls));
  }
  void commit() {
    particles_.commit();
    walls_.commit();
    run_.commit();
  }

 private:
  StagedFile run_, particles_, walls_;
};

FrameWriter::FrameWriter(std::filesystem::path directory) : directory_(std::move(directory)) {}

std::string FrameWriter::frame_name(std::string_view prefix, int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d.vtu", index);
  return std::string(prefix) + buf;
}

// A frame's files are written under temporary names first (the slow part), then renamed into place, the
// VTUs before the collections and run.pvd last: a SIGKILL while writing leaves the previous frames listed
// and whole; one between the renames leaves at most this frame's VTUs on disk, whole but not yet listed
// in run.pvd. Never the reverse: a listed frame that is missing would stop ParaView opening the series.
//
// Besides run.pvd (both parts, the file postproc reads), particles.pvd and walls.pvd list one part each:
// opened in ParaView, a Glyph on particles.pvd draws the bodies without glyphing the wall corners, which
// a filter on run.pvd's two unnamed blocks ("Block 0/1") does.
void FrameWriter::write(const Solver& solver) {
  const int index = frames_written();
  vtkNew<vtkUnstructuredGrid> particles_grid;
  fill_particles(particles_grid, solver);
  vtkNew<vtkUnstructuredGrid> walls_grid;
  fill_walls(walls_grid, solver);
  StagedFile particles(directory_ / frame_name(c::kParticlesPrefix, index));
  StagedFile walls(directory_ / frame_name(c::kWallsPrefix, index));
  write_grid(particles, particles_grid);
  write_grid(walls, walls_grid);

  std::vector<double> times = times_;
  times.push_back(solver.world().time);
  Collections collections(directory_, times);

  particles.commit();
  walls.commit();
  collections.commit();
  times_ = std::move(times);
}

void FrameWriter::resume(std::vector<double> times) {
  Collections(directory_, times).commit();
  times_ = std::move(times);
  // particles_NNNNNN.vtu / walls_NNNNNN.vtu (and their temporaries) with NNNNNN >= the frames listed.
  std::vector<std::filesystem::path> later;
  for (const auto& entry : std::filesystem::directory_iterator(directory_)) {
    std::string name = entry.path().filename().string();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) name.resize(name.size() - 4);
    for (const std::string_view prefix : {c::kParticlesPrefix, c::kWallsPrefix}) {
      if (name.size() != prefix.size() + 10 || name.compare(0, prefix.size(), prefix) != 0 ||
          name.compare(name.size() - 4, 4, ".vtu") != 0)
        continue;
      const std::string digits = name.substr(prefix.size(), 6);
      if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
      if (std::stoi(digits) >= frames_written()) later.push_back(entry.path());
    }
  }
  for (const std::filesystem::path& p : later) std::filesystem::remove(p);
}

std::string FrameWriter::collection_text(const std::vector<double>& times, Parts parts) {
  std::ostringstream pvd;
  pvd.precision(17);
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
  for (std::size_t k = 0; k < times.size(); ++k) {
    const int index = static_cast<int>(k);
    if (parts != Parts::kWalls)
      pvd << "    <DataSet timestep=\"" << times[k] << "\" part=\"" << c::kPvdParticlesPart << "\" file=\""
          << frame_name(c::kParticlesPrefix, index) << "\"/>\n";
    if (parts != Parts::kParticles)
      pvd << "    <DataSet timestep=\"" << times[k] << "\" part=\""
          << (parts == Parts::kBoth ? c::kPvdWallsPart : c::kPvdParticlesPart) << "\" file=\""
          << frame_name(c::kWallsPrefix, index) << "\"/>\n";
  }
  pvd << "  </Collection>\n</VTKFile>\n";
  return pvd.str();
}

}  // namespace polydem
