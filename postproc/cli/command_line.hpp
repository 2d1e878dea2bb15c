// How every polydem-post subcommand parses its command line (its options and its positional
// directories) and reports the errors of its input. One copy here, so that the messages are the same
// for every subcommand. The files they write go through write_text_file (polydem_post/text_file.hpp).
#pragma once

#include <initializer_list>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include <boost/program_options.hpp>

#include "polydem_post/errors.hpp"
#include "polydem_post/text_file.hpp"

namespace polydem {

// Parses `args` against `visible` plus hidden positional options named `positionals`, in their order
// (e.g. {"run-dir"}); a parse error becomes a RequestError ending "(see polydem-post COMMAND --help)".
// Checks nothing else: --help and a missing positional are for the caller, which knows its modes.
boost::program_options::variables_map parse_command_line(
    std::string_view command, const boost::program_options::options_description& visible,
    const std::vector<std::string>& args, std::initializer_list<const char*> positionals);

// Runs `body` (returning an exit code) and turns what the input or the request cannot give, an
// InputError or a RequestError, into one line on stderr, "polydem-post COMMAND: <what>", and exit
// code 2 (bad input, as polydem-post --help lists the codes). Anything else escapes: it is a bug,
// which main reports as one.
template <class Body>
int report_input_errors(std::string_view command, Body body) {
  try {
    return body();
  } catch (const InputError& error) {
    std::cerr << "polydem-post " << command << ": " << error.what() << '\n';
  } catch (const RequestError& error) {
    std::cerr << "polydem-post " << command << ": " << error.what() << '\n';
  }
  return 2;
}

}  // namespace polydem
