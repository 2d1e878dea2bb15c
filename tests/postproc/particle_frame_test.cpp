#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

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

}  // namespace
}  // namespace polydem
