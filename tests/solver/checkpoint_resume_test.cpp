// Checkpoint and resume in the library: a solver stepped to some step, saved, read back into a new solver
// (at another thread count) and stepped on must end in exactly the state of the solver that never stopped:
// the same state hash and the same bytes of its whole checkpoint (bodies, every contact history, the
// neighbour basis, the work counters). Spheres, a cluster (CLS3) and a polyhedron (PS3) through fill, the
// moving gate, discharge and removal, as in determinism_test; and what a damaged or foreign checkpoint
// gets: a clear refusal.
#include <gtest/gtest.h>

#include <limits>

#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "checkpoint_seed_scenes.hpp"
#include "polydem/checkpoint.hpp"
#include "polydem/error.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

Scene shape_scene(const std::string& shape, double end_time) {
  return test::design1({"particles.shape=" + shape, "fill.mass=0.15", "hopper.gate_open_start=0.02",
                        "hopper.gate_open_end=0.05", "time.end_time=" + std::to_string(end_time)});
}

// A solver and where its neighbour lists were built, stepped together.
struct Stepper {
  Solver solver;
  NeighbourTracker tracker;
  Stepper(const Scene& scene, int threads) : solver(scene, threads) { tracker.observe(solver); }
  void step_to(std::int64_t step) {
    while (solver.world().step < step) {
      solver.step();
      tracker.observe(solver);
    }
  }
  std::string checkpoint() const {
    return encode_checkpoint(current_origin(solver.scene(), "scene.cfg", {}), solver, tracker.basis(),
                             RunBookkeeping{});
  }
  // The checkpoint's bytes without the stage profile, which holds timings: the whole state to compare.
  std::string state() {
    const StageProfile kept = solver.profile();
    solver.profile() = StageProfile{};
    std::string bytes = checkpoint();
    solver.profile() = kept;
    return bytes;
  }
};

// Steps a solver at `write_threads` to `step`, writes its checkpoint and restores it into `resumed`,
// after the checks polydem-solve --resume makes.
void resume_from_checkpoint(Stepper& resumed, const Scene& scene, std::int64_t step, int write_threads) {
  Stepper writer(scene, write_threads);
  writer.step_to(step);
  Checkpoint saved = decode_checkpoint(writer.checkpoint(), "test");
  check_checkpoint(saved, current_origin(scene, "scene.cfg", {}), scene, "test");
  restore_checkpoint(resumed.solver, saved, resumed.tracker);
}

struct ShapeCase {
  std::string shape;
  double end_time;
  double checkpoint_time;
};

TEST(CheckpointResume, BitwiseForSpheresClustersAndPolyhedraAtOneAndTwoThreads) {
  for (const ShapeCase& c :
       {ShapeCase{"sphere", 0.25, 0.12}, ShapeCase{"cls3", 0.18, 0.09}, ShapeCase{"ps3", 0.18, 0.09}}) {
    const Scene scene = shape_scene(c.shape, c.end_time);
    const auto steps = static_cast<std::int64_t>(std::llround(c.end_time / scene.time_step));
    Stepper reference(scene, 1);
    reference.step_to(steps);
    const std::uint64_t reference_hash = reference.solver.state_hash();
    const std::string reference_state = reference.state();
    ASSERT_GT(reference.solver.world().removed_count, 0) << c.shape << ": no body reached the sink";

    // Checkpoints at a step with bodies already discharged, and at one (the first step after a rebuild,
    // found by the tracker) where the neighbour basis is the current state, and where it is not.
    const auto at = static_cast<std::int64_t>(std::llround(c.checkpoint_time / scene.time_step));
    for (const auto& [write_threads, resume_threads] : {std::pair{2, 1}, std::pair{1, 2}}) {
      for (const std::int64_t k : {at, at + 7}) {
        Stepper resumed(scene, resume_threads);
        resume_from_checkpoint(resumed, scene, k, write_threads);
        EXPECT_EQ(resumed.solver.world().step, k);
        resumed.step_to(steps);
        std::cout << c.shape << ": checkpoint at step " << k << " (" << write_threads
                  << " threads), resumed at " << resume_threads
                  << " threads: " << hash_hex(resumed.solver.state_hash()) << ", uninterrupted "
                  << hash_hex(reference_hash) << "\n";
        EXPECT_EQ(resumed.solver.state_hash(), reference_hash)
            << c.shape << ", checkpoint at step " << k << ", written at " << write_threads << " threads";
        EXPECT_TRUE(resumed.state() == reference_state) << c.shape << ": the whole state differs";
      }
    }
  }
}

