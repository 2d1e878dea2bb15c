#include "polydem_post/csv_rows.hpp"

#include <cmath>
#include <fstream>
#include <string>

#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"

namespace polydem {

CsvRows for_each_csv_row(const std::filesystem::path& file, std::string_view header,
                         const std::function<void(std::size_t line_number, std::string_view text)>& row) {
  if (!std::filesystem::is_regular_file(file)) throw InputError(file, "missing");
  std::ifstream stream(file);
  if (!stream) throw InputError(file, "cannot be opened");
  std::string line;
  std::size_t line_number = 0;
  CsvRows rows;
  while (std::getline(stream, line)) {
    ++line_number;
    const std::string_view text = trim_blanks(line);
    if (text.empty()) continue;
    if (!rows.header_seen) {
      if (text != header) {
        throw InputError(file, line_number,
                         "header is '" + std::string(text) + "', expected '" + std::string(header) + "'");
      }
      rows.header_seen = true;
      continue;
    }
    row(line_number, text);
    ++rows.count;
  }
  if (stream.bad()) throw InputError(file, line_number, "read error");
  return rows;
}

namespace {

[[noreturn]] void refuse_field(const std::filesystem::path& file, std::size_t line_number,
                               std::string_view column, std::string_view field, const char* why) {
  throw InputError(file, line_number,
                   std::string(column) + " '" + std::string(trim_blanks(field)) + "' " + why);
}

}  // namespace

double nonnegative_real_field(const std::filesystem::path& file, std::size_t line_number,
                              std::string_view column, std::string_view field) {
  const auto value = parse_double(field);
  if (!value || !std::isfinite(*value))
    refuse_field(file, line_number, column, field, "is not a finite number");
  if (*value < 0.0) refuse_field(file, line_number, column, field, "is negative");
  return *value;
}

std::int64_t count_field(const std::filesystem::path& file, std::size_t line_number, std::string_view column,
                         std::string_view field) {
  const auto value = parse_int64(field);
  if (!value) refuse_field(file, line_number, column, field, "is not an integer");
  if (*value < 0) refuse_field(file, line_number, column, field, "is negative");
  return *value;
}

}  // namespace polydem
