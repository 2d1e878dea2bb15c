#include "polydem_post/number_text.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <system_error>

namespace polydem {

std::string shortest_text(double value) {
  std::array<char, 32> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  // 32 characters hold every double's shortest form, so this cannot fail.
  return ec == std::errc{} ? std::string(buffer.data(), end) : std::string("?");
}

std::string significant_text(double value, int digits) {
  std::array<char, 64> buffer{};
  const int length = std::snprintf(buffer.data(), buffer.size(), "%.*g", digits, value);
  const int kept = std::clamp(length, 0, static_cast<int>(buffer.size()) - 1);
  return std::string(buffer.data(), static_cast<std::size_t>(kept));
}

std::string_view trim_blanks(std::string_view text) {
  constexpr std::string_view kBlanks = " \t\r\n";
  const auto first = text.find_first_not_of(kBlanks);
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(kBlanks);
  return text.substr(first, last - first + 1);
}

namespace {

template <typename Number>
std::optional<Number> parse_whole(std::string_view text) {
  const std::string_view token = trim_blanks(text);
  if (token.empty()) return std::nullopt;
  // from_chars rejects a leading '+', which hand-written and other tools' files may carry.
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (*first == '+') {
    ++first;
    if (first == last || *first == '-') return std::nullopt;
  }
  Number value{};
  const auto [end, ec] = std::from_chars(first, last, value);
  if (ec != std::errc{} || end != last) return std::nullopt;
  return value;
}

}  // namespace

std::optional<double> parse_double(std::string_view text) {
  return parse_whole<double>(text);
}

std::optional<std::int64_t> parse_int64(std::string_view text) {
  return parse_whole<std::int64_t>(text);
}

std::size_t split_csv_fields(std::string_view line, std::span<std::string_view> fields) {
  std::size_t count = 0;
  while (true) {
    const auto comma = line.find(',');
    if (count < fields.size()) fields[count] = line.substr(0, comma);
    ++count;
    if (comma == std::string_view::npos) return count;
    line.remove_prefix(comma + 1);
  }
}

}  // namespace polydem
