#include "probe.hpp"

#include <imrl/runtime/loader.hpp>
#include <imrl/runtime/results.hpp>
#include <imrl/runtime/sha256.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <memory>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace imrl::registry {

namespace fs = std::filesystem;
using steady = std::chrono::steady_clock;

namespace {

/// A file the child writes one of its standard streams into, read back once it has ended.
struct captured_stream {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file{std::tmpfile(), &std::fclose};

  [[nodiscard]] std::string text() const {
    std::string out;
    if (!file) return out;
    std::rewind(file.get());
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0;) out.append(buffer, n);
    return out;
  }
};

/// `text`'s first (or last) non-empty line, cut to 200 bytes: enough to say what the library wrote.
std::string one_line(const std::string& text, bool last) {
  std::string line;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) {
      line = text.substr(start, end - start);
      if (!last) break;
    }
    start = end + 1;
  }
  return line.size() > 200 ? line.substr(0, 200) + "..." : line;
}

std::string last_words(const std::string& stderr_text) {
  const std::string line = one_line(stderr_text, true);
  return line.empty() ? std::string() : fmt::format(" (its last line on stderr: \"{}\")", line);
}

/// Written to the verdict pipe once the library is mapped and its static constructors have run,
/// before its entry is called: a child that dies after it died in the entry, before it in a
/// constructor.
constexpr std::string_view constructed_mark = "constructed\n";

void write_all(int fd, std::string_view text) {
  for (std::size_t at = 0; at < text.size();) {
    const ssize_t n = ::write(fd, text.data() + at, text.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    at += static_cast<std::size_t>(n);
  }
}

/// noexcept: an exception from a static constructor must end the child here (std::terminate, as
/// it would end the host), never unwind into the host's code the child was forked from.
[[noreturn]] void report_and_exit(int verdict_fd, const fs::path& library) noexcept {
  // Mapped here first only to tell the constructors from the entry; load maps it again (the same
  // handle, the constructors do not run twice) and says what is wrong when this fails.
  if (::dlopen(library.c_str(), RTLD_NOW) != nullptr) write_all(verdict_fd, constructed_mark);
  std::string verdict;
  try {
    const auto plugin = runtime::loaded_plugin::load(library);
    verdict = "loads\n" + std::string(plugin->id());
  } catch (const runtime::load_error& e) {
    verdict = "broken\n" + e.plugin_id() + "\n" + e.what();
  }
  // What the library printed sits in stdio's buffer until flushed; in the host it would reach
  // stdout at exit, so it must reach the captured file here.
  std::fflush(stdout);
  write_all(verdict_fd, verdict);
  // No static destructors or atexit handlers: the library's could fail too, after the verdict.
  ::_exit(0);
}

/// The verdict on a library the child's end showed broken: the message as a load_error words it.
probe_verdict broken(std::string id, const std::string& message) {
  probe_verdict v;
  v.error = runtime::load_error(std::move(id), message).what();
  return v;
}

probe_verdict probe_failed(const std::string& where, const std::string& what) {
  probe_verdict v = broken("loader.probe_failed", fmt::format("library '{}' could not be probed: {}", where, what));
  v.lasting = false;
  return v;
}

/// The file's SHA-256, or "" when it cannot be read (then no cached verdict matches it by content).
std::string content_hash(const fs::path& library) {
  try {
    return runtime::sha256_file_hex(library);
  } catch (const std::exception&) {
    return {};
  }
}

} // namespace

std::chrono::milliseconds probe_time_limit() {
  const char* text = std::getenv("IMRL_PROBE_TIMEOUT");
  char* end = nullptr;
  const double seconds = text != nullptr ? std::strtod(text, &end) : 0.0;
  if (text == nullptr || end == text || *end != '\0' || !(seconds > 0.0) || seconds > 86400.0)
    return std::chrono::seconds(10);
  return std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000.0 + 0.5));
}

