// Fuzz target: a particles VTU through postproc's read_particle_frame (VTK's XML reader and its appended,
// base64 and LZ4 decoding, then the frame contract). An accepted frame must be what the probe can sum
// without a wrong answer: one entry per body, unique ids, finite values, no negative mass or radius.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <unordered_set>

#include "fuzz_input.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/particle_frame.hpp"
#include "vtk_quiet.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  polydem::fuzz::silence_vtk();
  using polydem::fuzz::fuzz_check;
  const std::filesystem::path file = polydem::fuzz::write_input("particles_000000.vtu", data, size);
  try {
    const polydem::ParticleFrame frame = polydem::read_particle_frame(file);
    fuzz_check(std::isfinite(frame.time) && std::isfinite(frame.probe_floor_z) &&
                   std::isfinite(frame.initial_mass) && std::isfinite(frame.discharged_mass) &&
                   std::isfinite(frame.gate_open_end_time),
               "field data not finite");
    const std::size_t bodies = frame.id.size();
    fuzz_check(frame.mass.size() == bodies && frame.center_z.size() == bodies &&
                   frame.bounding_radius.size() == bodies,
               "per-body arrays of different lengths");
    std::unordered_set<std::int64_t> ids;
    for (std::size_t b = 0; b < bodies; ++b) {
      fuzz_check(ids.insert(frame.id[b]).second, "a body id twice");
      fuzz_check(std::isfinite(frame.mass[b]) && frame.mass[b] >= 0.0, "mass not finite or negative");
      fuzz_check(std::isfinite(frame.center_z[b]), "centre not finite");
      fuzz_check(std::isfinite(frame.bounding_radius[b]) && frame.bounding_radius[b] >= 0.0,
                 "bounding radius not finite or negative");
    }
  } catch (const polydem::InputError&) {
  }
  return 0;
}
