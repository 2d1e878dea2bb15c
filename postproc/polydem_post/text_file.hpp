// The one writer of the text files polydem-post leaves behind (tables, CSVs, JSON summaries): whole or
// not at all, so that a reader, or a workflow that checks for the file, never takes half a file for a
// result.
#pragma once

#include <filesystem>
#include <string>

namespace polydem {

// Writes `text` to `file` through a temporary file beside it (file + ".tmp"), renamed over `file` once it
// is whole; a failed write removes the temporary file and leaves any earlier `file` as it was. Throws
// RequestError naming the file when it cannot be written.
void write_text_file(const std::filesystem::path& file, const std::string& text);

}  // namespace polydem