// world.sleep = on: the checkpoint is written while part of the bed sleeps (its slow-time clocks and
// asleep flags are body arrays of the registry), and the gate that opens after it wakes them; the resumed
// run must end as the uninterrupted one, at either thread count.
TEST(CheckpointResume, BitwiseWithSleepingBodies) {
  const Scene scene =
      test::design1({"particles.shape=sphere", "fill.mass=0.15", "world.sleep=on",
                     "hopper.gate_open_start=0.3", "hopper.gate_open_end=0.33", "time.end_time=0.6"});
  const auto steps = static_cast<std::int64_t>(std::llround(0.6 / scene.time_step));
  const auto at = static_cast<std::int64_t>(std::llround(0.28 / scene.time_step));
  Stepper reference(scene, 1);
  reference.step_to(at);
  std::size_t asleep_at_checkpoint = 0;
  for (const std::uint8_t a : reference.solver.world().asleep) asleep_at_checkpoint += a;
  ASSERT_GT(asleep_at_checkpoint, 0u)
      << "no body asleep when the checkpoint is written: the case tests nothing";
  reference.step_to(steps);
  ASSERT_GT(reference.solver.world().removed_count, 0) << "the gate did not wake and drain the bed";
  const std::uint64_t reference_hash = reference.solver.state_hash();
  const std::string reference_state = reference.state();
  for (const auto& [write_threads, resume_threads] : {std::pair{2, 1}, std::pair{1, 2}}) {
    Stepper resumed(scene, resume_threads);
    resume_from_checkpoint(resumed, scene, at, write_threads);
    resumed.step_to(steps);
    std::cout << "sphere, sleep on, " << asleep_at_checkpoint << " asleep at step " << at << " ("
              << write_threads << " threads), resumed at " << resume_threads << ": "
              << hash_hex(resumed.solver.state_hash()) << ", uninterrupted " << hash_hex(reference_hash)
              << "\n";
    EXPECT_EQ(resumed.solver.state_hash(), reference_hash) << "written at " << write_threads << " threads";
    EXPECT_TRUE(resumed.state() == reference_state) << "the whole state differs";
  }
}

// A checkpoint written mid-pour (one batch in, the next waiting, and at the very step a batch entered)
// resumes to the uninterrupted run's state: the batch cursor, the poured bodies' ids and the fill's mass
// so far are state too. The box of tests/solver/pour_test.cpp: 111 spheres on the lattice, 82 poured;
// stop.margin = 0 puts the flow stop's first snapshot before t = 0, where the Stepper's empty run
// bookkeeping has its clock.
TEST(CheckpointResume, BitwiseMidPour) {
  const Scene scene = test::design1({"hopper.width=0.2", "hopper.depth=0.1", "hopper.height=0.4",
                                     "hopper.orifice_width=0.06", "hopper.orifice_depth=0.06",
                                     "fill.mass=1.5", "fill.spacing_factor=1.6", "hopper.gate_open_start=0.7",
                                     "hopper.gate_open_end=0.8", "time.end_time=0.7", "stop.margin=0"});
  ASSERT_GE(scene.insertions.size(), 2u);
  Stepper reference(scene, 1);
  std::vector<std::int64_t> entered;  // the step at which each batch entered
  while (reference.solver.world().next_insertion < scene.insertions.size() &&
         reference.solver.world().time < 0.7) {
    const std::size_t before = reference.solver.world().next_insertion;
    reference.step_to(reference.solver.world().step + 1);
    if (reference.solver.world().next_insertion != before) entered.push_back(reference.solver.world().step);
  }
  ASSERT_EQ(entered.size(), scene.insertions.size()) << "the pour did not finish before the gate";
  const std::int64_t end = entered.back() + 200;
  reference.step_to(end);
  const std::uint64_t reference_hash = reference.solver.state_hash();
  const std::string reference_state = reference.state();
  for (const std::int64_t k : {entered[0], (entered[0] + entered[1]) / 2}) {
    for (const auto& [write_threads, resume_threads] : {std::pair{2, 1}, std::pair{1, 2}}) {
      Stepper resumed(scene, resume_threads);
      resume_from_checkpoint(resumed, scene, k, write_threads);
      ASSERT_EQ(resumed.solver.world().next_insertion, 1u) << "checkpoint at step " << k;
      resumed.step_to(end);
      EXPECT_EQ(resumed.solver.state_hash(), reference_hash)
          << "checkpoint at step " << k << ", written at " << write_threads << " threads";
      EXPECT_TRUE(resumed.state() == reference_state)
          << "checkpoint at step " << k << ": the whole state differs";
    }
  }
}

