#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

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

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/particle_frame.hpp"
#include "synthetic_run.hpp"

namespace polydem {
namespace {

SyntheticBody body(std::int64_t id, double mass, double center_z, int points = 1) {
  SyntheticBody b;
  b.id = id;
  b.mass = mass;
  b.center_z = center_z;
  b.bounding_radius = 0.01;
  b.points = points;
  return b;
}

std::string read_error(const std::filesystem::path& file) {
  try {
    read_particle_frame(file);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(ParticleFrame, ReadsFieldDataAndBodies) {
  ScratchDir dir;
  SyntheticRunSettings settings;
  settings.probe_floor_z = 0.125;
  settings.initial_mass = 3.5;
  settings.gate_open_end_time = 1.2;
  const auto file = dir.path() / "particles_000000.vtu";
  write_particle_frame(file, SyntheticFrame{0.75, {body(7, 1.5, 1.0), body(9, 2.0, 1.0)}}, settings);
  const ParticleFrame frame = read_particle_frame(file);
  EXPECT_EQ(frame.time, 0.75);
  EXPECT_EQ(frame.format_version, settings.format_version);
  EXPECT_EQ(frame.probe_floor_z, 0.125);
  EXPECT_EQ(frame.initial_mass, 3.5);
  EXPECT_EQ(frame.gate_open_end_time, 1.2);
  ASSERT_EQ(frame.id.size(), 2u);
  EXPECT_EQ(frame.id[1], 9);
  EXPECT_EQ(frame.mass[1], 2.0);
  EXPECT_EQ(frame.center_z[0], 1.0);
  EXPECT_EQ(frame.bounding_radius[0], 0.01);
}

TEST(ParticleFrame, CollapsesTheSubSpheresOfABodyToOneBody) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  // Clusters of 5 and 3 sub-spheres beside a plain sphere: 9 points, 3 bodies, 6 kg.
  write_particle_frame(file,
                       SyntheticFrame{0.0, {body(1, 1.0, 1.0, 5), body(2, 2.0, 1.0), body(3, 3.0, 1.0, 3)}},
                       SyntheticRunSettings{});
  const ParticleFrame frame = read_particle_frame(file);
  ASSERT_EQ(frame.id.size(), 3u);
  const HopperContent content = hopper_content(frame);
  EXPECT_EQ(content.bodies, 3);
  EXPECT_EQ(content.mass, 6.0);
}

TEST(ParticleFrame, KeepsIdsThatADoubleCannotHold) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  const std::int64_t big = (std::int64_t{1} << 60) + 1;
  write_particle_frame(file, SyntheticFrame{0.0, {body(big, 1.0, 1.0), body(big + 1, 1.0, 1.0)}},
                       SyntheticRunSettings{});
  const ParticleFrame frame = read_particle_frame(file);
  ASSERT_EQ(frame.id.size(), 2u);
  EXPECT_EQ(frame.id[0], big);
  EXPECT_EQ(frame.id[1], big + 1);
}

TEST(ParticleFrame, RejectsTwoBodiesSharingAnId) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  write_particle_frame(file, SyntheticFrame{0.0, {body(4, 1.0, 1.0, 2), body(4, 1.5, 1.0)}},
                       SyntheticRunSettings{});
  const std::string message = read_error(file);
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find("body id 4: 'mass' is 1 on one point and 1.5 on another"), std::string::npos)
      << message;
}

TEST(DischargedRule, HoldsTheBoundaryInTheHopper) {
  const double floor = 0.3;
  const double radius = 0.01;
  const double level = floor - radius;
  EXPECT_FALSE(is_discharged(level, radius, floor));
  EXPECT_TRUE(is_discharged(std::nextafter(level, -1.0), radius, floor));
  EXPECT_FALSE(is_discharged(std::nextafter(level, 1.0), radius, floor));
  // Centre below the floor but not yet by a bounding radius: still in the orifice, so in the hopper.
  EXPECT_FALSE(is_discharged(floor - 0.5 * radius, radius, floor));
}

