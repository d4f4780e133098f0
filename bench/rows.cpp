#include <filesystem>

#include "bench/bench.hpp"
#include "io/json.hpp"
#include "io/output.hpp"

namespace hmps::bench {

void write_rows(const std::string& file, const nlohmann::json& rows) {
  if (file.empty()) return;
  const std::filesystem::path p(file);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  io::write_file_atomic(p, io::json_text(rows, 2) + "\n");
}

}  // namespace hmps::bench