class CheckpointRefusal : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = shape_scene("sphere", 0.25);
    Stepper run(scene_, 1);
    run.step_to(500);
    bytes_ = run.checkpoint();
  }
  // Why the checkpoint (its bytes, or decoded and edited) is refused; empty when it is accepted.
  std::string refusal(const std::string& bytes) const {
    try {
      return refusal(decode_checkpoint(bytes, "ckpt"));
    } catch (const InputError& e) {
      return e.what();
    }
  }
  std::string refusal(const Checkpoint& c) const {
    try {
      check_checkpoint(c, current_origin(scene_, "scene.cfg", {}), scene_, "ckpt");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  // The bytes with the header's length and checksum made right again, as a deliberate edit would.
  static std::string reframed(std::string bytes) {
    reseal_checkpoint(bytes);
    return bytes;
  }
  Scene scene_;
  std::string bytes_;
};

TEST_F(CheckpointRefusal, AWholeCheckpointIsAccepted) {
  EXPECT_EQ(refusal(bytes_), "");
}

TEST_F(CheckpointRefusal, TruncatedAtAnyLength) {
  for (const std::size_t length : {std::size_t{0}, std::size_t{5}, std::size_t{31}, std::size_t{32},
                                   bytes_.size() / 2, bytes_.size() - 1}) {
    const std::string why = refusal(bytes_.substr(0, length));
    EXPECT_NE(why.find(length < 8 ? "not a polydem checkpoint" : "truncated"), std::string::npos)
        << length << ": " << why;
  }
}

TEST_F(CheckpointRefusal, OneFlippedBitIsCorrupt) {
  for (const std::size_t at : {std::size_t{40}, bytes_.size() / 3, bytes_.size() - 1}) {
    std::string bytes = bytes_;
    bytes[at] ^= 0x10;
    const std::string why = refusal(bytes);
    EXPECT_NE(why.find("ckpt: corrupt checkpoint"), std::string::npos) << at << ": " << why;
  }
}

TEST_F(CheckpointRefusal, AnotherFormatVersion) {
  const std::string readable = "; this binary reads versions " + std::to_string(kOldestReadableFormat) +
                               " to " + std::to_string(kCheckpointFormatVersion);
  for (const char version : {char{99}, char{kOldestReadableFormat - 1}}) {
    std::string bytes = bytes_;
    bytes[8] = version;
    EXPECT_NE(refusal(bytes).find("format version " + std::to_string(version) + readable), std::string::npos)
        << refusal(bytes);
  }
}

// The bytes in format 3: the payload without the branch record format 4 appends (here an empty string,
// its 8-byte count), labelled 3 and resealed.
std::string as_format_3(std::string bytes) {
  bytes.resize(bytes.size() - 8);
  const std::uint32_t three = 3;
  std::memcpy(bytes.data() + 8, &three, sizeof three);
  reseal_checkpoint(bytes);
  return bytes;
}

// The study's cube runs were started before format 4; their checkpoints can still be branched and
// replayed. A format-3 file holds the state of its format-4 twin, with no branch record.
TEST_F(CheckpointRefusal, FormatThreeIsReadAsARunThatIsNoBranch) {
  static_assert(kOldestReadableFormat == 3);
  Checkpoint old = decode_checkpoint(as_format_3(bytes_), "ckpt");
  EXPECT_TRUE(old.run.branched_from.empty());
  EXPECT_EQ(refusal(old), "");
  Checkpoint current = decode_checkpoint(bytes_, "ckpt");
  Stepper from_old(scene_, 1), from_current(scene_, 1);
  restore_checkpoint(from_old.solver, old, from_old.tracker);
  restore_checkpoint(from_current.solver, current, from_current.tracker);
  EXPECT_TRUE(from_old.state() == from_current.state());
  // A format-4 payload labelled 3 is one record too long for it.
  std::string mislabelled = bytes_;
  mislabelled[8] = 3;
  EXPECT_NE(refusal(mislabelled).find("followed by bytes that belong to no section"), std::string::npos)
      << refusal(mislabelled);
}

TEST_F(CheckpointRefusal, AnotherBinary) {
  Checkpoint c = decode_checkpoint(bytes_, "ckpt");
  CheckpointOrigin other = current_origin(scene_, "scene.cfg", {});
  other.binary_hash = "0123456789abcdef";
  try {
    check_checkpoint(c, other, scene_, "ckpt");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("written by another binary"), std::string::npos) << e.what();
  }
}

