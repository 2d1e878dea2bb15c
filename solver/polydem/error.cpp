#include "polydem/error.hpp"

namespace polydem {

std::string input_location(const std::string& file, int line, const std::string& key) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  if (!key.empty()) out += (out.empty() ? "" : ": ") + key;
  return out;
}

}  // namespace polydem
