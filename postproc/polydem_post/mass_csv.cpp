#include "polydem_post/mass_csv.hpp"

#include <array>
#include <cmath>
#include <string>
#include <string_view>

#include "polydem/output_contract.hpp"
#include "polydem_post/csv_rows.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"

namespace polydem {

namespace {

constexpr std::size_t kColumns = 5;
constexpr std::array<std::string_view, kColumns> kColumnNames = {
    "time_s", "mass_in_hopper_kg", "discharged_mass_kg", "bodies_in_hopper", "bodies_discharged"};
// Columns are taken by position below; if the contract's header changes, this reader must change too.
static_assert(contract::kMassCsvHeader ==
              "time_s,mass_in_hopper_kg,discharged_mass_kg,bodies_in_hopper,bodies_discharged");

// A field of mass.csv refused, "<column> '<field>' <why>" at its file and line.
[[noreturn]] void refuse_field(const std::filesystem::path& file, std::size_t line_number, std::size_t column,
                               std::string_view field, const char* why) {
  throw InputError(file, line_number,
                   std::string(kColumnNames[column]) + " '" + std::string(trim_blanks(field)) + "' " + why);
}

}  // namespace

MassCsv read_mass_csv(const std::filesystem::path& file) {
  MassCsv csv;
  csv.file = file;
  const CsvRows rows =
      for_each_csv_row(file, contract::kMassCsvHeader, [&](std::size_t line_number, std::string_view text) {
        std::array<std::string_view, kColumns> fields{};
        const std::size_t count = split_csv_fields(text, fields);
        if (count != kColumns) {
          throw InputError(file, line_number,
                           "expected " + std::to_string(kColumns) + " comma-separated fields, found " +
                               std::to_string(count));
        }

        const auto refuse = [&](std::size_t column, const char* why) {
          refuse_field(file, line_number, column, fields[column], why);
        };
        std::array<double, 3> reals{};
        for (std::size_t column = 0; column < 3; ++column) {
          const auto value = parse_double(fields[column]);
          if (!value || !std::isfinite(*value)) refuse(column, "is not a finite number");
          // Times, masses and counts are never negative: a sign means a damaged file (-0 is zero).
          if (*value < 0.0) refuse(column, "is negative");
          reals[column] = *value;
        }
        std::array<std::int64_t, 2> counts{};
        for (std::size_t column = 3; column < kColumns; ++column) {
          const auto value = parse_int64(fields[column]);
          if (!value) refuse(column, "is not an integer");
          if (*value < 0) refuse(column, "is negative");
          counts[column - 3] = *value;
        }
        if (!csv.time.empty() && reals[0] < csv.time.back()) {
          throw InputError(file, line_number,
                           "time_s " + shortest_text(reals[0]) + " is earlier than the previous row's " +
                               shortest_text(csv.time.back()));
        }
        csv.time.push_back(reals[0]);
        csv.mass_in_hopper.push_back(reals[1]);
        csv.discharged_mass.push_back(reals[2]);
        csv.bodies_in_hopper.push_back(counts[0]);
        csv.bodies_discharged.push_back(counts[1]);
      });
  if (!rows.header_seen)
    throw InputError(file, "empty; expected the header " + std::string(contract::kMassCsvHeader));
  if (rows.count == 0) throw InputError(file, "has a header but no data rows");
  return csv;
}

}  // namespace polydem