TEST_F(CheckpointRefusal, AnotherScene) {
  const Scene other =
      test::design1({"particles.shape=sphere", "fill.mass=0.15", "hopper.gate_open_start=0.02",
                     "hopper.gate_open_end=0.05", "time.end_time=0.25", "fill.seed=7"});
  try {
    check_checkpoint(decode_checkpoint(bytes_, "ckpt"), current_origin(other, "scene.cfg", {}), other,
                     "ckpt");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("written for another scene"), std::string::npos) << e.what();
  }
}

// A checksum made right over edited contents: the parser and the checks against the scene still refuse
// what does not fit, naming it, rather than crash.
TEST_F(CheckpointRefusal, EditedContentsWithAValidChecksum) {
  // Cut short inside the run section, length and checksum made to fit: the parser finds the end early.
  const std::string cut = reframed(bytes_.substr(0, bytes_.size() - 100));
  EXPECT_NE(refusal(cut).find("malformed checkpoint"), std::string::npos) << refusal(cut);
  // Pair indices beyond the bodies.
  Checkpoint c = decode_checkpoint(bytes_, "ckpt");
  ASSERT_GT(c.world.contacts.sphere_sphere.size(), 0u);
  c.world.contacts.sphere_sphere.b[0] = 100000;
  EXPECT_NE(refusal(c).find("does not fit the scene: pair"), std::string::npos) << refusal(c);
  // A neighbour basis position that is not a number (the fuzz target's second finding: it passed the
  // "farther than reach" test and reached the broad phase's cell index).
  Checkpoint nb = decode_checkpoint(bytes_, "ckpt");
  nb.basis.position[0].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(refusal(nb).find("the neighbour basis of body 0"), std::string::npos) << refusal(nb);
  // An orientation that is not a rotation (the fuzz target's finding: a scaled quaternion overflowed the
  // posed vertices, and the common plane then indexed vertex -1).
  Checkpoint q = decode_checkpoint(bytes_, "ckpt");
  ASSERT_GT(q.world.body_count(), 1u);
  q.world.orientation[1].coeffs() *= 1.001;
  EXPECT_NE(refusal(q).find("body 1 has an orientation that is not a unit quaternion"), std::string::npos)
      << refusal(q);
  // The flow stop's snapshots: ids and positions that do not pair up, and a next snapshot time the run's
  // catch-up loop would never reach from.
  Checkpoint snap = decode_checkpoint(bytes_, "ckpt");
  snap.run.position_snapshots.push_back(PositionSnapshot{0.01, {1, 2}, {Vec3::Zero()}});
  EXPECT_NE(refusal(snap).find("the flow stop's position snapshot 0"), std::string::npos) << refusal(snap);
  Checkpoint next = decode_checkpoint(bytes_, "ckpt");
  next.run.next_snapshot_time = -1e300;
  EXPECT_NE(refusal(next).find("the flow stop's next snapshot time"), std::string::npos) << refusal(next);
  next.run.next_snapshot_time = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(refusal(next).find("the flow stop's next snapshot time"), std::string::npos) << refusal(next);
}

