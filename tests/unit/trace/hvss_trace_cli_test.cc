// hvss-trace as a program: `check` says valid or names the damaged record and byte; `csv`
// exports the good rows as the CSV a *.csv trace holds; bad command lines exit 2.
#include "common/trace/record_framing.h"
#include "common/trace/trace_file_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

struct ToolRun {
  int code;
  std::string out;
};

class HvssTraceCli : public testing::Test {
 protected:
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override { fs::remove_all(dir_); }

  ToolRun run(const std::string& args) const {
    const auto log = dir_ / "log";
    const std::string cmd =
        std::string(HVSS_BIN_DIR) + "/hvss-trace " + args + " > " + log.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(log)};
  }
  static std::string slurp(const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Three rows; returns the offset where the last row's record starts.
  std::uint64_t write(const fs::path& f) const {
    hvss::trace::TraceFileWriter w(f, {"test", {"t_s", "x_m"}, "cli_test"});
    for (int i = 0; i < 2; ++i) {
      const double row[] = {i * 0.5, -i * 0.25};
      w.append(row);
    }
    w.flush();
    const auto last = fs::file_size(f);
    const double row[] = {1.0, 7.0};
    w.append(row);
    return last;
  }

  fs::path dir_ = fs::temp_directory_path() / ("hvss_trace_cli_" + std::to_string(::getpid()));
};

TEST_F(HvssTraceCli, CheckSaysValid) {
  const auto f = dir_ / "ok.trace";
  write(f);
  const auto r = run("check " + f.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("valid: test trace by cli_test, 2 columns, 3 rows"));
}

TEST_F(HvssTraceCli, CheckNamesTheTornRecordAndItsOffset) {
  const auto f = dir_ / "torn.trace";
  const auto last = write(f);
  fs::resize_file(f, fs::file_size(f) - 3);  // kill -9 in the middle of the last record
  const auto r = run("check " + f.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_THAT(r.out,
              HasSubstr("damaged at record 3 at byte " + std::to_string(last) + ": truncated"));
  EXPECT_THAT(r.out, HasSubstr("the 2 rows before it"));
  // The export keeps the good rows and says where it stopped.
  const auto e = run("csv " + f.string() + " -o " + (dir_ / "torn.csv").string());
  EXPECT_EQ(e.code, 0) << e.out;
  EXPECT_EQ(slurp(dir_ / "torn.csv"), "t_s,x_m\n0,0\n0.5,-0.25\n");
  EXPECT_THAT(e.out, HasSubstr("record 3 at byte " + std::to_string(last)));
}

TEST_F(HvssTraceCli, CheckNamesAFlippedByte) {
  const auto f = dir_ / "flip.trace";
  const auto last = write(f);
  std::string b = slurp(f);
  b[last + 6] = static_cast<char>(b[last + 6] ^ 0x01);
  std::ofstream(f, std::ios::binary | std::ios::trunc) << b;
  const auto r = run("check " + f.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("record 3 at byte " + std::to_string(last) + ": checksum mismatch"));
}

TEST_F(HvssTraceCli, CsvToStdoutAndErrors) {
  const auto f = dir_ / "ok.trace";
  write(f);
  const auto r = run("csv " + f.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, "t_s,x_m\n0,0\n0.5,-0.25\n1,7\n");
  std::ofstream(dir_ / "plain.csv") << "t_s,x_m\n0,1\n";
  const auto n = run("check " + (dir_ / "plain.csv").string());
  EXPECT_EQ(n.code, 1) << n.out;
  EXPECT_THAT(n.out, HasSubstr("not an hvss trace file"));
  EXPECT_EQ(run("check").code, 2);
  EXPECT_EQ(run("frobnicate x").code, 2);
  EXPECT_EQ(run("").code, 2);
}

}  // namespace
