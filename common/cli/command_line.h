#pragma once
// Shared command-line conventions of every hvss executable: --help, --log-level, and exit code 2
// with a clear message for unknown options or bad values (CLI11 parses; this maps its errors).

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace hvss::cli {

// Exit code for a command line the program cannot accept.
inline constexpr int kUsageError = 2;

// Adds --log-level to `app`, bound to `level` (default "info").
void add_log_level(CLI::App& app, std::string& level);

// Parses argv. Returns an exit code when the program should stop now (0 after --help, 2 after a
// usage error, with the message printed to stderr), nullopt when it should go on. Also configures
// logging from the --log-level that add_log_level registered.
std::optional<int> parse(CLI::App& app, int argc, char** argv, const std::string& log_level);

}  // namespace hvss::cli
