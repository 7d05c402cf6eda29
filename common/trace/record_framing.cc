#include "common/trace/record_framing.h"

#include <zlib.h>

namespace hvss::trace {

std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc) noexcept {
  // zlib takes uInt lengths: feed it in chunks so any span size is correct.
  constexpr std::size_t kChunk = 1u << 30;
  auto c = static_cast<uLong>(crc);
  while (!bytes.empty()) {
    const std::size_t n = bytes.size() < kChunk ? bytes.size() : kChunk;
    c = ::crc32(c, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(n));
    bytes = bytes.subspan(n);
  }
  return static_cast<std::uint32_t>(c);
}

namespace {

std::span<const std::byte> as_bytes(std::string_view s) noexcept {
  return std::as_bytes(std::span<const char>(s.data(), s.size()));
}

}  // namespace

void append_record(std::string& out, std::string_view payload) {
  const std::size_t start = out.size();
  auto n = static_cast<std::uint32_t>(payload.size());
  do {
    const auto low = static_cast<unsigned char>(n & 0x7f);
    n >>= 7;
    out.push_back(static_cast<char>(n != 0 ? (low | 0x80) : low));
  } while (n != 0);
  out.append(payload);
  const std::uint32_t crc = crc32(as_bytes(std::string_view(out).substr(start)));
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((crc >> (8 * i)) & 0xff));
}

FrameResult parse_record(std::string_view data) noexcept {
  using Status = FrameResult::Status;
  FrameResult r;
  std::uint64_t length = 0;
  std::size_t header = 0;
  for (;; ++header) {
    if (header == kMaxLengthBytes) return {Status::kBadLength, {}, 0};
    if (header == data.size()) return {Status::kIncomplete, {}, header + 1};
    const auto b = static_cast<unsigned char>(data[header]);
    length |= static_cast<std::uint64_t>(b & 0x7f) << (7 * header);
    if ((b & 0x80) == 0) break;
  }
  ++header;
  if (length == 0 || length > kMaxRecordBytes) return {Status::kBadLength, {}, 0};
  const std::size_t total = header + static_cast<std::size_t>(length) + kCrcBytes;
  if (data.size() < total) return {Status::kIncomplete, {}, total};
  const std::string_view covered = data.substr(0, header + length);
  std::uint32_t stored = 0;
  for (std::size_t i = 0; i < kCrcBytes; ++i)
    stored |= static_cast<std::uint32_t>(static_cast<unsigned char>(data[covered.size() + i]))
              << (8 * i);
  if (crc32(as_bytes(covered)) != stored) return {Status::kBadChecksum, {}, total};
  r.status = Status::kComplete;
  r.payload = covered.substr(header);
  r.size = total;
  return r;
}

const char* to_string(FrameResult::Status status) noexcept {
  switch (status) {
    case FrameResult::Status::kComplete:
      return "complete";
    case FrameResult::Status::kIncomplete:
      return "incomplete (the file ends inside the record)";
    case FrameResult::Status::kBadLength:
      return "bad length (not a varint of 1 .. 1 MiB)";
    case FrameResult::Status::kBadChecksum:
      return "checksum mismatch";
  }
  return "?";
}

}  // namespace hvss::trace
