// The one reader of a header-led CSV file (mass.csv, hopper_mass.csv): opens it, skips blank lines,
// requires the header, and hands each data row on with its line number, so every such reader names the
// file and line of a fault the same way.
#pragma once

#include <cstddef>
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

}  // namespace polydem
