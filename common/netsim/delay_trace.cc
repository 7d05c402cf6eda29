#include "common/netsim/delay_trace.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

namespace hvss::netsim {
namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  for (;;) {
    const auto comma = line.find(',');
    fields.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return fields;
    line.remove_prefix(comma + 1);
  }
}

[[noreturn]] void fail(std::string_view name, std::size_t line, const std::string& what) {
  throw std::runtime_error(std::string(name) + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

DelayTrace parse_delay_trace(std::istream& in, std::string_view name) {
  DelayTrace trace;
  std::string text;
  std::size_t line_no = 0, fields_expected = 0, column = 0;
  bool have_header = false;
  while (std::getline(in, text)) {
    ++line_no;
    const std::string_view line = trim(text);
    if (line.empty() || line.front() == '#') continue;
    const auto fields = split(line);
    if (!have_header) {
      std::size_t i = 0;
      for (; i < fields.size() && fields[i] != "delay_ms"; ++i) {
      }
      if (i == fields.size())
        fail(name, line_no, "header has no 'delay_ms' column (got '" + std::string(line) + "')");
      have_header = true;
      fields_expected = fields.size();
      column = i;
      continue;
    }
    if (fields.size() != fields_expected)
      fail(name, line_no,
           std::to_string(fields.size()) + " fields, the header has " +
               std::to_string(fields_expected));
    const std::string_view field = fields[column];
    if (field.empty() || field == "lost") {
      trace.delay_ns.push_back(DelayTrace::kLost);
      continue;
    }
    double ms = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), ms);
    if (ec != std::errc{} || end != field.data() + field.size())
      fail(name, line_no, "delay_ms '" + std::string(field) + "' is not a number or 'lost'");
    if (!std::isfinite(ms) || ms < 0)
      fail(name, line_no, "delay_ms " + std::string(field) + " must be finite and >= 0");
    trace.delay_ns.push_back(std::llround(ms * 1e6));
  }
  if (in.bad()) throw std::runtime_error(std::string(name) + ": read error");
  if (!have_header) throw std::runtime_error(std::string(name) + ": empty (no delay_ms header)");
  if (trace.delay_ns.empty()) throw std::runtime_error(std::string(name) + ": no delays");
  return trace;
}

DelayTrace load_delay_trace(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open delay trace");
  return parse_delay_trace(in, file.string());
}

}  // namespace hvss::netsim
