#include "common/trace/trace_reader.h"

#include "common/trace/record_framing.h"
#include "hvss/v1/trace.pb.h"

#include <algorithm>
#include <array>

namespace hvss::trace {

TraceReader::TraceReader(const std::filesystem::path& file)
    : file_(file), in_(file, std::ios::binary) {
  if (!in_) throw TraceError(file.string() + ": cannot open trace");
}

std::optional<std::size_t> TraceReader::column(std::string_view name) const noexcept {
  const auto& c = schema_.columns;
  const auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) return std::nullopt;
  return static_cast<std::size_t>(it - c.begin());
}

std::size_t TraceReader::read_available() {
  const std::size_t before = rows();
  if (damage_ || finished_) return 0;
  in_.clear();  // a previous read hit the end; the writer may have appended since
  std::array<char, 1 << 16> chunk{};
  while (in_.read(chunk.data(), chunk.size()) || in_.gcount() > 0) {
    pending_.append(chunk.data(), static_cast<std::size_t>(in_.gcount()));
    parse_pending();
    if (damage_) break;
  }
  return rows() - before;
}

void TraceReader::parse_pending() {
  std::size_t used = 0;
  const std::string_view data(pending_);
  if (!has_magic_) {
    if (data.size() < kMagic.size()) {
      if (data != kMagic.substr(0, data.size()))
        throw TraceError(file_.string() + ": not an hvss trace file (no magic at byte 0)");
      return;
    }
    if (data.substr(0, kMagic.size()) != kMagic)
      throw TraceError(file_.string() + ": not an hvss trace file (no magic at byte 0)");
    has_magic_ = true;
    used = kMagic.size();
    offset_ = used;
  }
  v1::TraceRecord record;
  while (!damage_) {
    const FrameResult f = parse_record(data.substr(used));
    if (f.status == FrameResult::Status::kIncomplete) break;
    std::string reason;
    if (f.status != FrameResult::Status::kComplete) {
      reason = to_string(f.status);
    } else if (!record.ParseFromArray(f.payload.data(), static_cast<int>(f.payload.size()))) {
      reason = "checksum good but not a TraceRecord";
    } else if (!has_header_) {
      if (!record.has_header()) {
        reason = "the first record is not a header";
      } else if (record.header().format_version() != kTraceFormatVersion) {
        reason = "format version " + std::to_string(record.header().format_version()) +
                 ", this reader knows " + std::to_string(kTraceFormatVersion);
      } else if (record.header().columns_size() == 0) {
        reason = "header without columns";
      } else {
        const auto& h = record.header();
        schema_.kind = h.kind();
        schema_.producer = h.producer();
        schema_.columns.assign(h.columns().begin(), h.columns().end());
        has_header_ = true;
      }
    } else if (!record.has_row()) {
      reason = "a second header";
    } else if (static_cast<std::size_t>(record.row().values_size()) != columns()) {
      reason = "row of " + std::to_string(record.row().values_size()) + " values for " +
               std::to_string(columns()) + " columns";
    } else {
      const auto& v = record.row().values();
      values_.insert(values_.end(), v.begin(), v.end());
    }
    if (!reason.empty()) {
      if (!has_header_)
        throw TraceError(file_.string() + ": record 0 at byte " + std::to_string(offset_) + ": " +
                         reason);
      damage_ = TraceDamage{records_, offset_, reason};
      break;
    }
    ++records_;
    used += f.size;
    offset_ += f.size;
  }
  pending_.erase(0, used);
}

void TraceReader::finish() {
  if (finished_) return;
  finished_ = true;
  if (damage_) return;
  if (!has_magic_)
    throw TraceError(file_.string() + ": not an hvss trace file (shorter than the magic)");
  if (!has_header_)
    throw TraceError(file_.string() + ": record 0 at byte " + std::to_string(offset_) +
                     ": truncated (no complete header)");
  if (!pending_.empty()) {
    damage_ = TraceDamage{records_, offset_,
                          "truncated: the file ends " + std::to_string(pending_.size()) +
                              " bytes into this record (a torn write)"};
  }
}

TraceReader read_trace(const std::filesystem::path& file) {
  TraceReader r(file);
  r.read_available();
  r.finish();
  return r;
}

bool is_trace_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::array<char, kMagic.size()> head{};
  return in.read(head.data(), head.size()) && std::string_view(head.data(), head.size()) == kMagic;
}

}  // namespace hvss::trace
