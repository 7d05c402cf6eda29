#pragma once
// A real child process for the integration tests (server, clients, observers; also under
// `ip netns exec`): stdout and stderr into a log file, killed (SIGKILL) if still running when the
// object goes. Tests link tests/support/child_process.cc.

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <sys/types.h>

namespace hvss::testing {

class Child {
 public:
  // argv[0] is the executable's path. `env` entries "NAME=VALUE" are set (replacing the
  // inherited value), entries "NAME" are removed from the inherited environment.
  Child(std::vector<std::string> argv, const std::filesystem::path& log,
        const std::vector<std::string>& env = {});
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }
  void signal(int sig) const;

  // Exit code within `timeout`, or nullopt while still running (killed by a signal: -signal).
  std::optional<int> wait(std::chrono::milliseconds timeout);

  std::string log() const;

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// argv of an hvss executable of this build (tests get HVSS_BIN_DIR from hvss_add_test).
#ifdef HVSS_BIN_DIR
inline std::vector<std::string> hvss_command(const std::string& program,
                                             const std::vector<std::string>& args) {
  std::vector<std::string> argv{std::string(HVSS_BIN_DIR) + "/" + program};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}
#endif

// Whole file as text ("" if it cannot be read).
std::string read_text(const std::filesystem::path& file);

}  // namespace hvss::testing
