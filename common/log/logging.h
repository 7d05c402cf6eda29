#pragma once
// spdlog set-up shared by every executable: one named level from --log-level, output to stderr so
// that stdout stays free for machine-readable output (--describe, --json).

#include <string>
#include <string_view>
#include <vector>

namespace hvss::log {

// Names accepted by --log-level, in increasing severity.
const std::vector<std::string>& level_names();

// Configures the default spdlog logger (stderr, colour when a terminal) and sends libprotobuf's
// own log lines to it at debug level (logging.cc says why). Throws
// std::invalid_argument naming the level if it is not one of level_names().
void configure(std::string_view level);

}  // namespace hvss::log
