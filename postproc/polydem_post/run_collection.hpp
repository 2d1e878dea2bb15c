// The list of particle frames of a run, read from RUN_DIR/run.pvd (a ParaView collection). Only the
// collection is read here; the frames themselves are read one at a time by read_particle_frame, so a run
// of any length is processed in the memory of one frame.
#pragma once

#include <filesystem>
#include <vector>

namespace polydem {

struct FrameEntry {
  double time = 0.0;           // s, the collection's timestep attribute (text, so possibly rounded)
  std::filesystem::path file;  // the particle frame, resolved against the run directory
};

struct RunCollection {
  std::filesystem::path pvd;                // RUN_DIR/run.pvd
  std::vector<FrameEntry> particle_frames;  // part 0 of the collection, ascending in time
};

// Throws InputError naming run.pvd when it is missing, is not a VTK collection, has a DataSet without
// timestep/part/file or with a timestep that is not a finite number, lists a file that does not exist or
// lies outside the run directory (absolute, or reached through ".."), names a particle frame other than
// particles_NNNNNN.vtu, lists no particle frames, lists two at the same time, or lists frames whose
// numbers do not rise with their times (frames of two runs mixed).
RunCollection read_run_collection(const std::filesystem::path& run_dir);

}  // namespace polydem
