#include "common/cli/json_file.h"

#include <fstream>
#include <stdexcept>

namespace hvss::cli {

void write_json(const std::string& file, const nlohmann::json& j) {
  std::ofstream out(file);
  if (out) out << j.dump(2) << '\n';
  out.close();
  if (!out) throw std::runtime_error(file + ": cannot write");
}

}  // namespace hvss::cli