TEST(DischargedRule, AppliesToFramesReadFromFile) {
  ScratchDir dir;
  SyntheticRunSettings settings;
  settings.probe_floor_z = 0.3;
  const double level = settings.probe_floor_z - 0.01;
  const auto file = dir.path() / "particles_000000.vtu";
  write_particle_frame(file,
                       SyntheticFrame{0.0,
                                      {body(1, 1.0, level), body(2, 2.0, std::nextafter(level, -1.0)),
                                       body(3, 4.0, std::nextafter(level, 1.0), 3), body(4, 8.0, -5.0, 3)}},
                       settings);
  const HopperContent content = hopper_content(read_particle_frame(file));
  EXPECT_EQ(content.bodies, 2);
  EXPECT_EQ(content.mass, 5.0);
}

TEST(ParticleFrame, EmptyFrameHoldsNothing) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  write_particle_frame(file, SyntheticFrame{3.0, {}}, SyntheticRunSettings{});
  const ParticleFrame frame = read_particle_frame(file);
  EXPECT_EQ(frame.time, 3.0);
  EXPECT_TRUE(frame.id.empty());
  EXPECT_EQ(hopper_content(frame).mass, 0.0);
}

TEST(ParticleFrame, MissingPointArrayNamesFileAndArray) {
  ScratchDir dir;
  for (const std::string_view name :
       {contract::kId, contract::kMass, contract::kCenter, contract::kBoundingRadius}) {
    SyntheticRunSettings settings;
    settings.omitted_point_arrays = {std::string(name)};
    const auto file = dir.path() / ("without_" + std::string(name) + ".vtu");
    write_particle_frame(file, SyntheticFrame{0.0, {body(1, 1.0, 1.0)}}, settings);
    EXPECT_EQ(read_error(file), file.string() + ": no point array '" + std::string(name) + "'");
  }
}

TEST(ParticleFrame, ArraysTheProbeDoesNotNeedAreOptional) {
  ScratchDir dir;
  SyntheticRunSettings settings;
  settings.omitted_point_arrays = {std::string(contract::kVelocity), std::string(contract::kForce)};
  const auto file = dir.path() / "particles_000000.vtu";
  write_particle_frame(file, SyntheticFrame{0.0, {body(1, 1.0, 1.0)}}, settings);
  EXPECT_EQ(read_error(file), "");
}

TEST(ParticleFrame, MissingFieldDataNamesFileAndArray) {
  ScratchDir dir;
  SyntheticRunSettings settings;
  settings.omitted_field_arrays = {std::string(contract::kFieldProbeFloorZ)};
  const auto file = dir.path() / "particles_000000.vtu";
  write_particle_frame(file, SyntheticFrame{0.0, {body(1, 1.0, 1.0)}}, settings);
  EXPECT_EQ(read_error(file), file.string() + ": no field data array 'probe_floor_z'");
}

TEST(ParticleFrame, AcceptsFormatVersionAsInt32OrFloat64) {
  ScratchDir dir;
  SyntheticRunSettings settings;
  settings.format_version_as_int32 = true;
  const auto int_file = dir.path() / "int.vtu";
  write_particle_frame(int_file, SyntheticFrame{0.0, {body(1, 1.0, 1.0)}}, settings);
  EXPECT_EQ(read_particle_frame(int_file).format_version, 1);
  settings.format_version_as_int32 = false;
  const auto double_file = dir.path() / "double.vtu";
  write_particle_frame(double_file, SyntheticFrame{0.0, {body(1, 1.0, 1.0)}}, settings);
  EXPECT_EQ(read_particle_frame(double_file).format_version, 1);
}

TEST(ParticleFrame, RejectsAnUnknownFormatVersion) {
  ScratchDir dir;
  SyntheticRunSettings settings;
  settings.format_version = contract::kFrameFormatVersion + 1;
  const auto file = dir.path() / "particles_000000.vtu";
  write_particle_frame(file, SyntheticFrame{0.0, {body(1, 1.0, 1.0)}}, settings);
  EXPECT_NE(read_error(file).find("format_version " + std::to_string(contract::kFrameFormatVersion + 1) +
                                  " is not supported"),
            std::string::npos);
}

