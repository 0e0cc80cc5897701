#include "isolation.hpp"

#include "run_record.hpp"
#include "write_all.hpp"

#include <imrl/runtime/errors.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <optional>
#include <stdexcept>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <system_error>
#include <thread>
#include <unistd.h>

namespace imrl::runtime {

namespace {

using clock = std::chrono::steady_clock;

// A child tells the parent what became of its run in its result file, and exits with status 0:
// the file holds the run's record, or this marker when the run was stopped on request. Any other
// end (a signal, another exit status, an empty file) is a crash, whatever a plugin's exit() says.
constexpr std::string_view interrupted_marker = "imrl-run-interrupted";

// How often the parent looks at its children: short next to any run worth isolating.
constexpr auto poll_interval = std::chrono::milliseconds(2);

static_assert(std::atomic<std::int64_t>::is_always_lock_free, "progress counters are shared across processes");

/// Progress counters in memory shared with the children (which inherit it across fork): child k
/// advances counter k as it trains, the parent reads it for progress reports and for how far a
/// crashed run got.
class shared_counters {
public:
  explicit shared_counters(std::size_t count) : count_(count) {
    void* memory = ::mmap(nullptr, bytes(), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (memory == MAP_FAILED)
      throw user_error("run.isolate", fmt::format("cannot map memory shared with the runs' processes: {}",
                                                  std::generic_category().message(errno)));
    counters_ = static_cast<std::atomic<std::int64_t>*>(memory);
    for (std::size_t i = 0; i < count_; ++i) new (counters_ + i) std::atomic<std::int64_t>(0);
  }
  ~shared_counters() { ::munmap(counters_, bytes()); }
  shared_counters(const shared_counters&) = delete;
  shared_counters& operator=(const shared_counters&) = delete;

  std::atomic<std::int64_t>& operator[](std::size_t i) noexcept { return counters_[i]; }

private:
  [[nodiscard]] std::size_t bytes() const noexcept { return count_ * sizeof(std::atomic<std::int64_t>); }
  std::size_t count_;
  std::atomic<std::int64_t>* counters_ = nullptr;
};

std::string read_all(int fd) {
  struct stat info {};
  if (::fstat(fd, &info) != 0) throw std::runtime_error(std::generic_category().message(errno));
  std::string bytes(static_cast<std::size_t>(info.st_size), '\0');
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::pread(fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("the result file ends early");
    done += static_cast<std::size_t>(n);
  }
  return bytes;
}

/// The child's whole life: run, report, and leave without running anything of the parent's
/// (atexit handlers, static destructors), which may belong to threads that do not exist here.
[[noreturn]] void child_main(const manifest& m, const pending_run& p, std::atomic<std::int64_t>* counter, int fd,
                             const std::atomic<bool>* stop, pid_t parent) {
  // Die with the parent: nobody would collect this run's result, and a hung run would live on.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(0);
  try {
    const run_result r = run_one(m.variants[p.variant_index], m.root_seed, p.seed, counter, run_limits{stop, 0.0});
    write_all(fd, r.interrupted ? std::string(interrupted_marker)
                                : encode_run(r, m.variants[p.variant_index].variant, ""));
  } catch (...) {
    // Nothing written: the parent reports that no result came.
  }
  std::fflush(nullptr); // what the plugins printed
  ::_exit(0);
}

struct child {
  pid_t pid;
  pending_run run;
  std::size_t slot;
  int result_fd;
  clock::time_point start;
  std::int64_t reported_steps = 0;
};

run_result failed(const child& c, const manifest& m, std::int64_t steps, const std::string& id, const std::string& why) {
  run_result r;
  r.variant_index = c.run.variant_index;
  r.seed = c.run.seed;
  r.steps_done = steps;
  r.seconds = std::chrono::duration<double>(clock::now() - c.start).count();
  const std::int64_t total = m.variants[c.run.variant_index].steps;
  r.error = user_error(id, steps > 0 ? fmt::format("{} (after at least {} of {} steps)", why, steps, total) : why).what();
  return r;
}

run_result interrupted(const child& c) {
  run_result r;
  r.variant_index = c.run.variant_index;
  r.seed = c.run.seed;
  r.interrupted = true;
  return r;
}

/// What became of the run of child `c`, which ended with wait status `status`.
run_result outcome(const child& c, int status, const manifest& m, std::int64_t steps, bool stopping) {
  const std::string& variant = m.variants[c.run.variant_index].variant;
  if (WIFSIGNALED(status)) {
    const int signal = WTERMSIG(status);
    // Ctrl-C reaches the whole process group: a child it killed was stopped on request.
    if (stopping && (signal == SIGINT || signal == SIGTERM)) return interrupted(c);
    return failed(c, m, steps, "run.crashed",
                  fmt::format("the run's process was killed by signal {} ({})", signal, ::strsignal(signal)));
  }
  const int exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : status;
  std::string result;
  try {
    if (exit_status == 0) result = read_all(c.result_fd);
  } catch (const std::runtime_error& e) {
    return failed(c, m, steps, "run.crashed", fmt::format("the run's result cannot be read: {}", e.what()));
  }
  if (result.empty())
    return failed(c, m, steps, "run.crashed",
                  fmt::format("the run's process exited with status {} before it reported a result", exit_status));
  if (result == interrupted_marker) return interrupted(c);
  try {
    // No fingerprint between a run's process and its parent, which knows the run; the store
    // saves the run with its own (run_store::save).
    run_result r = decode_run(result, variant, c.run.seed, "");
    r.variant_index = c.run.variant_index;
    return r;
  } catch (const std::runtime_error& e) {
    return failed(c, m, steps, "run.crashed",
                  fmt::format("the run's process ended without a whole result: {}", e.what()));
  }
}

/// The children of one isolated sweep. Whatever happens to the sweep, none outlives it.
class supervisor {
public:
  supervisor(const manifest& m, const sweep_options& options, unsigned jobs)
      : m_(m), options_(options), counters_(jobs) {
    for (unsigned slot = jobs; slot-- > 0;) free_slots_.push_back(slot);
  }
  ~supervisor() {
    for (child& c : children_) {
      ::kill(c.pid, SIGKILL);
      int status = 0;
      ::waitpid(c.pid, &status, 0);
      ::close(c.result_fd);
    }
  }
  supervisor(const supervisor&) = delete;
  supervisor& operator=(const supervisor&) = delete;

