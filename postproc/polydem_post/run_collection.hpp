// The list of particle frames of a run, read from RUN_DIR/run.pvd (a ParaView collection). Only the
// collection is read here; the frames themselves are read one at a time by read_particle_frame, so a run
// of any length is processed in the memory of one frame.
//
// A run that did not finish is refused unless the caller allows it: its frames stop where it stopped,
// so a discharge rate or a residual mass from them answers another question than the one asked. Whether
// it finished is what RUN_DIR/run.json says (status "finished"; only the end of a run writes that). For
// a run that says "running" the refusal tells whether its process still lives: run.json names the pid,
// host, boot id and the process's start time, so on the same machine a killed run (pid gone, or reused
// by another process) is told apart from one still under way. A directory with frames and no run.json
// (not written by polydem-solve, or a hand-made collection) is read as it is.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace polydem {

struct FrameEntry {
  double time = 0.0;           // s, the collection's timestep attribute (text, so possibly rounded)
  std::filesystem::path file;  // the particle frame, resolved against the run directory
};

enum class UnfinishedRun { kRefuse, kAllow };

struct RunCollection {
  std::filesystem::path pvd;                // RUN_DIR/run.pvd
  std::vector<FrameEntry> particle_frames;  // part 0 of the collection, ascending in time
  std::string status;                       // run.json's status; empty without run.json
  // Empty for a finished run (or one without run.json); else what unfinished_run_message says, for a
  // caller that allowed the run to warn with.
  std::string unfinished;
};

// "RUN_DIR: the run has not finished: status 'running' (...) at t = ..." naming the run, its status and what
// is known of why (the signal, the error, whether its process lives); empty when run.json says finished.
// Throws InputError naming run.json when it is missing, not JSON, or has no "status" string.
std::string unfinished_run_message(const std::filesystem::path& run_dir);

// Throws InputError naming run.pvd when it is missing, is not a VTK collection, has a DataSet without
// timestep/part/file or with a timestep that is not a finite number, lists a file that does not exist or
// lies outside the run directory (absolute, or reached through ".."), names a particle frame other than
// particles_NNNNNN.vtu, lists no particle frames, lists two at the same time, or lists frames whose
// numbers do not rise with their times (frames of two runs mixed). With kRefuse, also throws InputError
// naming run.json when the run did not finish (unfinished_run_message, and the flag that allows it).
RunCollection read_run_collection(const std::filesystem::path& run_dir,
                                  UnfinishedRun unfinished = UnfinishedRun::kRefuse);

// What every reader of a listed frame checks, before and after reading it. read_run_collection checks
// that each listed file exists when the collection is read; a frame can still vanish before its turn
// (a run directory cleaned while a long pass reads it), so a reader checks again.
//
// Throws InputError naming the frame when it is no longer a regular file ("missing, but listed in
// run.pvd").
void require_listed_frame_exists(const FrameEntry& entry, const RunCollection& collection);

// run.pvd carries times as text, which a writer may round; a frame's binary field value is exact. Only a
// disagreement far beyond rounding (relative 1e-6) means the collection points at the wrong file.
// Throws InputError naming the frame file when its field-data time and its run.pvd timestep disagree.
void require_listed_frame_time(const std::filesystem::path& frame_file, double field_time,
                               const FrameEntry& entry);

}  // namespace polydem