TEST(ParticleFrame, CorruptOrMissingFileNamesTheFile) {
  ScratchDir dir;
  const auto garbage = dir.path() / "garbage.vtu";
  write_text(garbage, "this is not a VTU file\n");
  EXPECT_EQ(read_error(garbage).rfind(garbage.string() + ": not a readable VTU file", 0), 0u)
      << read_error(garbage);

  const auto truncated = dir.path() / "truncated.vtu";
  write_particle_frame(truncated, SyntheticFrame{0.0, {body(1, 1.0, 1.0, 50)}}, SyntheticRunSettings{});
  const std::string whole = read_text(truncated);
  write_text(truncated, whole.substr(0, whole.size() / 2));
  EXPECT_EQ(read_error(truncated).rfind(truncated.string() + ": ", 0), 0u) << read_error(truncated);

  const auto absent = dir.path() / "absent.vtu";
  EXPECT_EQ(read_error(absent), absent.string() + ": missing");
}

// --- damage VTK's reader does not survive: regressions found by fuzz/particle_frame_fuzzer.cpp ----------

// The text of a frame written by the synthetic writer (appended raw LZ4, as the solver writes).
std::string frame_text(const ScratchDir& dir, int points_per_body = 1) {
  const auto file = dir.path() / "source.vtu";
  write_particle_frame(file, SyntheticFrame{0.5, {body(1, 1.0, 1.0, points_per_body), body(2, 1.0, -1.0)}},
                       SyntheticRunSettings{});
  return read_text(file);
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// One flipped byte in a type attribute made VTK's reader dereference a null array (SIGSEGV).
TEST(ParticleFrame, UnknownArrayTypeIsAnErrorNotACrash) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  const std::string text = frame_text(dir);
  write_text(file, replaced(text, "type=\"Float64\" Name=\"probe_floor_z\"",
                            "type=\"Float08\" Name=\"probe_floor_z\""));
  EXPECT_EQ(read_error(file),
            file.string() +
                ": <DataArray Name=\"probe_floor_z\">: type \"Float08\" is not a VTK array type "
                "this reader accepts");
  write_text(file, replaced(text, "type=\"Float64\" Name=\"mass\"", "type=\"Fl-at64\" Name=\"mass\""));
  EXPECT_NE(read_error(file).find("type \"Fl-at64\" is not a VTK array type"), std::string::npos);
}

// A 7 kB frame whose compressed header claimed 3.2 GB blocks made VTK allocate them before reading.
TEST(ParticleFrame, CompressedHeaderLargerThanTheFileIsRefused) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  std::string text = frame_text(dir);
  const std::size_t word = text.find("header_type=\"UInt64\"") != std::string::npos ? 8 : 4;
  // The id array's header: [blocks, block size, last block size, compressed sizes...] at its offset.
  const auto id_at = text.find("Name=\"id\"");
  const auto offset_at = text.find("offset=\"", id_at) + 8;
  const std::size_t offset = std::stoul(text.substr(offset_at, text.find('"', offset_at) - offset_at));
  const std::size_t data = text.find('_', text.find("<AppendedData")) + 1;
  // Little-endian: the largest block size the word holds.
  const std::size_t block_size_word = data + offset + word;
  for (std::size_t byte = 0; byte < word; ++byte)
    text[block_size_word + byte] = byte + 1 < word ? '\xff' : '\x7f';
  write_text(file, text);
  EXPECT_EQ(read_error(file).rfind(
                file.string() + ": <DataArray Name=\"id\">: binary data header gives block sizes", 0),
            0u)
      << read_error(file);
}

// VTK reads every child of <FieldData> as an array: a mangled element name ("Dat-1rray") slipped past a
// check of <DataArray> elements only, and its compressed header asked for 3 GB.
TEST(ParticleFrame, ElementsOtherThanDataArraysInADataSectionAreRefused) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  write_text(file, replaced(frame_text(dir), "<DataArray type=\"Float64\" Name=\"time\"",
                            "<Dat-1rray type=\"Float64\" Name=\"time\""));
  EXPECT_EQ(
      read_error(file),
      file.string() + ": <FieldData> holds a <Dat-1rray> element; only <DataArray> elements belong there");
}

