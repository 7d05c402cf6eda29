// Durable trace files (common/trace/record_framing.h): what is written reads back exactly; a file
// cut anywhere reads back up to its last complete record and names where it was cut; any flipped
// byte is detected at the record it is in; the reader follows a file that is still growing.
#include "common/trace/csv_rows.h"
#include "common/trace/record_framing.h"
#include "common/trace/trace_file_writer.h"
#include "common/trace/trace_output.h"
#include "common/trace/trace_reader.h"
#include "hvss/v1/trace.pb.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

namespace {

namespace fs = std::filesystem;
using hvss::trace::TraceError;
using hvss::trace::TraceFileWriter;
using hvss::trace::TraceReader;
using hvss::trace::TraceSchema;
using testing::HasSubstr;

const TraceSchema kSchema{"test", {"t_s", "x_m", "seq"}, "trace_file_test"};

class TraceFile : public testing::Test {
 protected:
  fs::path file(const std::string& name) const { return dir_ / name; }
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override { fs::remove_all(dir_); }

  // n rows (t, x, seq) = (i * 1e-3, sin(i) / 7, i), flushed; returns each record's start offset
  // (index 0 = the header) and the file size at the end.
  std::vector<std::uint64_t> write_rows(const fs::path& f, int n) {
    std::vector<std::uint64_t> starts{hvss::trace::kMagic.size()};
    TraceFileWriter w(f, kSchema);
    starts.push_back(fs::file_size(f));  // the header is written and flushed at once
    for (int i = 0; i < n; ++i) {
      const double row[] = {i * 1e-3, std::sin(i) / 7, static_cast<double>(i)};
      w.append(row);
      w.flush();
      starts.push_back(fs::file_size(f));
    }
    return starts;  // starts.back() is the file size
  }

