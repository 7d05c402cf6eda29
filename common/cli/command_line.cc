#include "common/cli/command_line.h"

#include "common/log/logging.h"

#include <iostream>

namespace hvss::cli {

void add_log_level(CLI::App& app, std::string& level) {
  app.add_option("--log-level", level, "Log level: trace, debug, info, warn, error, off")
      ->check(CLI::IsMember(log::level_names()))
      ->capture_default_str();
}

std::optional<int> parse(CLI::App& app, int argc, char** argv, const std::string& log_level) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << app.get_name() << ": " << e.what() << "\n"
              << "Run '" << app.get_name() << " --help' for the options.\n";
    return kUsageError;
  }
  log::configure(log_level);
  return std::nullopt;
}

}  // namespace hvss::cli
