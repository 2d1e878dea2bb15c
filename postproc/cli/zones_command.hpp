// `polydem-post zones`: flow zones of one run (RUN_DIR) or the table over a study results tree
// (--table RESULTS_DIR). The analysis is in polydem_post/zone_analysis.hpp; this file parses options,
// prints, and maps failures to the exit codes every polydem-post command shares.
#pragma once

#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "polydem_post/zone_analysis.hpp"

namespace polydem {

// The options of the zone analysis itself (window, grid, criterion), shared by `zones` and by `archive`,
// which keeps a run's zones row measured with them.
void add_zone_analysis_options(boost::program_options::options_description_easy_init option);
ZoneOptions zone_analysis_options(const boost::program_options::variables_map& vm);

// args: the words after "zones". Returns the exit code: 0 a verdict (or --help); 2 bad usage, bad or
// unfinished input, or a run with not enough bodies for a verdict (the message says which count fell
// short). Errors print one line to stderr starting "polydem-post zones: ". Anything else that escapes is
// a bug (the caller reports it as exit 70).
int run_zones_command(const std::vector<std::string>& args);

}  // namespace polydem
