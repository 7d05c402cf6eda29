#pragma once
// A program of the build (HVSS_BIN_DIR) run as a child process for the tests that start the real
// binaries (integration, multiseat, security, hosts, ...): stdout and stderr go to a log file, and
// a child still running when the object goes is killed (SIGKILL) and reaped, so no test leaves a
// process. Header-only: HVSS_BIN_DIR comes from hvss_add_test.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

extern char** environ;

namespace hvss::testing {

// Whole file as text ("" if it cannot be read).
inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A child process with stdout and stderr in `log`; killed (SIGKILL) if still running at the end.
// `env` entries "NAME=VALUE" are set (replacing an inherited value), entries "NAME" remove an
// inherited variable (e.g. CYCLONEDDS_URI, so the child uses the embedded loopback config).
class Child {
 public:
  // `program` of this build (HVSS_BIN_DIR) with its arguments.
  Child(const std::string& program, const std::vector<std::string>& args,
        const std::filesystem::path& log, const std::vector<std::string>& env = {})
      : Child(command(program, args), log, env) {}

  // Any command: argv[0] is the executable's path (e.g. /usr/sbin/ip netns exec NS ...). With
  // own_group the child leads a process group of its own, and the whole group is killed at the
  // end (a browser and the processes it forks).
  Child(std::vector<std::string> argv_s, const std::filesystem::path& log,
        const std::vector<std::string>& env = {}, bool own_group = false)
      : log_(log), own_group_(own_group) {
    std::vector<std::string> env_s;
    for (char** e = environ; *e; ++e) {
      const std::string entry(*e);
      const std::string name = entry.substr(0, entry.find('='));
      bool replaced = false;
      for (const auto& x : env) replaced = replaced || x.substr(0, x.find('=')) == name;
      if (!replaced) env_s.push_back(entry);
    }
    for (const auto& x : env) {
      if (x.find('=') != std::string::npos) env_s.push_back(x);
    }
    std::vector<char*> argv, envp;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    for (auto& e : env_s) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    if (own_group) {
      posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
      posix_spawnattr_setpgroup(&attr, 0);
    }
    const int rc = posix_spawn(&pid_, argv[0], &actions, &attr, argv.data(), envp.data());
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) pid_ = -1;
  }
  ~Child() { kill_now(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // argv of `program` of this build.
  static std::vector<std::string> command(const std::string& program,
                                          const std::vector<std::string>& args) {
    std::vector<std::string> argv{std::string(HVSS_BIN_DIR) + "/" + program};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }

  // SIGKILL (to the group with own_group: even after the leader ended) and reap. Idempotent.
  void kill_now() {
    if (pid_ > 0 && own_group_ && !group_killed_) {
      kill(-pid_, SIGKILL);
      group_killed_ = true;
    }
    if (pid_ > 0 && !status_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      status_ = -SIGKILL;
    }
  }
  void signal(int sig) const {
    if (pid_ > 0 && !status_) kill(pid_, sig);
  }

  // Exit code within `timeout`, or nullopt (still running, or killed by a signal: -signal).
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!status_ && pid_ > 0) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
        break;
      }
      if (std::chrono::steady_clock::now() > end) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return status_;
  }

  std::string log() const { return read_text(log_); }

 private:
  std::filesystem::path log_;
  bool own_group_ = false, group_killed_ = false;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// Succeeds when `child` ends within `timeout` with exit code `code`; otherwise says what it did,
// with its log: ASSERT_TRUE(exits_with(server, 0, 30s)).
inline ::testing::AssertionResult exits_with(Child& child, int code,
                                             std::chrono::milliseconds timeout) {
  const auto got = child.wait(timeout);
  if (!got) {
    return ::testing::AssertionFailure() << "still running after " << timeout.count() << " ms\n"
                                         << child.log();
  }
  if (*got != code) {
    return ::testing::AssertionFailure() << "exit code " << *got << ", expected " << code << "\n"
                                         << child.log();
  }
  return ::testing::AssertionSuccess();
}

inline nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return nullptr;
  return nlohmann::json::parse(in, nullptr, false);
}

}  // namespace hvss::testing
