#pragma once
// The CSV text of a trace: a header line of column names, then one line per row, each number in
// the shortest form that reads back as the same double (std::to_chars), so integers print as
// integers ("12", "-1") and a CSV round trip loses nothing (the replay device reads positions
// back). The one formatting used by CSV traces (trace_output.h) and by `hvss-trace csv`.

#include <iosfwd>
#include <span>
#include <string>
#include <vector>

namespace hvss::trace {

void write_csv_header(std::ostream& out, const std::vector<std::string>& columns);
void write_csv_row(std::ostream& out, std::span<const double> row);

}  // namespace hvss::trace
