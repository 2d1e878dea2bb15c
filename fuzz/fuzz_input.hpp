// What every fuzz harness shares. libFuzzer hands a harness bytes in memory, but the entry points under
// test take paths: VTK's readers open files themselves and the scene loader resolves meshes against the
// scene file's directory. So each input is written to a file in a directory of this process under
// /dev/shm (memory, not disk, at thousands of inputs per second), removed when the process exits
// normally; after a crash it stays, and scripts/fuzz.sh removes it.
//
// A harness accepts the documented errors of its entry point (InputError) and nothing else: any other
// exception escapes and libFuzzer reports it, because the command-line tools would turn it into an
// internal error (exit 70). What a reader returns is checked with fuzz_check, so "no crash" also means
// "no silently wrong result".
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace polydem::fuzz {

// The per-process scratch directory, created on first use.
const std::filesystem::path& scratch_directory();

// Writes the bytes to `relative` inside scratch_directory() (creating parent directories), replacing an
// earlier input, and returns the file's path.
std::filesystem::path write_input(const std::filesystem::path& relative, const std::uint8_t* data,
                                  std::size_t size);

std::string_view as_text(const std::uint8_t* data, std::size_t size);

// Aborts with the message when `ok` is false: a result that violates the entry point's own contract.
void fuzz_check(bool ok, std::string_view what);

}  // namespace polydem::fuzz
