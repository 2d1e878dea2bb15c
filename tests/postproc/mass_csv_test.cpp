#include <gtest/gtest.h>

#include <string>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/mass_csv.hpp"
#include "synthetic_run.hpp"

namespace polydem {
namespace {

const std::string kHeader = std::string(contract::kMassCsvHeader) + "\n";

// The message of the InputError that reading `text` as mass.csv throws, or "" if none is thrown.
std::string error_for(const ScratchDir& dir, const std::string& text) {
  const auto file = dir.path() / "mass.csv";
  write_text(file, text);
  try {
    read_mass_csv(file);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(MassCsv, ReadsRowsSkippingBlankLinesAndCarriageReturns) {
  ScratchDir dir;
  const auto file = dir.path() / "mass.csv";
  write_text(file, kHeader + "0,10,0,40,0\r\n\n0.5, 9.75 ,0.25,39,1\n1e-1,+9.5,0.5,38,2\n");
  EXPECT_THROW(read_mass_csv(file), InputError) << "time 0.1 after 0.5 goes backwards";
  write_text(file, kHeader + "0,10,0,40,0\r\n\n0.5, 9.75 ,0.25,39,1\n1.5e0,+9.5,0.5,38,2\n");
  const MassCsv csv = read_mass_csv(file);
  ASSERT_EQ(csv.time.size(), 3u);
  EXPECT_EQ(csv.time[2], 1.5);
  EXPECT_EQ(csv.mass_in_hopper[1], 9.75);
  EXPECT_EQ(csv.mass_in_hopper[2], 9.5);
  EXPECT_EQ(csv.discharged_mass[1], 0.25);
  EXPECT_EQ(csv.bodies_in_hopper[2], 38);
  EXPECT_EQ(csv.bodies_discharged[2], 2);
}

TEST(MassCsv, BadNumberNamesFileLineAndColumn) {
  ScratchDir dir;
  // Line 4 (header is line 1, and the blank line 3 still counts).
  const std::string message = error_for(dir, kHeader + "0,10,0,40,0\n\n0.5,9.7x,0.3,39,1\n");
  const std::string where = (dir.path() / "mass.csv").string() + ":4: ";
  EXPECT_EQ(message, where + "mass_in_hopper_kg '9.7x' is not a finite number");
}

TEST(MassCsv, RejectsMalformedRows) {
  ScratchDir dir;
  const std::string where = (dir.path() / "mass.csv").string();
  EXPECT_EQ(error_for(dir, kHeader + "0,10,0,40\n"),
            where + ":2: expected 5 comma-separated fields, found 4");
  EXPECT_EQ(error_for(dir, kHeader + "0,10,0,40,0,7\n"),
            where + ":2: expected 5 comma-separated fields, found 6");
  EXPECT_EQ(error_for(dir, kHeader + "0,nan,0,40,0\n"),
            where + ":2: mass_in_hopper_kg 'nan' is not a finite number");
  EXPECT_EQ(error_for(dir, kHeader + "0,10,0,40.5,0\n"),
            where + ":2: bodies_in_hopper '40.5' is not an integer");
  EXPECT_EQ(error_for(dir, kHeader + "1,10,0,40,0\n0.5,10,0,40,0\n"),
            where + ":3: time_s 0.5 is earlier than the previous row's 1");
  EXPECT_EQ(error_for(dir, kHeader + "0,,0,40,0\n"),
            where + ":2: mass_in_hopper_kg '' is not a finite number");
}

// Found by fuzz/mass_csv_fuzzer.cpp: a mass of -92233720368547758081 kg was accepted, and so were negative
// counts and times; none can come from the solver, and each would make a wrong table downstream.
TEST(MassCsv, RejectsNegativeValues) {
  ScratchDir dir;
  const std::string where = (dir.path() / "mass.csv").string();
  EXPECT_EQ(error_for(dir, kHeader + "0,-92233720368547758081,0,3,0\n0,1,2,1,2\n"),
            where + ":2: mass_in_hopper_kg '-92233720368547758081' is negative");
  EXPECT_EQ(error_for(dir, kHeader + "0,10,0,-9223372036854775808,0\n"),
            where + ":2: bodies_in_hopper '-9223372036854775808' is negative");
  EXPECT_EQ(error_for(dir, kHeader + "0,10,0,40,-1\n"), where + ":2: bodies_discharged '-1' is negative");
  EXPECT_EQ(error_for(dir, kHeader + "0,-1e-300,0,40,0\n"),
            where + ":2: mass_in_hopper_kg '-1e-300' is negative");
  EXPECT_EQ(error_for(dir, kHeader + "0,10,-2,40,0\n"), where + ":2: discharged_mass_kg '-2' is negative");
  EXPECT_EQ(error_for(dir, kHeader + "-0.5,10,0,40,0\n"), where + ":2: time_s '-0.5' is negative");
  // Negative zero is zero.
  EXPECT_EQ(error_for(dir, kHeader + "-0,10,-0,40,0\n"), "");
}

TEST(MassCsv, RejectsWrongHeaderEmptyAndMissingFiles) {
  ScratchDir dir;
  const std::string where = (dir.path() / "mass.csv").string();
  EXPECT_EQ(error_for(dir, "time,mass\n0,1\n"),
            where + ":1: header is 'time,mass', expected '" + std::string(contract::kMassCsvHeader) + "'");
  EXPECT_EQ(error_for(dir, kHeader), where + ": has a header but no data rows");
  EXPECT_NE(error_for(dir, "").find("empty"), std::string::npos);
  try {
    read_mass_csv(dir.path() / "absent.csv");
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), (dir.path() / "absent.csv").string() + ": missing");
  }
}

}  // namespace
}  // namespace polydem
