#pragma once
// Runs one check in a child process with a time limit, and turns a crash, a hang or an early exit
// into a failed check that names the signal or the limit and the plugin call under way.

#include <imrl/conformance/suite.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <string_view>

namespace imrl::conformance::detail {

/// Records, for the parent's report if the child dies, which plugin call the check is making
/// (e.g. "step()") and, in a loop, at which step. A no-op outside a check's child process. Cheap
/// enough for a loop: note the call once, then the step each time round.
void note_call(std::string_view call) noexcept;
void note_step(std::int64_t step) noexcept;

/// What a child's body returns: the verdict and its texts, and any extra fields for the parent.
struct child_outcome {
  check_result result;
  nlohmann::json extra = nlohmann::json::object();
};

/// Forks; the child runs `body` with its stdout and stderr captured and sends back what it returns;
/// the parent waits at most `limit`. The result is named `name`; when the child crashes, hangs or
/// exits, what was expected is `expectation` and that it not do so. Never throws for what the
/// child does; throws std::system_error when it cannot fork or make a pipe.
[[nodiscard]] child_outcome run_in_child(std::string_view name, std::string_view expectation,
                                         std::chrono::milliseconds limit, const std::function<child_outcome()>& body);

} // namespace imrl::conformance::detail
