#include "common/trace/trace_output.h"

#include "common/trace/csv_rows.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <string>

namespace hvss::trace {

bool is_csv_name(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".csv";
}

TraceOutput::TraceOutput(const std::filesystem::path& file, const TraceSchema& schema)
    : file_(file), columns_(schema.columns.size()) {
  if (!is_csv_name(file)) {
    records_ = std::make_unique<TraceFileWriter>(file, schema);
    return;
  }
  if (schema.columns.empty()) throw std::invalid_argument("TraceOutput: no columns");
  csv_.open(file);
  if (!csv_) throw std::runtime_error(file.string() + ": cannot write trace");
  write_csv_header(csv_, schema.columns);
  flush();
}

TraceOutput::~TraceOutput() = default;  // both members flush and close themselves

void TraceOutput::append(std::span<const double> row) {
  if (records_) {
    records_->append(row);
  } else {
    if (row.size() != columns_)
      throw std::invalid_argument("TraceOutput: a row of " + std::to_string(row.size()) +
                                  " values for " + std::to_string(columns_) + " columns");
    write_csv_row(csv_, row);
  }
  ++rows_;
}

void TraceOutput::flush() {
  if (records_) {
    records_->flush();
    return;
  }
  csv_.flush();
  if (!csv_) throw std::runtime_error(file_.string() + ": trace write failed");
}

}  // namespace hvss::trace
