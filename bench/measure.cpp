#include "measure.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace imrl::bench {

namespace {

using clock = std::chrono::steady_clock;

double seconds_of(const std::function<void()>& body) {
  const auto start = clock::now();
  body();
  return std::chrono::duration<double>(clock::now() - start).count();
}

} // namespace

summary summarize(std::vector<double> values) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  const double median = n % 2 == 1 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2.0;
  return {median, values.front(), values.back()};
}

summary rate(const std::vector<double>& seconds, double work, double per) {
  std::vector<double> rates;
  for (double s : seconds)
    rates.push_back(work / s / per);
  return summarize(rates);
}

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

timings time_wall_and_cpu(const protocol& p, const std::function<void()>& body) {
  timings t;
  for (int i = 0; i < p.warmups; ++i)
    body();
  for (int i = 0; i < p.repetitions; ++i) {
    const double cpu_start = thread_cpu_seconds();
    t.wall.push_back(time_repetitions(protocol{0, 1}, body).front());
    t.cpu.push_back(thread_cpu_seconds() - cpu_start);
  }
  return t;
}

std::vector<double> cpu_repetitions(const protocol& p, const std::function<void()>& body) {
  for (int i = 0; i < p.warmups; ++i)
    body();
  std::vector<double> seconds;
  for (int i = 0; i < p.repetitions; ++i) {
    const double start = thread_cpu_seconds();
    body();
    seconds.push_back(thread_cpu_seconds() - start);
  }
  return seconds;
}

std::vector<double> time_repetitions(const protocol& p, const std::function<void()>& body) {
  for (int i = 0; i < p.warmups; ++i) body();
  std::vector<double> seconds;
  seconds.reserve(static_cast<std::size_t>(p.repetitions));
  for (int i = 0; i < p.repetitions; ++i) seconds.push_back(seconds_of(body));
  return seconds;
}

std::pair<std::vector<double>, std::vector<double>>
time_pairs(const protocol& p, const std::function<void()>& a, const std::function<void()>& b) {
  for (int i = 0; i < p.warmups; ++i) {
    a();
    b();
  }
  std::vector<double> ta, tb;
  for (int i = 0; i < p.repetitions; ++i) {
    if (i % 2 == 0) {
      ta.push_back(seconds_of(a));
      tb.push_back(seconds_of(b));
    } else {
      tb.push_back(seconds_of(b));
      ta.push_back(seconds_of(a));
    }
  }
  return {ta, tb};
}

child_usage run_child(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str())); // execv's signature
  args.push_back(nullptr);
  const auto start = clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot fork: ") + std::strerror(errno));
  if (pid == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    if (null >= 0) {
      ::dup2(null, STDIN_FILENO);
      ::dup2(null, STDOUT_FILENO);
      ::dup2(null, STDERR_FILENO);
    }
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  while (::wait4(pid, &status, 0, &usage) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("wait4 failed: ") + std::strerror(errno));
  }
  child_usage result;
  result.seconds = std::chrono::duration<double>(clock::now() - start).count();
  result.peak_rss_kib = usage.ru_maxrss;
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

} // namespace imrl::bench
