#include "client/observe/snapshot_renderer.h"

#include <spawn.h>
#include <sys/wait.h>

#include <csignal>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

extern char** environ;

namespace hvss::observe {

std::filesystem::path default_render_script() { return HVSS_RENDER_SNAPSHOT_SCRIPT; }

void render_snapshot(const SnapshotRequest& request) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(request.python, ec)) {
    throw std::runtime_error("--png: " + request.python.string() +
                             " not found (install python3-matplotlib: deploy/setup.sh)");
  }
  const fs::path script = request.script.empty() ? default_render_script() : request.script;
  if (!fs::is_regular_file(script, ec)) {
    throw std::runtime_error("--png: render script " + script.string() +
                             " not found (give it with --png-script)");
  }
  if (request.vtu_files.empty()) throw std::runtime_error("--png: no mesh to render");
  std::vector<std::string> args{request.python.string(), script.string(), "--out",
                                request.png.string(),    "--title",       request.title};
  for (const auto& f : request.vtu_files) args.push_back(f.string());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  fs::remove(request.png, ec);  // so a stale picture is never taken for this run's
  // The observer blocks SIGINT/SIGTERM in all its threads (common/cli/signal_stop.h) and a child
  // would inherit that mask: give the script the default one so it can be interrupted.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], nullptr, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  if (rc != 0)
    throw std::runtime_error("--png: cannot start " + args[0] + ": " + std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("--png: waitpid failed");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("--png: " + script.filename().string() + " failed (" +
                             (WIFEXITED(status)
                                  ? "exit code " + std::to_string(WEXITSTATUS(status))
                                  : "killed by signal " + std::to_string(WTERMSIG(status))) +
                             "; its message is above)");
  }
  if (!fs::is_regular_file(request.png, ec) || fs::file_size(request.png, ec) == 0) {
    throw std::runtime_error("--png: " + request.png.string() + " was not written");
  }
}

}  // namespace hvss::observe