  std::string bytes(const fs::path& f) const {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  void put(const fs::path& f, const std::string& b) const {
    std::ofstream(f, std::ios::binary | std::ios::trunc) << b;
  }

  fs::path dir_ = fs::temp_directory_path() / ("hvss_trace_" + std::to_string(::getpid()));
};

TEST_F(TraceFile, RowsReadBackBitForBit) {
  const auto f = file("a.trace");
  const std::vector<double> special{0.0,
                                    -0.0,
                                    1e-300,
                                    -1.5e300,
                                    std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    0.1,
                                    1.0 / 3,
                                    42};
  {
    TraceFileWriter w(f, kSchema);
    for (std::size_t i = 0; i + 3 <= special.size(); i += 3) w.append({special.data() + i, 3});
  }
  const auto r = hvss::trace::read_trace(f);
  EXPECT_FALSE(r.damage().has_value());
  EXPECT_EQ(r.schema().kind, "test");
  EXPECT_EQ(r.schema().producer, "trace_file_test");
  EXPECT_EQ(r.schema().columns, kSchema.columns);
  ASSERT_EQ(r.rows(), 3u);
  EXPECT_EQ(r.column("seq"), 2u);
  EXPECT_FALSE(r.column("nope"));
  for (std::size_t i = 0; i < special.size(); ++i) {
    const double got = r.values()[i];
    if (std::isnan(special[i])) {
      EXPECT_TRUE(std::isnan(got)) << i;  // a trace records what happened, NaN included
    } else {
      EXPECT_EQ(got, special[i]) << i;
      EXPECT_EQ(std::signbit(got), std::signbit(special[i])) << i;
    }
  }
  EXPECT_EQ(r.valid_bytes(), fs::file_size(f));
  EXPECT_TRUE(hvss::trace::is_trace_file(f));
}

TEST_F(TraceFile, WriterRejectsWrongRowsAndUnwritableFiles) {
  TraceFileWriter w(file("b.trace"), kSchema);
  const double two[] = {1, 2};
  EXPECT_THROW(w.append(two), std::invalid_argument);
  EXPECT_THROW(TraceFileWriter(file("b.trace"), TraceSchema{"x", {}, "y"}), std::invalid_argument);
  try {
    TraceFileWriter(dir_ / "no" / "such" / "dir.trace", kSchema);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("dir.trace: cannot write trace"));
  }
}

// The record the writer frames is a plain protobuf TraceRecord: another program can read it with
// nothing but the framing rule and trace.proto.
TEST_F(TraceFile, RecordsAreTraceRecordMessages) {
  const auto f = file("c.trace");
  write_rows(f, 2);
  const std::string b = bytes(f);
  ASSERT_EQ(b.substr(0, 8), "HVSSTRC1");
  std::string_view rest = std::string_view(b).substr(8);
  std::vector<hvss::v1::TraceRecord> records;
  while (!rest.empty()) {
    const auto fr = hvss::trace::parse_record(rest);
    ASSERT_EQ(fr.status, hvss::trace::FrameResult::Status::kComplete);
    hvss::v1::TraceRecord rec;
    ASSERT_TRUE(rec.ParseFromArray(fr.payload.data(), static_cast<int>(fr.payload.size())));
    records.push_back(rec);
    rest.remove_prefix(fr.size);
  }
  ASSERT_EQ(records.size(), 3u);
  EXPECT_TRUE(records[0].has_header());
  EXPECT_EQ(records[0].header().format_version(), hvss::trace::kTraceFormatVersion);
  ASSERT_TRUE(records[2].has_row());
  EXPECT_EQ(records[2].row().values(2), 1.0);
}

// A kill -9 mid-write leaves a torn last record: cut the file at EVERY byte of its last two rows
// and the reader keeps every complete row, and names the torn record and where it starts.
TEST_F(TraceFile, TruncatedAnywhereReadsBackToTheLastCompleteRecord) {
  const auto f = file("d.trace");
  const auto starts = write_rows(f, 6);  // starts[k] = offset of record k; back() = size
  const std::string full = bytes(f);
  const auto cut_file = file("cut.trace");
  for (std::size_t cut = starts[5]; cut < full.size(); ++cut) {
    put(cut_file, full.substr(0, cut));
    const auto r = hvss::trace::read_trace(cut_file);
    // Record k (k >= 1) is row k - 1; the torn one is the last record starting at or before cut.
    std::size_t torn = 5;
    while (torn + 1 < starts.size() - 1 && starts[torn + 1] <= cut) ++torn;
    const bool clean = cut == starts[torn];
    EXPECT_EQ(r.rows(), torn - 1) << "cut at " << cut;
    EXPECT_EQ(r.valid_bytes(), starts[torn]) << "cut at " << cut;
    if (clean) {
      EXPECT_FALSE(r.damage()) << "cut at " << cut;  // a cut between records is no damage
    } else {
      ASSERT_TRUE(r.damage()) << "cut at " << cut;
      EXPECT_EQ(r.damage()->record, torn) << "cut at " << cut;
      EXPECT_EQ(r.damage()->offset, starts[torn]) << "cut at " << cut;
      EXPECT_THAT(r.damage()->reason, HasSubstr("truncated")) << "cut at " << cut;
    }
    for (std::size_t i = 0; i < r.rows(); ++i) EXPECT_EQ(r.row(i)[2], static_cast<double>(i));
  }
}

// Any single flipped byte after the magic is caught, at the record it is in, and the rows before
// it survive. (Flips in the header make the file unreadable as a trace: TraceError.)
TEST_F(TraceFile, EveryFlippedByteIsDetectedAtItsRecord) {
  const auto f = file("e.trace");
  const auto starts = write_rows(f, 4);
  const std::string full = bytes(f);
  const auto bad = file("bad.trace");
  for (std::size_t at = 0; at < full.size(); ++at) {
    std::string b = full;
    b[at] = static_cast<char>(b[at] ^ 0x20);
    put(bad, b);
    std::size_t record = 0;
    while (record + 1 < starts.size() && starts[record + 1] <= at) ++record;
    if (at < starts[1]) {  // magic or header
      EXPECT_THROW(hvss::trace::read_trace(bad), TraceError) << "byte " << at;
      continue;
    }
    const auto r = hvss::trace::read_trace(bad);
    ASSERT_TRUE(r.damage()) << "byte " << at;
    EXPECT_EQ(r.damage()->record, record) << "byte " << at;
    EXPECT_EQ(r.damage()->offset, starts[record]) << "byte " << at;
    EXPECT_EQ(r.rows(), record - 1) << "byte " << at;
  }
}

TEST_F(TraceFile, DamagedLengthIsNamedAndNotFollowed) {
  const auto f = file("g.trace");
  const auto starts = write_rows(f, 3);
  std::string b = bytes(f);
  for (int i = 0; i < 5; ++i) b[starts[2] + i] = static_cast<char>(0xff);  // no varint end
  put(f, b);
  const auto r = hvss::trace::read_trace(f);
  ASSERT_TRUE(r.damage());
  EXPECT_EQ(r.damage()->record, 2u);
  EXPECT_EQ(r.damage()->offset, starts[2]);
  EXPECT_THAT(r.damage()->reason, HasSubstr("bad length"));
  EXPECT_EQ(r.rows(), 1u);
}

TEST_F(TraceFile, NotATraceIsAClearError) {
  const auto f = file("h.csv");
  put(f, "t_s,x_m\n0,1\n");
  EXPECT_FALSE(hvss::trace::is_trace_file(f));
  try {
    hvss::trace::read_trace(f);
    FAIL();
  } catch (const TraceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("h.csv: not an hvss trace file"));
  }
  put(f, "HVSS");
  EXPECT_THROW(hvss::trace::read_trace(f), TraceError);
  put(f, "HVSSTRC1");
  try {
    hvss::trace::read_trace(f);
    FAIL();
  } catch (const TraceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("record 0 at byte 8: truncated"));
  }
  EXPECT_THROW(hvss::trace::read_trace(dir_ / "missing.trace"), TraceError);
}