// A frame in VTK's ASCII format with three single-point bodies; `offsets` as written in <Cells>.
std::string ascii_frame(const std::string& offsets) {
  std::string fields;
  for (const char* name :
       {"time", "format_version", "probe_floor_z", "initial_mass", "discharged_mass", "gate_open_end_time"}) {
    fields += std::string("<DataArray type=\"Float64\" Name=\"") + name +
              "\" NumberOfTuples=\"1\" format=\"ascii\">" +
              (name == std::string("format_version") ? "2" : "0") + "</DataArray>\n";
  }
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<FieldData>\n" +
         fields +
         "</FieldData>\n<Piece NumberOfPoints=\"3\" NumberOfCells=\"3\">\n<PointData>\n"
         "<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">0 1 2</DataArray>\n"
         "<DataArray type=\"Float64\" Name=\"mass\" format=\"ascii\">1 1 1</DataArray>\n"
         "<DataArray type=\"Float64\" Name=\"center\" NumberOfComponents=\"3\" format=\"ascii\">0 0 1 0 0 2 "
         "0 0 "
         "3</DataArray>\n"
         "<DataArray type=\"Float64\" Name=\"bounding_radius\" format=\"ascii\">0.1 0.1 0.1</DataArray>\n"
         "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 "
         "1 0 0 "
         "2 0 0 3</DataArray>\n</Points>\n<Cells>\n"
         "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>\n"
         "<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">" +
         offsets +
         "</DataArray>\n"
         "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">1 1 1</DataArray>\n"
         "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}

// VTK takes the last cell offset as the connectivity array's length and aborts (SIGABRT, release builds
// too) when allocating 3e10 entries fails; the offset is checked against the array first.
TEST(ParticleFrame, CellOffsetsBeyondTheConnectivityAreRefused) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  write_text(file, ascii_frame("1 2 3"));
  ASSERT_EQ(read_error(file), "") << "the undamaged frame reads";
  write_text(file, ascii_frame("1 2 30064771334"));
  EXPECT_EQ(read_error(file).rfind(file.string() +
                                       ": <DataArray Name=\"offsets\">: the cells end at connectivity entry "
                                       "30064771334, but the connectivity array holds",
                                   0),
            0u)
      << read_error(file);
  write_text(file, ascii_frame("1 2 -3"));
  EXPECT_NE(read_error(file).find("the cells end at connectivity entry -3"), std::string::npos)
      << read_error(file);
}

// Two cell arrays of one name made VTK's reader read into an array it never created (SIGSEGV in
// polydem-post, release builds too); arrays are keyed by name, so each section's names must be unique.
TEST(ParticleFrame, TwoArraysOfOneNameInASectionAreRefused) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  const std::string cell_array =
      "<DataArray type=\"Float64\" Name=\"angular_velocity\" format=\"ascii\">0 0 0</DataArray>\n";
  write_text(file, replaced(ascii_frame("1 2 3"), "</PointData>\n",
                            "</PointData>\n<CellData>\n" + cell_array + cell_array + "</CellData>\n"));
  EXPECT_EQ(read_error(file), file.string() + ": <CellData> holds two arrays named 'angular_velocity'");
  write_text(file, replaced(ascii_frame("1 2 3"), "Name=\"bounding_radius\" ", ""));
  EXPECT_EQ(read_error(file), file.string() + ": <PointData> holds a DataArray without a Name");
}

TEST(ParticleFrame, DeclaredCountsBeyondTheFileAreRefused) {
  ScratchDir dir;
  const auto file = dir.path() / "particles_000000.vtu";
  const std::string text = frame_text(dir);
  write_text(file, replaced(text, "NumberOfPoints=\"2\"", "NumberOfPoints=\"99999999999\""));
  EXPECT_EQ(read_error(file),
            file.string() + ": <Piece>: NumberOfPoints=\"99999999999\" is not a count this file can hold");
  write_text(file, replaced(text, "NumberOfPoints=\"2\"", "NumberOfPoints=\"-1\""));
  EXPECT_NE(read_error(file).find("NumberOfPoints=\"-1\" is not a count"), std::string::npos);
  write_text(file, replaced(text, "NumberOfComponents=\"3\"", "NumberOfComponents=\"3e9\""));
  EXPECT_NE(read_error(file).find("NumberOfComponents=\"3e9\" is not a count"), std::string::npos);
}

