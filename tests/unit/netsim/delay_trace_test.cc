// Parsing of recorded delay traces (common/netsim/delay_trace.h): good input, and every kind of bad
// input rejected with the file and line.
#include "common/netsim/delay_trace.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace {

using hvss::netsim::DelayTrace;
using hvss::netsim::load_delay_trace;
using hvss::netsim::parse_delay_trace;

DelayTrace parse(const std::string& text) {
  std::istringstream in(text);
  return parse_delay_trace(in, "t.csv");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(DelayTrace, ParsesDelaysLossesCommentsAndExtraColumns) {
  const auto t = parse(
      "# recorded on loopback\n"
      "seq, delay_ms\n"
      "1, 1.5\n"
      "\n"
      "2, lost\n"
      "3,\n"
      "4, 0\n"
      "5, 1e1\r\n");
  const std::vector<std::int64_t> expect = {1'500'000, DelayTrace::kLost, DelayTrace::kLost, 0,
                                            10'000'000};
  EXPECT_EQ(t.delay_ns, expect);
}

TEST(DelayTrace, BadInputNamesTheFileAndLine) {
  EXPECT_EQ(error_of("delay_ms\n1\nabc\n"), "t.csv:3: delay_ms 'abc' is not a number or 'lost'");
  EXPECT_EQ(error_of("delay_ms\n1.5ms\n"), "t.csv:2: delay_ms '1.5ms' is not a number or 'lost'");
  EXPECT_EQ(error_of("delay_ms\n-1\n"), "t.csv:2: delay_ms -1 must be finite and >= 0");
  EXPECT_EQ(error_of("delay_ms\ninf\n"), "t.csv:2: delay_ms inf must be finite and >= 0");
  EXPECT_EQ(error_of("seq,delay_ms\n1,2\n2\n"), "t.csv:3: 1 fields, the header has 2");
  EXPECT_EQ(error_of("# c\nseq,delay\n"),
            "t.csv:2: header has no 'delay_ms' column (got 'seq,delay')");
  EXPECT_EQ(error_of(""), "t.csv: empty (no delay_ms header)");
  EXPECT_EQ(error_of("delay_ms\n# nothing\n"), "t.csv: no delays");
}

TEST(DelayTrace, LoadsAFileAndNamesAMissingOne) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("hvss_delay_trace_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "trace.csv";
  {
    std::ofstream out(file);
    out << "delay_ms\n2\nx\n";
  }
  try {
    load_delay_trace(file);
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + ":3: delay_ms 'x' is not a number or 'lost'");
  }
  {
    std::ofstream out(file);
    out << "delay_ms\n2\n3\n";
  }
  EXPECT_EQ(load_delay_trace(file).delay_ns, (std::vector<std::int64_t>{2'000'000, 3'000'000}));
  std::filesystem::remove_all(dir);
  EXPECT_THROW(
      {
        try {
          load_delay_trace(file);
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos);
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
