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

void write_grid(const std::filesystem::path& path, vtkUnstructuredGrid* grid) {
  write_atomically(path, [&](const std::filesystem::path& temp) {
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetFileName(temp.string().c_str());
    writer->SetInputData(grid);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    // LZ4: about the speed of uncompressed output at two thirds of the size (toolchain.md).
    writer->SetCompressorTypeToLZ4();
    if (writer->Write() != 1) throw std::runtime_error(path.string() + ": VTK writer failed");
  });
}

}  // namespace

void write_particles_vtu(const std::filesystem::path& path, const Solver& solver) {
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
  vtkNew<vtkUnstructuredGrid> grid;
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
  // Body values per cell as well, for colouring the polyhedron solids.
  vtkNew<vtkLongLongArray> cell_id;
  cell_id->SetName(std::string(c::kId).c_str());
  auto cell_velocity = vector_array(c::kVelocity, 0);
  auto cell_vz = scalar_array(c::kVerticalVelocity, 0);
  auto cell_omega = vector_array(c::kAngularVelocity, 0);
  std::vector<int> cell_types;
  vtkNew<vtkCellArray> cells;
  std::vector<vtkIdType> vertex_ids, face_stream;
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
    cell_velocity->InsertNextTuple(w.velocity[i].data());
    cell_vz->InsertNextValue(w.velocity[i].z());
    cell_omega->InsertNextTuple(w.angular_velocity[i].data());
  };
  for (std::size_t i = 0; i < bodies; ++i) {
    const ShapeTemplate& t = templates[w.template_index[i]];
    if (t.kind == ShapeKind::kPolyhedron) {
      const PolyhedronShape& shape = *t.polyhedron;
      const vtkIdType first = k;
      vertex_ids.clear();
      for (int v = 0; v < shape.vertex_count(); ++v, ++k) {
        points->SetPoint(k, w.vertex_position[w.vertex_begin[i] + v].data());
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
  cd->AddArray(cell_velocity);
  cd->AddArray(cell_vz);
  cd->AddArray(cell_omega);

  vtkFieldData* fd = grid->GetFieldData();
  add_field(fd, c::kFieldTime, w.time);
  add_field(fd, c::kFieldFormatVersion, c::kFrameFormatVersion);
  add_field(fd, c::kFieldProbeFloorZ, solver.scene().probe.floor_z);
  add_field(fd, c::kFieldInitialMass, ng_to_kg(w.initial_mass_ng));
  add_field(fd, c::kFieldDischargedMass, ng_to_kg(w.discharged_mass_ng));
  add_field(fd, c::kFieldGateOpenEnd, solver.scene().probe.gate_open_end);
  write_grid(path, grid);
}

void write_walls_vtu(const std::filesystem::path& path, const Solver& solver) {
  const Scene& scene = solver.scene();
  const World& w = solver.world();
  vtkNew<vtkUnstructuredGrid> grid;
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
  write_grid(path, grid);
}

FrameWriter::FrameWriter(std::filesystem::path directory) : directory_(std::move(directory)) {}

std::string FrameWriter::frame_name(std::string_view prefix, int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d.vtu", index);
  return std::string(prefix) + buf;
}

void FrameWriter::write(const Solver& solver) {
  const int index = frames_written();
  write_particles_vtu(directory_ / frame_name(c::kParticlesPrefix, index), solver);
  write_walls_vtu(directory_ / frame_name(c::kWallsPrefix, index), solver);
  times_.push_back(solver.world().time);

  std::ostringstream pvd;
  pvd.precision(17);
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
  for (int k = 0; k < frames_written(); ++k) {
    pvd << "    <DataSet timestep=\"" << times_[k] << "\" part=\"" << c::kPvdParticlesPart << "\" file=\""
        << frame_name(c::kParticlesPrefix, k) << "\"/>\n";
    pvd << "    <DataSet timestep=\"" << times_[k] << "\" part=\"" << c::kPvdWallsPart << "\" file=\""
        << frame_name(c::kWallsPrefix, k) << "\"/>\n";
  }
  pvd << "  </Collection>\n</VTKFile>\n";
  write_text_atomically(directory_ / c::kPvdName, pvd.str());
}

}  // namespace polydem