  [[nodiscard]] bool full() const noexcept { return free_slots_.empty(); }
  [[nodiscard]] bool idle() const noexcept { return children_.empty(); }

  /// Starts run `p` in a child process. Throws user_error "run.isolate".
  void start(const pending_run& p) {
    const int fd = ::memfd_create("imrl-run-result", MFD_CLOEXEC);
    if (fd < 0) cannot_start(errno);
    const std::size_t slot = free_slots_.back();
    counters_[slot].store(0);
    std::fflush(nullptr); // or the child would print what is buffered here a second time
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      const int error = errno;
      ::close(fd);
      cannot_start(error);
    }
    if (pid == 0) child_main(m_, p, &counters_[slot], fd, options_.stop, parent);
    free_slots_.pop_back();
    children_.push_back(child{pid, p, slot, fd, clock::now()});
  }

  /// Reports progress, and hands each child that has ended, or is killed now (time limit, stop),
  /// to `finished`.
  void poll(const std::function<void(std::size_t, run_result&&)>& finished) {
    const bool stopping = options_.stop != nullptr && options_.stop->load();
    for (std::size_t i = 0; i < children_.size();) {
      child& c = children_[i];
      const std::int64_t steps = counters_[c.slot].load();
      if (options_.steps_counter != nullptr) options_.steps_counter->fetch_add(steps - c.reported_steps);
      c.reported_steps = steps;

      int status = 0;
      const pid_t waited = ::waitpid(c.pid, &status, WNOHANG);
      std::optional<run_result> result;
      if (waited == c.pid) {
        result = outcome(c, status, m_, steps, stopping);
      } else if (waited < 0) {
        result = failed(c, m_, steps, "run.crashed",
                        fmt::format("the run's process cannot be waited for: {}", std::generic_category().message(errno)));
      } else if (stopping) {
        reap(c);
        result = interrupted(c);
      } else if (const double limit = options_.run_timeout;
                 limit > 0 && std::chrono::duration<double>(clock::now() - c.start).count() > limit) {
        reap(c);
        result = failed(c, m_, steps, "run.timeout",
                        fmt::format("the run took longer than its time limit of {} s (--run-timeout) and its "
                                    "process was killed",
                                    limit));
      }
      if (!result) {
        ++i;
        continue;
      }
      ::close(c.result_fd);
      free_slots_.push_back(c.slot);
      const std::size_t index = c.run.index;
      children_.erase(children_.begin() + static_cast<std::ptrdiff_t>(i));
      finished(index, std::move(*result));
    }
  }

private:
  [[noreturn]] static void cannot_start(int error) {
    throw user_error("run.isolate",
                     fmt::format("cannot start a process for a run: {}", std::generic_category().message(error)));
  }
  static void reap(const child& c) {
    ::kill(c.pid, SIGKILL);
    int status = 0;
    while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
    }
  }

  const manifest& m_;
  const sweep_options& options_;
  shared_counters counters_;
  std::vector<std::size_t> free_slots_;
  std::vector<child> children_;
};

} // namespace

void run_isolated(const manifest& m, const std::vector<pending_run>& runs, unsigned jobs, const sweep_options& options,
                  const std::function<bool()>& may_start,
                  const std::function<void(std::size_t, run_result&&)>& finished) {
  supervisor children(m, options, jobs);
  std::exception_ptr cannot_start;
  for (std::size_t next = 0;;) {
    while (!cannot_start && !children.full() && next < runs.size() && may_start()) {
      try {
        children.start(runs[next]);
        ++next;
      } catch (const user_error&) {
        cannot_start = std::current_exception();
      }
    }
    if (children.idle()) break;
    std::this_thread::sleep_for(poll_interval);
    children.poll(finished);
  }
  if (cannot_start) std::rethrow_exception(cannot_start);
}

} // namespace imrl::runtime
