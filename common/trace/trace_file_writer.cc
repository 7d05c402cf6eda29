#include "common/trace/trace_file_writer.h"

#include "common/trace/record_framing.h"
#include "hvss/v1/trace.pb.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace hvss::trace {

TraceFileWriter::TraceFileWriter(const std::filesystem::path& file, const TraceSchema& schema)
    : file_(file), columns_(schema.columns.size()), record_(std::make_unique<v1::TraceRecord>()) {
  if (schema.columns.empty()) throw std::invalid_argument("TraceFileWriter: no columns");
  fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(file.string() + ": cannot write trace: " + std::strerror(errno));
  v1::TraceRecord record;
  auto& h = *record.mutable_header();
  h.set_format_version(kTraceFormatVersion);
  h.set_kind(schema.kind);
  for (const auto& c : schema.columns) h.add_columns(c);
  h.set_producer(schema.producer);
  buffer_.append(kMagic);
  append_record(buffer_, record.SerializeAsString());
  flush();
}

TraceFileWriter::~TraceFileWriter() {
  try {
    flush();
  } catch (const std::exception&) {
    // Destructors do not throw; a caller that cares calls flush() itself first.
  }
  ::close(fd_);
}

void TraceFileWriter::append(std::span<const double> row) {
  if (row.size() != columns_)
    throw std::invalid_argument("TraceFileWriter: a row of " + std::to_string(row.size()) +
                                " values for " + std::to_string(columns_) + " columns");
  // One message reused for every row: its repeated field keeps its capacity, so a row costs
  // no allocation once the first has been written.
  auto& values = *record_->mutable_row()->mutable_values();
  values.Clear();
  values.Add(row.begin(), row.end());
  record_->SerializeToString(&payload_);
  append_record(buffer_, payload_);
  ++rows_;
}

void TraceFileWriter::flush() {
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      buffer_.erase(0, done);
      throw std::runtime_error(file_.string() + ": trace write failed: " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

}  // namespace hvss::trace
