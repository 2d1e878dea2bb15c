// A small design-1 fill run end to end through the run driver: nothing leaves before the gate opens,
// mass falls after, and at every record in-hopper + discharged = initial, exactly in the ledger's units.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "polydem/output_contract.hpp"
#include "polydem/run.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

struct Row {
  double time, in_hopper, discharged;
  long long bodies_in, bodies_out;
};

std::vector<Row> read_mass_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, contract::kMassCsvHeader);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    Row r{};
    char comma;
    std::istringstream s(line);
    s >> r.time >> comma >> r.in_hopper >> comma >> r.discharged >> comma >> r.bodies_in >> comma >>
        r.bodies_out;
    EXPECT_TRUE(s) << line;
    rows.push_back(r);
  }
  return rows;
}

TEST(HopperSmoke, MassLedgerAndDischarge) {
  const double open_start = 0.25;
  Solver solver(test::design1(test::small_hopper_overrides(0.8)), 2);
  const std::int64_t bodies = static_cast<std::int64_t>(solver.world().body_count());
  ASSERT_GT(bodies, 150);
  const fs::path dir = fs::temp_directory_path() / ("polydem_smoke_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  prepare_output_directory(dir, false);
  RunOptions options;
  options.output_directory = dir;
  const RunSummary summary = run(solver, options, std::cerr);
  EXPECT_EQ(summary.state_hash, solver.state_hash());

  // The solver's ledger is exact in integer nanograms.
  const HopperMass m = solver.hopper_mass();
  EXPECT_EQ(m.in_hopper_ng + m.discharged_ng, solver.world().initial_mass_ng);
  EXPECT_EQ(m.bodies_in_hopper + m.bodies_discharged, bodies);

  const std::vector<Row> rows = read_mass_csv(dir / contract::kMassCsvName);
  ASSERT_GT(rows.size(), 700u);
  const double initial = rows.front().in_hopper;
  for (const Row& r : rows) {
    EXPECT_EQ(r.bodies_in + r.bodies_out, bodies) << "t = " << r.time;
    EXPECT_NEAR(r.in_hopper + r.discharged, initial, 1e-11) << "t = " << r.time;
    if (r.time < open_start) {
      EXPECT_EQ(r.bodies_out, 0) << "t = " << r.time;
    }
  }
  // After opening the hopper drains: mass never rises and has fallen clearly by the end.
  for (std::size_t k = 1; k < rows.size(); ++k) EXPECT_LE(rows[k].in_hopper, rows[k - 1].in_hopper);
  EXPECT_LT(rows.back().in_hopper, 0.7 * initial);
  EXPECT_GT(solver.world().removed_count, 0);

  // 0.8 s at 0.05 s per frame: 17 frames, all listed in the collection.
  EXPECT_EQ(summary.frames, 17);
  std::ifstream pvd(dir / contract::kPvdName);
  std::stringstream text;
  text << pvd.rdbuf();
  EXPECT_NE(text.str().find("particles_000016.vtu"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "walls_000016.vtu"));
  EXPECT_TRUE(fs::exists(dir / contract::kRunJsonName));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace polydem
