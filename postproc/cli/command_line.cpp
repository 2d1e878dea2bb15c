#include "command_line.hpp"

#include "polydem_post/errors.hpp"

namespace po = boost::program_options;

namespace polydem {

po::variables_map parse_command_line(std::string_view command, const po::options_description& visible,
                                     const std::vector<std::string>& args, const char* positional) {
  po::options_description hidden;
  hidden.add_options()(positional, po::value<std::string>());
  po::options_description all;
  all.add(visible).add(hidden);
  po::positional_options_description order;
  order.add(positional, 1);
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
