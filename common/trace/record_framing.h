#pragma once
// The framing of durable trace files: what survives a kill -9 and what a reader can
// check.
//
//   file   = magic record*
//   magic  = the 8 bytes "HVSSTRC1"
//   record = length payload crc
//   length = payload size in bytes, protobuf base-128 varint (1..5 bytes), 1 .. kMaxRecordBytes
//   payload= a serialized hvss.v1.TraceRecord (proto/hvss/v1/trace.proto); record 0 is the header
//   crc    = CRC-32 (IEEE 802.3 polynomial, zlib's crc32) of the length bytes AND the payload,
//            4 bytes little-endian
//
// Why this shape: a writer killed mid-write leaves a torn last record, which the length exposes
// (fewer bytes than announced) without guessing; any flipped byte in a record fails its CRC --
// covering the length too means a damaged length is caught as well and never makes the reader
// take a wrong slice for a record; the length's upper bound stops a damaged length from asking
// for gigabytes. A reader stops at the first bad record: records after it cannot be trusted to
// start where the damaged length says. CRC-32 comes from zlib (already linked by protobuf, a
// Debian package of the dependency list), not a hand-written table.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace hvss::trace {

inline constexpr std::string_view kMagic{"HVSSTRC1", 8};
inline constexpr std::uint32_t kTraceFormatVersion = 1;
inline constexpr std::size_t kMaxRecordBytes = 1 << 20;  // a row of 100k doubles is < 1 MiB
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr std::size_t kMaxLengthBytes = 5;  // varint of a 32-bit value

// CRC-32 (zlib) of `bytes`, continuing from `crc` (0 to start).
std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc = 0) noexcept;

// Appends one framed record (length, payload, crc) to `out`.
void append_record(std::string& out, std::string_view payload);

// What is at `data` (the bytes from a record's first byte to the end of what is known).
struct FrameResult {
  enum class Status {
    kComplete,    // a whole, valid record: payload is set, size = bytes it takes
    kIncomplete,  // the bytes end inside the record (a torn write, or a writer still writing)
    kBadLength,   // the length is not a varint, is 0, or exceeds kMaxRecordBytes
    kBadChecksum  // the CRC does not match the length and payload
  };
  Status status = Status::kIncomplete;
  std::string_view payload;  // kComplete only; points into `data`
  std::size_t size = 0;      // kComplete: bytes of the whole record; kIncomplete: bytes needed
};
FrameResult parse_record(std::string_view data) noexcept;

const char* to_string(FrameResult::Status status) noexcept;

}  // namespace hvss::trace
