// hvss-trace: validates durable trace files and exports them as CSV (docs/RELIABILITY.md).
//   hvss-trace check FILE    "valid" with the counts (exit 0), or where the file is damaged: the
//                            record index and byte offset of the first bad record and why, with
//                            what before it is good (exit 1)
//   hvss-trace csv FILE [-o OUT]
//                            the rows as CSV (csv_rows.h: what a *.csv trace holds), to OUT or
//                            stdout; a damaged or torn file exports its good rows and says on
//                            stderr where it stopped (exit 0: after a kill -9 that is expected;
//                            `check` is the validator)
// Exit code 2 for a bad command line, 1 for a file that is not a trace.

#include "common/cli/command_line.h"
#include "common/trace/csv_rows.h"
#include "common/trace/trace_reader.h"

#include <spdlog/spdlog.h>

#include <fstream>
#include <iostream>

namespace {

std::string where(const hvss::trace::TraceDamage& d) {
  return "record " + std::to_string(d.record) + " at byte " + std::to_string(d.offset) + ": " +
         d.reason;
}

int check(const std::string& file) {
  const auto r = hvss::trace::read_trace(file);
  const auto& s = r.schema();
  if (!r.damage()) {
    std::cout << file << ": valid: " << s.kind << " trace by " << s.producer << ", " << r.columns()
              << " columns, " << r.rows() << " rows, " << r.valid_bytes() << " bytes\n";
    return 0;
  }
  std::cout << file << ": damaged at " << where(*r.damage()) << "; the " << r.rows()
            << " rows before it (bytes 0.." << r.valid_bytes() << ") are good\n";
  return 1;
}

int export_csv(const std::string& file, const std::string& out_file) {
  const auto r = hvss::trace::read_trace(file);
  std::ofstream file_out;
  if (!out_file.empty()) {
    file_out.open(out_file);
    if (!file_out) throw std::runtime_error(out_file + ": cannot write");
  }
  std::ostream& out = out_file.empty() ? std::cout : file_out;
  hvss::trace::write_csv_header(out, r.schema().columns);
  for (std::size_t i = 0; i < r.rows(); ++i) hvss::trace::write_csv_row(out, r.row(i));
  out.flush();
  if (!out) throw std::runtime_error((out_file.empty() ? "stdout" : out_file) + ": write failed");
  if (r.damage())
    spdlog::warn("{}: exported the {} rows before the damage at {}", file, r.rows(),
                 where(*r.damage()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hvss-trace: check durable trace files and export them as CSV", "hvss-trace"};
  std::string log_level = "info", file, out_file;
  app.require_subcommand(1);
  auto* check_cmd = app.add_subcommand("check", "Validate a trace; say where it is damaged");
  check_cmd->add_option("FILE", file, "Trace file")->required();
  auto* csv_cmd = app.add_subcommand("csv", "Export a trace's rows as CSV");
  csv_cmd->add_option("FILE", file, "Trace file")->required();
  csv_cmd->add_option("-o,--output", out_file, "CSV file (default: stdout)");
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;
  try {
    return check_cmd->parsed() ? check(file) : export_csv(file, out_file);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
