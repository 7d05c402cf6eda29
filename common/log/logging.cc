#include "common/log/logging.h"

#include <google/protobuf/stubs/logging.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <stdexcept>

namespace hvss::log {
namespace {

// libprotobuf writes its own lines to stderr, one per event: an ERROR for every received string
// field with invalid UTF-8, so a malformed peer at 1 kHz would write 1000 lines a second. The
// caller already reports what matters (the transport drops and counts a message that does not
// parse, and says so in the summary), so protobuf's lines go to the debug level; a FATAL one is
// still shown before protobuf aborts.
void protobuf_to_spdlog(google::protobuf::LogLevel level, const char* file, int line,
                        const std::string& message) {
  if (level == google::protobuf::LOGLEVEL_FATAL) {
    spdlog::critical("libprotobuf {}:{}: {}", file, line, message);
  } else {
    spdlog::debug("libprotobuf {}:{}: {}", file, line, message);
  }
}

}  // namespace

const std::vector<std::string>& level_names() {
  static const std::vector<std::string> names{"trace", "debug", "info", "warn", "error", "off"};
  return names;
}

void configure(std::string_view level) {
  const auto parsed = spdlog::level::from_str(std::string(level));
  // from_str maps unknown names to "off"; only accept "off" when it was asked for.
  if (parsed == spdlog::level::off && level != "off") {
    throw std::invalid_argument("unknown log level '" + std::string(level) +
                                "' (use trace, debug, info, warn, error or off)");
  }
  auto logger = spdlog::stderr_color_mt("hvss");
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  logger->set_level(parsed);
  spdlog::set_default_logger(logger);
  google::protobuf::SetLogHandler(&protobuf_to_spdlog);
}

}  // namespace hvss::log
