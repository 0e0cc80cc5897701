#include "isolation.hpp"

#include "describe.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <system_error>

namespace imrl::conformance::detail {

namespace {

using clock = std::chrono::steady_clock;

/// Shared between a check's child and its parent (an anonymous shared mapping made before the
/// fork), so the parent still knows what the child was doing after the child has died.
struct activity_slot {
  std::array<char, 120> call{};
  std::atomic<std::int64_t> step{-1};
};

activity_slot* child_slot = nullptr; // set in the child process only
// Only the check's own thread takes notes: the threads a check starts would race on the slot.
thread_local bool on_check_thread = false;

/// The end of what the plugin printed is what explains a crash; the beginning rarely does.
constexpr std::size_t output_kept = 4096;
constexpr int output_lines_shown = 12;

class shared_slot {
public:
  shared_slot() {
    void* memory = ::mmap(nullptr, sizeof(activity_slot), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (memory == MAP_FAILED) throw std::system_error(errno, std::generic_category(), "mmap");
    slot_ = new (memory) activity_slot;
  }
  ~shared_slot() { ::munmap(slot_, sizeof(activity_slot)); }
  shared_slot(const shared_slot&) = delete;
  shared_slot& operator=(const shared_slot&) = delete;
  activity_slot* get() const noexcept { return slot_; }

private:
  activity_slot* slot_;
};

class pipe_pair {
public:
  pipe_pair() {
    if (::pipe2(fds_.data(), O_CLOEXEC) != 0) throw std::system_error(errno, std::generic_category(), "pipe2");
  }
  ~pipe_pair() {
    close_read();
    close_write();
  }
  pipe_pair(const pipe_pair&) = delete;
  pipe_pair& operator=(const pipe_pair&) = delete;
  int read_end() const noexcept { return fds_[0]; }
  int write_end() const noexcept { return fds_[1]; }
  void close_read() noexcept { close_fd(fds_[0]); }
  void close_write() noexcept { close_fd(fds_[1]); }

private:
  static void close_fd(int& fd) noexcept {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  std::array<int, 2> fds_{-1, -1};
};

void write_all(int fd, std::string_view text) noexcept {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    text.remove_prefix(static_cast<std::size_t>(n));
  }
}

std::string activity_text(const activity_slot& slot) {
  const std::string call(slot.call.data(), ::strnlen(slot.call.data(), slot.call.size()));
  if (call.empty()) return "before it called the plugin";
  const std::int64_t step = slot.step.load(std::memory_order_relaxed);
  return step >= 0 ? fmt::format("in {} at step {}", call, step) : fmt::format("in {}", call);
}

nlohmann::json encode(const child_outcome& out) {
  const check_result& r = out.result;
  return {{"result", to_string(r.result)},
          {"expected", r.expected},
          {"actual", r.actual},
          {"cause", r.cause},
          {"extra", out.extra}};
}

std::optional<child_outcome> decode(std::string_view name, const std::string& text) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  child_outcome out;
  out.result.name = std::string(name);
  const std::string verdict_text = j.value("result", "");
  out.result.result = verdict_text == "pass" ? verdict::pass : verdict_text == "skip" ? verdict::skip : verdict::fail;
  out.result.expected = j.value("expected", "");
  out.result.actual = j.value("actual", "");
  out.result.cause = j.value("cause", "");
  out.extra = j.value("extra", nlohmann::json::object());
  return out;
}

/// Whether the check's process has ended; it stays unreaped (a zombie), so its pid, which is its
/// group's id, cannot be reused before end_group has killed the group.
bool has_ended(pid_t pid) {
  siginfo_t info{};
  return ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid;
}

/// Kills the check's process and every process it or the plugin started that is still in its group.
void end_group(pid_t pid) noexcept {
  ::kill(-pid, SIGKILL);
  ::kill(pid, SIGKILL); // in case the child had not yet made its group
}

/// How often the parent looks whether the check's process has ended while a process it forked
/// still holds the pipes open: short next to a check, long next to a poll.
constexpr int ended_poll_ms = 20;

/// The last lines of what the child printed.
std::string output_tail(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
    text.remove_suffix(1);
  std::size_t start = text.size();
  for (int lines = 0; start > 0; --start)
    if (text[start - 1] == '\n' && ++lines == output_lines_shown) break;
  return std::string(text.substr(start));
}

std::string signal_name(int sig) {
  const char* abbreviation = ::sigabbrev_np(sig);
  const char* description = ::sigdescr_np(sig);
  return fmt::format("SIG{} ({})", abbreviation != nullptr ? abbreviation : std::to_string(sig).c_str(),
                     description != nullptr ? description : "unknown signal");
}

std::string signal_cause(int sig) {
  switch (sig) {
  case SIGSEGV:
  case SIGBUS:
    return "a memory error in the plugin: a null or dangling pointer, or an index outside an array "
           "(an -fsanitize=address build of the plugin shows where)";
  case SIGABRT:
    return "the plugin aborted: a failed assert(), std::terminate() (an exception leaving a noexcept "
           "function or a destructor) or heap corruption found by the allocator; its output may say which";
  case SIGFPE:
    return "an integer division by zero or an overflowing integer division in the plugin";
  case SIGILL:
  case SIGTRAP:
    return "the plugin reached undefined behaviour the compiler trapped (a missing return, "
           "__builtin_unreachable, a bad cast) or a compiled-in trap";
  case SIGKILL:
    return "something outside the check killed it, for example the out-of-memory killer";
  default:
    return "the plugin raised the signal or let it be raised; nothing in the SDK does";
  }
}

/// What a sanitizer's report in `output` found, with the name of the sanitizer: a sanitizer ends
/// the process itself (status 1) instead of letting a signal kill it, so its report is what says
/// what happened. The report's first line says it best; when only the end of a long report was kept
/// (its stack traces push the first line out), its last line, "SUMMARY: <sanitizer>: <what>", does.
std::optional<std::string> sanitizer_finding(std::string_view output) {
  std::optional<std::string> summed_up;
  for (std::size_t start = 0; start < output.size();) {
    const std::size_t end = std::min(output.find('\n', start), output.size());
    const std::string_view line = output.substr(start, end - start);
    start = end + 1;
    for (const std::string_view tool : {"AddressSanitizer", "LeakSanitizer", "ThreadSanitizer", "MemorySanitizer"}) {
      const std::string marker = fmt::format("ERROR: {}: ", tool);
      if (const std::size_t at = line.find(marker); at != std::string_view::npos)
        return fmt::format("{} ({})", tool, line.substr(at + marker.size()));
    }
    if (const std::size_t at = line.find(": runtime error: "); at != std::string_view::npos)
      return fmt::format("UndefinedBehaviorSanitizer ({}, at {})", line.substr(at + 17), line.substr(0, at));
    constexpr std::string_view summary = "SUMMARY: ";
    if (const std::size_t at = line.find(summary); at != std::string_view::npos) {
      const std::string_view rest = line.substr(at + summary.size());
      if (const std::size_t colon = rest.find(": ");
          colon != std::string_view::npos && rest.substr(0, colon).ends_with("Sanitizer"))
        summed_up = fmt::format("{} ({})", rest.substr(0, colon), rest.substr(colon + 2));
    }
  }
  return summed_up;
}

child_outcome failure(std::string_view name, std::string expected, std::string actual, std::string cause) {
  child_outcome out;
  out.result.name = std::string(name);
  out.result.result = verdict::fail;
  out.result.expected = std::move(expected);
  out.result.actual = std::move(actual);
  out.result.cause = std::move(cause);
  return out;
}

[[noreturn]] void run_child(const std::function<child_outcome()>& body, int result_fd, int output_fd,
                            activity_slot* slot, pid_t parent) {
  // A group of its own, which the parent ends whole: the processes a plugin forks are killed with
  // the check instead of outliving it (and holding its pipes open, which looked like a hang).
  ::setpgid(0, 0);
  // Out of the terminal's group, Ctrl-C no longer reaches the check; it dies with the parent.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(0);
  ::dup2(output_fd, STDOUT_FILENO);
  ::dup2(output_fd, STDERR_FILENO);
  child_slot = slot;
  on_check_thread = true;
  child_outcome out;
  try {
    out = body();
  } catch (const std::exception& e) {
    out = failure("", "the plugin reports errors only where its interface says it may",
                  fmt::format("an exception escaped {}: {}", activity_text(*slot), describe_exception(e)),
                  "the plugin threw where the check did not expect it; the message says why");
  } catch (...) {
    out = failure("", "the plugin reports errors only where its interface says it may",
                  fmt::format("an exception that is not a std::exception escaped {}", activity_text(*slot)),
                  "the plugin threw something that is not derived from std::exception");
  }
  write_all(result_fd, encode(out).dump());
  std::fflush(nullptr);
  // _exit: no static destructors or atexit handlers, which belong to the parent's program.
  ::_exit(0);
}

} // namespace

void note_call(std::string_view call) noexcept {
  if (child_slot == nullptr || !on_check_thread) return;
  const std::size_t n = std::min(call.size(), child_slot->call.size() - 1);
  std::memcpy(child_slot->call.data(), call.data(), n);
  child_slot->call[n] = '\0';
  child_slot->step.store(-1, std::memory_order_relaxed);
}

void note_step(std::int64_t step) noexcept {
  if (child_slot != nullptr && on_check_thread) child_slot->step.store(step, std::memory_order_relaxed);
}

child_outcome run_in_child(std::string_view name, std::string_view expectation, std::chrono::milliseconds limit,
                           const std::function<child_outcome()>& body) {
  shared_slot slot;
  pipe_pair result_pipe;
  pipe_pair output_pipe;
  std::fflush(nullptr); // else the child would print the parent's buffered output a second time
  const clock::time_point started = clock::now();
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::system_error(errno, std::generic_category(), "fork");
  if (pid == 0) run_child(body, result_pipe.write_end(), output_pipe.write_end(), slot.get(), parent);
  ::setpgid(pid, pid); // here too, so that the group exists whichever of the two runs first

  result_pipe.close_write();
  output_pipe.close_write();
  std::string result_text;
  std::string output;
  std::array<pollfd, 2> fds{pollfd{result_pipe.read_end(), POLLIN, 0}, pollfd{output_pipe.read_end(), POLLIN, 0}};
  std::array<std::string*, 2> sinks{&result_text, &output};
  const clock::time_point deadline = started + limit;
  bool timed_out = false;
  std::array<char, 4096> buffer{};
  bool ended = false;
  while (fds[0].fd >= 0 || fds[1].fd >= 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    // The check has ended though its pipes are still open: a process it forked holds them. Ending
    // the group closes them, and what is left in them is read to the end.
    if (!ended && has_ended(pid)) {
      ended = true;
      end_group(pid);
    }
    const int ready = ::poll(fds.data(), fds.size(),
                             static_cast<int>(std::clamp<std::int64_t>(left.count(), 1, ended_poll_ms)));
    if (ready < 0 && errno != EINTR) throw std::system_error(errno, std::generic_category(), "poll");
    for (std::size_t i = 0; ready > 0 && i < fds.size(); ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t n = ::read(fds[i].fd, buffer.data(), buffer.size());
      if (n > 0) {
        sinks[i]->append(buffer.data(), static_cast<std::size_t>(n));
        if (i == 1 && output.size() > 2 * output_kept) output.erase(0, output.size() - output_kept);
      } else if (n == 0 || errno != EINTR) {
        fds[i].fd = -1; // end of file: the child closed its end, normally by exiting
      }
    }
  }
  end_group(pid); // at the time limit, and after the check, so that nothing it started survives it
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const double seconds = std::chrono::duration<double>(clock::now() - started).count();
  if (output.size() > output_kept) output.erase(0, output.size() - output_kept);

  const std::string where = activity_text(*slot.get());
  child_outcome out;
  if (timed_out) {
    out = failure(
        name, fmt::format("{}, within the check's {:g} s", expectation, static_cast<double>(limit.count()) / 1000.0),
        fmt::format("it was still running after {:g} s, {}; it was killed", static_cast<double>(limit.count()) / 1000.0,
                    where),
        fmt::format("an endless loop or a wait that never ends in the plugin, {}", where));
  } else if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    out = failure(name, fmt::format("{}, without crashing", expectation),
                  fmt::format("the check's process was killed by {} {}", signal_name(sig), where), signal_cause(sig));
  } else if (auto decoded = decode(name, result_text); decoded && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    out = std::move(*decoded);
  } else if (const auto finding = sanitizer_finding(output)) {
    out = failure(name, fmt::format("{}, without crashing", expectation),
                  fmt::format("the check's process was stopped by {} {}", *finding, where),
                  "the sanitizer found a bug in the plugin; its report, in the output, says where");
  } else {
    out = failure(name, fmt::format("{}, without ending the process", expectation),
                  fmt::format("the check's process exited with status {} {}, before the check finished",
                              WIFEXITED(status) ? WEXITSTATUS(status) : -1, where),
                  "the plugin called exit(), quick_exit() or _exit(); a plugin reports errors by throwing");
  }
  out.result.name = std::string(name);
  out.result.seconds = seconds;
  if (out.result.result == verdict::fail) out.result.output = output_tail(output);
  return out;
}

} // namespace imrl::conformance::detail
