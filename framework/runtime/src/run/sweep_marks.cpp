#include <imrl/runtime/results.hpp>
#include <imrl/runtime/run_store.hpp>
#include <imrl/runtime/sweep_marks.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <array>
#include <fstream>
#include <optional>
#include <sstream>

namespace imrl::runtime {
namespace {

namespace fs = std::filesystem;

fs::path marks_folder(const fs::path& dir) { return dir / run_store_folder / "running"; }

std::string this_host() {
  std::array<char, 256> name{};
  if (::gethostname(name.data(), name.size() - 1) != 0) return "unknown-host";
  return name.data();
}

/// When process `pid` started (clock ticks after boot, /proc/<pid>/stat's field 22), which tells
/// a live process from a later one given the same pid; nullopt when there is no such process.
std::optional<std::string> process_start(long pid) {
  std::ifstream stat(fmt::format("/proc/{}/stat", pid));
  std::string line;
  if (!std::getline(stat, line)) return std::nullopt;
  // The name, field 2, is in parentheses and may hold spaces: the fields after it are counted
  // from its closing parenthesis.
  const std::size_t close = line.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream fields(line.substr(close + 1));
  std::string field;
  for (int n = 3; n <= 22 && fields >> field; ++n)
    if (n == 22) return field;
  return std::nullopt;
}

struct mark {
  fs::path file;
  nlohmann::json content;
  bool here_and_gone; ///< of this machine, and its process is gone
};

std::vector<mark> marks(const fs::path& dir) {
  std::vector<mark> found;
  std::error_code ec;
  const std::string host = this_host();
  for (const auto& entry : fs::directory_iterator(marks_folder(dir), ec)) {
    if (!entry.is_regular_file(ec)) continue;
    std::ifstream in(entry.path());
    const nlohmann::json content = nlohmann::json::parse(in, nullptr, false);
    if (!content.is_object()) continue; // half written when its process was killed: nothing to say
    const long pid = content.value("pid", -1L);
    const bool here = content.value("host", "") == host;
    const std::optional<std::string> started = process_start(pid);
    found.push_back({entry.path(), content, here && (!started || *started != content.value("process_start", ""))});
  }
  return found;
}

} // namespace

sweep_running_mark::sweep_running_mark(const fs::path& dir) {
  const long pid = ::getpid();
  file_ = marks_folder(dir) / fmt::format("{}-{}", this_host(), pid);
  std::error_code ec;
  fs::create_directories(file_.parent_path(), ec);
  const nlohmann::json content = {{"host", this_host()},
                                  {"pid", pid},
                                  {"process_start", process_start(pid).value_or("")},
                                  {"started_at", utc_timestamp()}};
  write_file_atomically(file_, content.dump());
}

void sweep_running_mark::finished() const {
  std::error_code ec;
  fs::remove(file_, ec);
}

std::vector<std::string> interrupted_sweeps(const fs::path& dir) {
  std::vector<std::string> out;
  const std::string host = this_host();
  for (const mark& m : marks(dir)) {
    const std::string which = fmt::format("the sweep started at {} (pid {} on {})", m.content.value("started_at", "?"),
                                          m.content.value("pid", -1L), m.content.value("host", "?"));
    if (m.here_and_gone)
      out.push_back(which + " ended before it finished: its process was stopped, killed or crashed, or a plugin "
                            "ended it");
    else if (m.content.value("host", "") != host)
      out.push_back(which + " is still running there, or ended before it finished");
  }
  return out;
}

void forget_interrupted_sweeps(const fs::path& dir) {
  for (const mark& m : marks(dir)) {
    std::error_code ec;
    if (m.here_and_gone) fs::remove(m.file, ec);
  }
}

} // namespace imrl::runtime
