// Every output file is written under a temporary name in its final directory and renamed into place, so
// a run killed at any moment leaves either the previous complete file or the new complete one.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace polydem {

// Calls write(temp_path), then renames temp_path to path. Throws std::runtime_error naming the file when
// writing or renaming fails; the temporary is removed in that case.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temp_path)>& write);

// Convenience for text content.
void write_text_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace polydem