// A polyhedron frame as polydem-solve writes it since the body values are also cell data (mass,
// template, orientation, force beside id and the velocities): the reader reads the point arrays it
// needs and is not disturbed by the cell arrays. One cube of 2 kg, body values on its 8 corners.
TEST(ParticleFrame, ReadsAPolyhedronFrameWithBodyValuesAsCellData) {
  ScratchDir dir;
  vtkNew<vtkPoints> points;
  for (int k = 0; k < 8; ++k) points->InsertNextPoint(k & 1, (k >> 1) & 1, 1.0 + ((k >> 2) & 1));
  const vtkIdType faces[] = {4, 0, 2, 3, 1, 4, 4, 5, 7, 6, 4, 0, 1, 5, 4,
                             4, 2, 6, 7, 3, 4, 0, 4, 6, 2, 4, 1, 3, 7, 5};
  const vtkIdType corners[] = {0, 1, 2, 3, 4, 5, 6, 7};
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->InsertNextCell(VTK_POLYHEDRON, 8, corners, 6, faces);
  auto array = [](vtkDataArray* a, std::string_view name, int components, vtkIdType tuples, double value) {
    a->SetName(std::string(name).c_str());
    a->SetNumberOfComponents(components);
    a->SetNumberOfTuples(tuples);
    for (vtkIdType t = 0; t < tuples; ++t)
      for (int c = 0; c < components; ++c) a->SetComponent(t, c, value);
  };
  auto add_body_arrays = [&](vtkDataSetAttributes* data, vtkIdType tuples, bool cells) {
    vtkNew<vtkLongLongArray> id;
    array(id, contract::kId, 1, tuples, 7);
    data->AddArray(id);
    vtkNew<vtkDoubleArray> mass;
    array(mass, contract::kMass, 1, tuples, 2.0);
    data->AddArray(mass);
    vtkNew<vtkIntArray> templ;
    array(templ, contract::kTemplate, 1, tuples, 0);
    data->AddArray(templ);
    vtkNew<vtkDoubleArray> orientation;
    array(orientation, contract::kOrientation, 4, tuples, 0.5);
    data->AddArray(orientation);
    vtkNew<vtkDoubleArray> force;
    array(force, contract::kForce, 3, tuples, -1.0);
    data->AddArray(force);
    if (cells) return;
    vtkNew<vtkDoubleArray> center;
    array(center, contract::kCenter, 3, tuples, 1.5);
    data->AddArray(center);
    vtkNew<vtkDoubleArray> bounding;
    array(bounding, contract::kBoundingRadius, 1, tuples, 0.9);
    data->AddArray(bounding);
    vtkNew<vtkDoubleArray> radius;
    array(radius, contract::kRadius, 1, tuples, 0.0);
    data->AddArray(radius);
  };
  add_body_arrays(grid->GetPointData(), 8, false);
  add_body_arrays(grid->GetCellData(), 1, true);
  auto field = [&](std::string_view name, double value) {
    vtkNew<vtkDoubleArray> a;
    array(a, name, 1, 1, value);
    grid->GetFieldData()->AddArray(a);
  };
  field(contract::kFieldTime, 0.25);
  field(contract::kFieldFormatVersion, 2);
  field(contract::kFieldProbeFloorZ, 0.0);
  field(contract::kFieldInitialMass, 2.0);
  field(contract::kFieldDischargedMass, 0.0);
  field(contract::kFieldGateOpenEnd, 0.2);
  const std::filesystem::path file = dir.path() / "particles_000000.vtu";
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  ASSERT_EQ(writer->Write(), 1);

  const ParticleFrame frame = read_particle_frame(file);
  EXPECT_EQ(frame.format_version, 2);
  EXPECT_EQ(frame.time, 0.25);
  ASSERT_EQ(frame.id.size(), 1u);
  EXPECT_EQ(frame.id[0], 7);
  EXPECT_EQ(frame.mass[0], 2.0);
  EXPECT_EQ(frame.center_z[0], 1.5);
  EXPECT_EQ(frame.bounding_radius[0], 0.9);
}

}  // namespace
}  // namespace polydem
