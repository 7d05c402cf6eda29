#pragma once
// A child process for the tests that run the real programs (integration, faults): started with
// posix_spawn, stdout and stderr in a log file, optional extra environment variables, killed
// (SIGKILL) and reaped if still running when the object goes. Tests that talk DDS remove
// CYCLONEDDS_URI from their own environment first, so a child without extra variables uses the
// programs' embedded loopback-only configuration (common/transport/dds_config.h).

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hvss::testing {

class ChildProcess {
 public:
  // `program` is a file name in the build's bin directory (HVSS_BIN_DIR). `env` is added to (and
  // overrides) the test's environment for this child only.
  ChildProcess(const std::string& program, const std::vector<std::string>& args,
               const std::filesystem::path& log,
               const std::map<std::string, std::string>& env = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  void signal(int sig) const;

  // Exit code within `timeout`, or nullopt while still running; killed by a signal: -signal.
  std::optional<int> wait(std::chrono::milliseconds timeout);

  std::string log() const;

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// The whole file as text ("" when it cannot be read).
std::string read_text(const std::filesystem::path& file);

}  // namespace hvss::testing
