// A plugin that ends the process (exit(), quick_exit()) in the middle of a call: the host would
// otherwise end with the plugin's status, often 0, and no result files, which looks like success.
#include <imrl/runtime/loader.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <unistd.h>

namespace imrl::runtime {
namespace {

/// Runs in the thread that called exit(): its plugin_call_in_progress is the call that did.
void report_call_ending_the_process() noexcept {
  const plugin_call* call = plugin_call_in_progress;
  if (call == nullptr) return; // the host's own exit
  const std::string where = call->step >= 0 ? fmt::format("{}() at step {}", call->call, call->step)
                                            : fmt::format("{}()", call->call);
  const std::string message =
      fmt::format("imrl: [imrl.plugin.ended_process] plugin {} ended the process (exit) from {}; a plugin reports "
                  "errors by throwing. The runs saved before it are kept: finish the sweep with `imrl run ... "
                  "--resume`, with --isolate to fail only this run\n",
                  call->plugin_id, where);
  std::fflush(nullptr); // what was printed before, ahead of the message
  for (std::string_view left = message; !left.empty();) {
    const ssize_t n = ::write(STDERR_FILENO, left.data(), left.size());
    if (n <= 0) break;
    left.remove_prefix(static_cast<std::size_t>(n));
  }
  // _exit: the other atexit handlers and static destructors would run under threads still in
  // plugin calls, and the status must not be the plugin's.
  ::_exit(plugin_ended_process_status);
}

} // namespace

void report_plugins_ending_the_process() {
  static std::once_flag registered;
  std::call_once(registered, [] {
    std::atexit(report_call_ending_the_process);
    std::at_quick_exit(report_call_ending_the_process);
  });
}

} // namespace imrl::runtime
