#include "polydem_post/mass_csv.hpp"

#include <array>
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

        std::array<double, 3> reals{};
        for (std::size_t column = 0; column < 3; ++column)
          reals[column] = nonnegative_real_field(file, line_number, kColumnNames[column], fields[column]);
        std::array<std::int64_t, 2> counts{};
        for (std::size_t column = 3; column < kColumns; ++column)
          counts[column - 3] = count_field(file, line_number, kColumnNames[column], fields[column]);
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
