#include "traces.hpp"

#include <zlib.h>

#include <memory>
#include <stdexcept>

namespace imrl::minigrid::testing {

std::vector<nlohmann::json> read_trace_file(const std::filesystem::path& file) {
  const std::unique_ptr<gzFile_s, int (*)(gzFile)> in(gzopen(file.c_str(), "rb"), gzclose);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  std::string text;
  char buffer[1 << 16];
  for (int n; (n = gzread(in.get(), buffer, sizeof buffer)) > 0;) text.append(buffer, static_cast<std::size_t>(n));
  std::vector<nlohmann::json> episodes;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) episodes.push_back(nlohmann::json::parse(text.begin() + static_cast<std::ptrdiff_t>(start),
                                                              text.begin() + static_cast<std::ptrdiff_t>(end)));
    start = end + 1;
  }
  return episodes;
}

std::string family_name_of(const std::string& env_id) {
  const std::string prefix = "MiniGrid-";
  std::string name = env_id.starts_with(prefix) ? env_id.substr(prefix.size()) : env_id;
  if (const auto dash = name.rfind("-v"); dash != std::string::npos) name.resize(dash);
  return name;
}

} // namespace imrl::minigrid::testing
