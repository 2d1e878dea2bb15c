// Fuzz target: a run.pvd through postproc's read_run_collection. The scratch run directory holds the
// frames the seed collections name (particles_000000.vtu ... particles_000002.vtu, and the walls), so
// mutants reach the checks that come after the XML. An accepted collection lists existing frames inside
// the run directory, at finite times, strictly ascending.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/run_collection.hpp"
#include "vtk_quiet.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  polydem::fuzz::silence_vtk();
  using polydem::fuzz::fuzz_check;
  namespace fs = std::filesystem;
  const fs::path run_dir = polydem::fuzz::scratch_directory() / "run";
  static const bool frames_written = [&] {
    for (int i = 0; i < 3; ++i) {
      for (const char* prefix : {"particles_00000", "walls_00000"}) {
        const std::string name = "run/" + std::string(prefix) + std::to_string(i) + ".vtu";
        polydem::fuzz::write_input(name, nullptr, 0);
      }
    }
    return true;
  }();
  fuzz_check(frames_written, "scratch frames");
  polydem::fuzz::write_input("run/run.pvd", data, size);
  try {
    const polydem::RunCollection collection = polydem::read_run_collection(run_dir);
    const auto& frames = collection.particle_frames;
    fuzz_check(!frames.empty(), "no frames accepted");
    const fs::path root = fs::weakly_canonical(run_dir);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      fuzz_check(std::isfinite(frames[i].time), "frame time not finite");
      fuzz_check(i == 0 || frames[i].time > frames[i - 1].time, "frame times not ascending");
      fuzz_check(fs::is_regular_file(frames[i].file), "frame file missing");
      fuzz_check(fs::weakly_canonical(frames[i].file).parent_path() == root, "frame outside the run");
    }
  } catch (const polydem::InputError&) {
  }
  return 0;
}
