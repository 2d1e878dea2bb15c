#include "command_line.hpp"

#include "polydem_post/errors.hpp"

namespace po = boost::program_options;

namespace polydem {

po::variables_map parse_command_line(std::string_view command, const po::options_description& visible,
                                     const std::vector<std::string>& args,
                                     std::initializer_list<const char*> positionals) {
  po::options_description hidden;
  po::positional_options_description order;
  for (const char* name : positionals) {
    hidden.add_options()(name, po::value<std::string>());
    order.add(name, 1);
  }
  po::options_description all;
  all.add(visible).add(hidden);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(all).positional(order).run(), vm);
    po::notify(vm);
  } catch (const po::error& error) {
    throw RequestError(std::string(error.what()) + " (see polydem-post " + std::string(command) + " --help)");
  }
  return vm;
}

}  // namespace polydem
