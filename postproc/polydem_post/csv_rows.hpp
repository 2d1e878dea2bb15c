// The one reader of a header-led CSV file (mass.csv, hopper_mass.csv): opens it, skips blank lines,
// requires the header, and hands each data row on with its line number, so every such reader names the
// file and line of a fault the same way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string_view>

namespace polydem {

struct CsvRows {
  bool header_seen = false;  // false: the file holds no non-blank line
  std::size_t count = 0;     // data rows handed on
};

// Throws InputError naming the file when it is missing or cannot be opened, file:line when its first
// non-blank line is not `header` or reading fails. `row` gets each later non-blank line, blanks
// trimmed; its own throws pass through. An empty file or one without rows is for the caller to judge.
CsvRows for_each_csv_row(const std::filesystem::path& file, std::string_view header,
                         const std::function<void(std::size_t line_number, std::string_view text)>& row);

// One field of a data row, refused with InputError at file:line as "<column> '<field>' <why>": a
// finite real that is not negative (a time or a mass; -0 is zero) and a count (an integer, not
// negative). A sign on either means a damaged file. mass.csv and hopper_mass.csv both read this way.
double nonnegative_real_field(const std::filesystem::path& file, std::size_t line_number,
                              std::string_view column, std::string_view field);
std::int64_t count_field(const std::filesystem::path& file, std::size_t line_number, std::string_view column,
                         std::string_view field);

}  // namespace polydem