// A rotating body whose angular momentum would overflow the next free rotation (the checkpoint fuzz
// target's finding: every number finite, the next orientation NaN, then the common plane indexed vertex
// -1) is refused, naming the body.
TEST(CheckpointState, AnAngularMomentumThatWouldOverflowTheTurnIsRefused) {
  const Scene scene = shape_scene("ps3", 0.25);
  Stepper run(scene, 1);
  run.step_to(300);
  const std::string bytes = run.checkpoint();
  EXPECT_NO_THROW(check_checkpoint_state(decode_checkpoint(bytes, "ckpt"), scene, "ckpt"));
  Checkpoint c = decode_checkpoint(bytes, "ckpt");
  ASSERT_TRUE(c.world.rotates[2]);
  c.world.angular_momentum[2] = Vec3(1e200, 0.0, 0.0);
  try {
    check_checkpoint_state(c, scene, "ckpt");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("body 2 turns more than 1000 rad in one step"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

// The fuzz target checkpoint_file starts from the seeds in fuzz/corpus/checkpoint_file/: written in an
// older format they would all stop at the version check and the campaign would test nothing past it.
// So every whole seed must decode in this binary's format and fit the scene it was written for (the
// fuzz harness's design-1 scenes), and the two reproducers must still reach their refusals.
TEST(CheckpointFuzzSeeds, AreOfThisFormatAndFitTheirScenes) {
  const std::string dir = std::string(POLYDEM_SOURCE_DIR) + "/fuzz/corpus/checkpoint_file/";
  const std::vector<Scene> scenes = fuzz::checkpoint_seed_scenes(POLYDEM_SOURCE_DIR);
  auto scene_of = [&](const Checkpoint& c) -> const Scene* {
    for (const Scene& s : scenes)
      if (s.input_hash == c.origin.scene_hash) return &s;
    return nullptr;
  };
  for (const char* name : {"spheres_settling.bin", "cubes_settling_0.22s.bin", "cubes_settling_0.52s.bin"}) {
    SCOPED_TRACE(name);
    // Older formats still read (format 3 since b93337f), so the header's version is checked itself.
    std::ifstream file(dir + name, std::ios::binary);
    char header[12] = {};
    file.read(header, sizeof header);
    std::uint32_t version = 0;
    std::memcpy(&version, header + 8, sizeof version);
    EXPECT_EQ(version, kCheckpointFormatVersion) << "an older format (remake it: fuzz/README.md)";
    const Checkpoint c = read_checkpoint(dir + name);
    const Scene* scene = scene_of(c);
    ASSERT_NE(scene, nullptr) << "written for a scene the harness does not load (remake it: fuzz/README.md)";
    EXPECT_NO_THROW(check_checkpoint_state(c, *scene, name));
  }
  for (const char* name : {"ubsan-nan-neighbour-basis.bin", "ubsan-nan-turn-vertex-minus-one.bin"}) {
    SCOPED_TRACE(name);
    const Checkpoint c = read_checkpoint(dir + name);  // decodes: the refusal comes later
    const Scene* scene = scene_of(c);
    ASSERT_NE(scene, nullptr);
    EXPECT_THROW(check_checkpoint_state(c, *scene, name), InputError);
  }
}

}  // namespace
}  // namespace polydem
