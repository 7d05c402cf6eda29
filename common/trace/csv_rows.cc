#include "common/trace/csv_rows.h"

#include <array>
#include <charconv>
#include <ostream>

namespace hvss::trace {

void write_csv_header(std::ostream& out, const std::vector<std::string>& columns) {
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << '\n';
}

void write_csv_row(std::ostream& out, std::span<const double> row) {
  std::array<char, 32> buf{};
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (i) out.put(',');
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), row[i]);
    out.write(buf.data(), r.ptr - buf.data());
  }
  out.put('\n');
}

}  // namespace hvss::trace
