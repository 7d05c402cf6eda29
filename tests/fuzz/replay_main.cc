// Replay driver for compilers without libFuzzer (the GCC builds): feeds every file of the given
// folders (the seed corpus and the saved crash inputs of one target) to the target's
// LLVMFuzzerTestOneInput once, so every input that ever crashed stays a regression test in every
// build. Folders that do not exist are skipped (a target may have no regressions yet), but at
// least one input must be found, so a wrong path cannot pass silently. Usage: replay DIR...

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) {
    std::error_code ec;
    if (!std::filesystem::is_directory(argv[i], ec)) {
      std::printf("replay: %s: no such folder, skipped\n", argv[i]);
      continue;
    }
    for (const auto& e : std::filesystem::directory_iterator(argv[i])) {
      if (e.is_regular_file()) files.push_back(e.path());
    }
  }
  // Sorted: the same order every run, so a failure is reproducible from the log.
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "replay: no inputs found\n");
    return 1;
  }
  for (const auto& f : files) {
    std::ifstream is(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
    if (!is.good() && !is.eof()) {
      std::fprintf(stderr, "replay: cannot read %s\n", f.c_str());
      return 1;
    }
    // Printed before the call, so a crash names its input.
    std::printf("replay: %s (%zu bytes)\n", f.c_str(), bytes.size());
    std::fflush(stdout);
    // A copy of exactly `size` bytes, like libFuzzer's, so ASan sees reads past the end.
    std::vector<uint8_t> data(bytes.begin(), bytes.end());
    LLVMFuzzerTestOneInput(data.data(), data.size());
  }
  std::printf("replay: %zu inputs, no failure\n", files.size());
  return 0;
}
