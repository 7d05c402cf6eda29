#pragma once
// A recorded per-message one-way delay trace, replayed by the delay line (delay_line.h): message i
// gets the i-th delay of the trace (the trace starts over when it runs out), or is lost.
//
// CSV file format (for example the receive stamps minus send stamps of a measured run):
//   - a header line naming the columns; one of them must be `delay_ms` (others, such as `seq`,
//     are allowed and ignored);
//   - one line per message, with as many fields as the header; the `delay_ms` field is the
//     one-way delay in milliseconds (finite, >= 0), or `lost` / empty for a message that never
//     arrived;
//   - blank lines and lines starting with '#' are skipped.
// Bad input throws std::runtime_error "<file>:<line>: <what is wrong>", so a typo in a 100 000-line
// trace is found at once.

#include <cstdint>
#include <filesystem>
#include <istream>
#include <string_view>
#include <vector>

namespace hvss::netsim {

struct DelayTrace {
  static constexpr std::int64_t kLost = -1;
  std::vector<std::int64_t> delay_ns;  // per message; kLost: the message is dropped
};

// Reads a trace file (throws std::runtime_error naming the file, and the line for bad content).
DelayTrace load_delay_trace(const std::filesystem::path& file);
// The same from a stream; `name` stands for the file in error messages.
DelayTrace parse_delay_trace(std::istream& in, std::string_view name);

}  // namespace hvss::netsim
