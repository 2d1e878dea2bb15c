// How every polydem-post subcommand parses its command line: its options and one positional directory.
// One copy here, so that the messages are the same for discharge, tables, plot, zones and heap. The
// files they write go through write_text_file (polydem_post/text_file.hpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <boost/program_options.hpp>

#include "polydem_post/text_file.hpp"

namespace polydem {

// Parses `args` against `visible` plus one hidden positional option `positional` (e.g. "run-dir"); a
// parse error becomes a RequestError ending "(see polydem-post COMMAND --help)". Checks nothing else:
// --help and a missing positional are for the caller, which knows its modes.
boost::program_options::variables_map parse_command_line(
    std::string_view command, const boost::program_options::options_description& visible,
    const std::vector<std::string>& args, const char* positional);

}  // namespace polydem
