#pragma once
// PNG snapshot of the deformed scene for the README and reports. The rendering itself is
// bench/plots/render_snapshot.py (Debian's python3-matplotlib, already a dependency for the
// charts): it reads the observer's .vtu files, so the picture shows exactly what the series on
// disk holds and no image or GL library enters the C++ build. This runs it as a child process.

#include <filesystem>
#include <string>
#include <vector>

namespace hvss::observe {

struct SnapshotRequest {
  std::filesystem::path python = "/usr/bin/python3";
  std::filesystem::path script;  // default_render_script() unless given
  std::vector<std::filesystem::path> vtu_files;
  std::filesystem::path png;
  std::string title;
};

// The script in this source tree (compiled in; --png-script overrides it for installed copies).
std::filesystem::path default_render_script();

// Runs `python script --out png --title title files...` and waits. Throws std::runtime_error
// saying what failed: interpreter or script missing, the script's exit code (its own message,
// e.g. matplotlib not installed, is on stderr), or no PNG written.
void render_snapshot(const SnapshotRequest& request);

}  // namespace hvss::observe