probe_verdict probe_library(const fs::path& library, std::chrono::milliseconds limit) {
  const std::string where = library.string();
  captured_stream out, err;
  int verdict_pipe[2];
  if (!out.file || !err.file) return probe_failed(where, fmt::format("tmpfile: {}", std::strerror(errno)));
  if (::pipe2(verdict_pipe, O_CLOEXEC) != 0) return probe_failed(where, fmt::format("pipe: {}", std::strerror(errno)));
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t child = ::fork();
  if (child == 0) {
    // A group of its own, so that a time-out ends whatever the library started too.
    ::setpgid(0, 0);
    ::close(verdict_pipe[0]);
    ::dup2(::fileno(out.file.get()), STDOUT_FILENO);
    ::dup2(::fileno(err.file.get()), STDERR_FILENO);
    report_and_exit(verdict_pipe[1], library);
  }
  ::close(verdict_pipe[1]);
  if (child < 0) {
    const int fork_errno = errno;
    ::close(verdict_pipe[0]);
    return probe_failed(where, fmt::format("fork: {}", std::strerror(fork_errno)));
  }

  std::string answer;
  bool timed_out = false;
  const auto deadline = steady::now() + limit;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - steady::now()).count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{verdict_pipe[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<std::int64_t>(left, 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char buffer[4096];
    const ssize_t n = ::read(verdict_pipe[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break; // the child has ended, or closed the pipe on its way out
    answer.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(verdict_pipe[0]);
  if (timed_out) {
    ::kill(-child, SIGKILL);
    ::kill(child, SIGKILL);
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }

  const bool constructed = answer.starts_with(constructed_mark);
  if (constructed) answer.erase(0, constructed_mark.size());
  const std::string_view during = constructed ? "in its entry (imrl_plugin_entry)" : "in a static constructor";
  if (timed_out) {
    probe_verdict v = broken(
        "loader.timed_out",
        fmt::format("library '{}' did not finish loading within {} s (it hangs {}?): the host did not load it; fix "
                    "it, or give a slow one longer with IMRL_PROBE_TIMEOUT",
                    where, static_cast<double>(limit.count()) / 1000.0, during));
    v.timed_out_after = limit;
    return v;
  }
  if (WIFSIGNALED(status)) {
    const int signal = WTERMSIG(status);
    const char* name = ::strsignal(signal);
    return broken(
        "loader.crashed", fmt::format("library '{}' crashed with signal {} ({}) {}{}: the host did not load it; fix it",
                                      where, signal, name != nullptr ? name : "unknown", during, last_words(err.text())));
  }
  const bool answered = WIFEXITED(status) && WEXITSTATUS(status) == 0 && !answer.empty();
  if (!answered)
    return broken(
        "loader.exited", fmt::format("library '{}' ended the process with exit status {} {}{}: the host did not load "
                                     "it; fix it",
                                     where, WIFEXITED(status) ? WEXITSTATUS(status) : -1, during, last_words(err.text())));

  probe_verdict v;
  const std::size_t first = answer.find('\n');
  if (answer.substr(0, first) == "broken") {
    const std::size_t second = answer.find('\n', first + 1);
    v.plugin_id = answer.substr(first + 1, second - first - 1);
    v.error = second == std::string::npos ? std::string() : answer.substr(second + 1);
    return v;
  }
  v.plugin_id = first == std::string::npos ? std::string() : answer.substr(first + 1);
  const std::string printed = out.text();
  if (!printed.empty()) {
    v.error = runtime::load_error("loader.printed",
                                  fmt::format("library '{}' writes to standard output when loaded ({} bytes, first line "
                                              "\"{}\"), which would corrupt the host's output (`imrl plugins --json`): "
                                              "the host did not load it; write diagnostics to stderr",
                                              where, printed.size(), one_line(printed, false)),
                                  v.plugin_id)
                  .what();
    return v;
  }
  v.loads = true;
  return v;
}

std::optional<fs::path> probe_cache::default_file() {
  if (const char* chosen = std::getenv("IMRL_PROBE_CACHE"))
    return *chosen == '\0' ? std::nullopt : std::optional<fs::path>(chosen);
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg != nullptr && *xdg == '/') return fs::path(xdg) / "imrl" / "probes.json";
  const char* home = std::getenv("HOME");
  if (home != nullptr && *home == '/') return fs::path(home) / ".cache" / "imrl" / "probes.json";
  return std::nullopt;
}

probe_cache::probe_cache(std::optional<fs::path> file) : file_(std::move(file)) {
  if (!file_) return;
  std::ifstream in(*file_, std::ios::binary);
  if (!in) return;
  auto parsed = nlohmann::json::parse(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), nullptr, false);
  if (parsed.is_object()) records_ = std::move(parsed);
}

probe_verdict probe_cache::verdict_for(const fs::path& library, std::chrono::milliseconds limit) {
  const bool logging = std::getenv("IMRL_LOG_PROBES") != nullptr;
  std::error_code ec;
  const fs::path key_path = fs::weakly_canonical(fs::absolute(library, ec), ec);
  const std::string key = ec ? library.string() : key_path.string();
  struct stat info {};
  const bool known = ::stat(library.c_str(), &info) == 0;
  const auto size = static_cast<std::uint64_t>(info.st_size);
  const std::int64_t mtime_ns = std::int64_t{info.st_mtim.tv_sec} * 1'000'000'000 + info.st_mtim.tv_nsec;

  const auto record = records_.find(key);
  if (known && record != records_.end() && record->is_object()) {
    const nlohmann::json& r = *record;
    const bool same_file = r.value("size", std::uint64_t{0}) == size && r.value("mtime_ns", std::int64_t{-1}) == mtime_ns;
    const bool same_bytes =
        same_file || (r.value("size", std::uint64_t{0}) == size && !r.value("sha256", "").empty() && r.value("sha256", "") == content_hash(library));
    const std::chrono::milliseconds timed_out_after{r.value("timed_out_after_ms", std::int64_t{0})};
    if (same_bytes && (timed_out_after.count() == 0 || limit <= timed_out_after)) {
      if (!same_file) {
        (*record)["mtime_ns"] = mtime_ns;
        changed_ = true;
      }
      probe_verdict v;
      v.loads = r.value("loads", false);
      v.plugin_id = r.value("plugin_id", "");
      v.error = r.value("error", "");
      v.timed_out_after = timed_out_after;
      if (logging) fmt::print(stderr, "imrl: probe: {}: cached: {}\n", key, v.loads ? "loads" : "broken");
      return v;
    }
  }

  const auto started = steady::now();
  probe_verdict v = probe_library(library, limit);
  if (logging)
    fmt::print(stderr, "imrl: probe: {}: probed in {:.1f} ms: {}\n", key,
               std::chrono::duration<double, std::milli>(steady::now() - started).count(), v.loads ? "loads" : "broken");
  if (known && file_ && v.lasting) {
    records_[key] = {{"size", size},         {"mtime_ns", mtime_ns},     {"sha256", content_hash(library)},
                     {"loads", v.loads},     {"plugin_id", v.plugin_id}, {"error", v.error},
                     {"timed_out_after_ms", v.timed_out_after.count()}};
    changed_ = true;
  }
  return v;
}

void probe_cache::save() {
  if (!changed_ || !file_) return;
  // Libraries come and go (builds, tests' scratch folders): the records of those gone would
  // only grow the file.
  for (auto it = records_.begin(); it != records_.end();) {
    std::error_code ec;
    if (!fs::exists(it.key(), ec) && !ec)
      it = records_.erase(it);
    else
      ++it;
  }
  try {
    fs::create_directories(file_->parent_path());
    runtime::write_file_atomically(*file_, records_.dump(1));
  } catch (const std::exception&) {
    // A cache that cannot be written costs the next command its probes, nothing else.
  }
}

} // namespace imrl::registry