// A live writer: the reader sees what was flushed, waits at a torn end, and goes on when the rest
// arrives.
TEST_F(TraceFile, ReaderFollowsAGrowingFile) {
  const auto f = file("i.trace");
  TraceFileWriter w(f, kSchema);
  TraceReader r(f);
  EXPECT_EQ(r.read_available(), 0u);
  EXPECT_TRUE(r.has_header());
  const double row[] = {1, 2, 3};
  w.append(row);
  w.append(row);
  EXPECT_EQ(r.read_available(), 0u);  // not flushed yet
  w.flush();
  EXPECT_EQ(r.read_available(), 2u);
  // Half a record on disk: pending, not damage, while the writer may still be writing.
  w.append(row);
  const std::string before = bytes(f);
  w.flush();
  const std::string after = bytes(f);
  const std::string tail = after.substr(before.size());
  put(f, before + tail.substr(0, tail.size() / 2));
  EXPECT_EQ(r.read_available(), 0u);
  EXPECT_GT(r.pending_bytes(), 0u);
  EXPECT_FALSE(r.damage());
  std::ofstream(f, std::ios::binary | std::ios::app) << tail.substr(tail.size() / 2);
  EXPECT_EQ(r.read_available(), 1u);
  EXPECT_EQ(r.pending_bytes(), 0u);
  r.finish();
  EXPECT_FALSE(r.damage());
  EXPECT_EQ(r.rows(), 3u);
}

// *.csv gets CSV text, any other name records; both hold the same numbers, and the records'
// CSV export is the same text.
TEST_F(TraceFile, OutputChoosesTheFormatByName) {
  EXPECT_TRUE(hvss::trace::is_csv_name("a/b.csv"));
  EXPECT_TRUE(hvss::trace::is_csv_name("B.CSV"));
  EXPECT_FALSE(hvss::trace::is_csv_name("b.trace"));
  EXPECT_FALSE(hvss::trace::is_csv_name("csv"));
  const auto csv = file("o.csv"), rec = file("o.trace");
  for (const auto& f : {csv, rec}) {
    hvss::trace::TraceOutput out(f, kSchema);
    EXPECT_EQ(out.csv(), f == csv);
    for (int i = 0; i < 5; ++i) {
      const double row[] = {i * 1e-3, -1.0 / (i + 1), static_cast<double>(i * 1000)};
      out.append(row);
    }
    const double two[] = {1, 2};
    EXPECT_THROW(out.append(two), std::invalid_argument);
  }
  const std::string text = bytes(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t_s,x_m,seq");
  EXPECT_THAT(text, HasSubstr("\n0.001,-0.5,1000\n"));  // shortest round trip, integers as such
  const auto r = hvss::trace::read_trace(rec);
  std::ostringstream exported;
  hvss::trace::write_csv_header(exported, r.schema().columns);
  for (std::size_t i = 0; i < r.rows(); ++i) hvss::trace::write_csv_row(exported, r.row(i));
  EXPECT_EQ(exported.str(), text);
}

}  // namespace
