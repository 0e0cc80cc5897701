#pragma once
/// Marks of sweeps under way, DIR/.imrl/running/<host>-<pid>: a sweep's process writes one when it
/// starts and removes it once every one of its runs has ended. A mark whose process is gone is a
/// sweep that ended without finishing (stopped, killed, crashed, or a plugin ended the process with
/// os._exit or _exit, where no handler can report it), which `imrl status` and `--resume` report.

#include <filesystem>
#include <string>
#include <vector>

namespace imrl::runtime {

/// The mark of the sweep this process runs in `dir`. Throws user_error "io.write" when it cannot
/// be written. It stays unless finished() is called: a sweep that throws or is stopped has not
/// finished either.
class sweep_running_mark {
public:
  explicit sweep_running_mark(const std::filesystem::path& dir);
  /// Every run of the sweep has ended (ok or failed): removes the mark.
  void finished() const;

private:
  std::filesystem::path file_;
};

/// One sentence for each sweep in `dir` whose process ended before it finished: "the sweep started
/// at T (pid N on H) ended before it finished: ...". A mark of a process on another machine, which
/// cannot be looked at, is reported as still running there or ended.
[[nodiscard]] std::vector<std::string> interrupted_sweeps(const std::filesystem::path& dir);

/// Removes the marks of this machine's processes that are gone: a resumed sweep takes over what
/// they left unfinished.
void forget_interrupted_sweeps(const std::filesystem::path& dir);

} // namespace imrl::runtime
