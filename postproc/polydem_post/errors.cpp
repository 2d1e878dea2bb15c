#include "polydem_post/errors.hpp"

namespace polydem {

InputError::InputError(const std::filesystem::path& file, const std::string& what)
    : std::runtime_error(file.string() + ": " + what), file_(file) {}

InputError::InputError(const std::filesystem::path& file, std::size_t line, const std::string& what)
    : std::runtime_error(file.string() + ":" + std::to_string(line) + ": " + what), file_(file) {}

}  // namespace polydem
