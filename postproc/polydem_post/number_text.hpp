// Numbers at the file boundary. Text written here round-trips exactly (shortest representation that
// reads back to the same double), so a time printed by postproc can be matched against the frames again;
// text read here must be a whole number token, so "1.5x" is an error rather than 1.5.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace polydem {

std::string shortest_text(double value);
// printf's %.*g: for people, not for reading back.
std::string significant_text(double value, int digits);

// Leading and trailing blanks are allowed; anything else that is not part of the number is not.
std::optional<double> parse_double(std::string_view text);
std::optional<std::int64_t> parse_int64(std::string_view text);

std::string_view trim_blanks(std::string_view text);

// Splits a CSV line at its commas into `fields` (as many as fit) and returns how many fields the line
// has, so a caller can name a wrong count. No quoting: the files read this way hold numbers only.
std::size_t split_csv_fields(std::string_view line, std::span<std::string_view> fields);

}  // namespace polydem
