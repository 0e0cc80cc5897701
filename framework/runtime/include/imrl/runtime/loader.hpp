#pragma once
/// Loading plugin libraries (Boost.DLL) and creating objects from them.

#include <imrl/plugin.hpp>
#include <imrl/runtime/errors.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace imrl::runtime {

/// Why a library could not be loaded as a plugin. `plugin_id()` is the id its descriptor declares
/// when the ABI and fingerprint matched and that id is well-formed (so a registry can say which
/// plugin is broken), else empty.
class load_error : public user_error {
public:
  load_error(std::string id, const std::string& message, std::string plugin_id = {})
      : user_error(std::move(id), message), plugin_id_(std::move(plugin_id)) {}
  [[nodiscard]] const std::string& plugin_id() const noexcept { return plugin_id_; }

private:
  std::string plugin_id_;
};

/// "<id> is a learner plugin, not an environment plugin": the refusal of a plugin of another kind.
[[nodiscard]] std::string kind_mismatch(std::string_view id, plugin_kind is, plugin_kind wanted);

/// A plugin whose descriptor has been checked: from a shared library, or linked into this binary
/// (tests, static benchmarks). Every object it creates holds a reference to it, so the library
/// stays loaded for as long as any of its objects lives (Boost.DLL's lifetime rule).
class loaded_plugin : public std::enable_shared_from_this<loaded_plugin> {
public:
  /// Loads `path`, checks ABI and fingerprint before reading anything else, then the descriptor.
  /// Throws load_error (a user_error): "loader.not_a_library", "loader.truncated",
  /// "loader.wrong_architecture", "loader.missing_dependency", "loader.no_entry",
  /// "loader.abi_mismatch", "loader.fingerprint_mismatch", "loader.bad_descriptor",
  /// "loader.entry_threw". The file's ELF headers are checked before the dynamic linker maps it,
  /// so a truncated file is refused instead of crashing the process.
  static std::shared_ptr<const loaded_plugin> load(const std::filesystem::path& path);

  /// What load checks from the file alone, before any of the library's code runs: its ELF headers
  /// and that its dynamic symbols define the entry ("loader.no_entry" when they do not, so that a
  /// library that is not a plugin is never mapped). Throws load_error as load does.
  static void inspect(const std::filesystem::path& path);

  /// Wraps a descriptor linked into this binary; checked exactly as a loaded one.
  static std::shared_ptr<const loaded_plugin> from_descriptor(const plugin_descriptor& d,
                                                              std::filesystem::path origin = {});

  /// The host's copy of the plugin's descriptor: for a plugin of an older minor ABI, its fields
  /// and, for the fields that minor lacks, their defaults.
  [[nodiscard]] const plugin_descriptor& descriptor() const noexcept { return descriptor_; }
  [[nodiscard]] std::string_view id() const noexcept { return descriptor_.id; }
  [[nodiscard]] plugin_kind kind() const noexcept { return descriptor_.kind; }
  /// The library file; empty for a linked-in descriptor.
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

  /// Create objects; `params` must be complete (see manifest.hpp). An exception from the
  /// factory, or no object from it, is reported as plugin_error naming this plugin and the call;
  /// asking for another kind than this plugin's throws user_error "loader.wrong_kind".
  /// Each object holds this plugin (hence its library) until the object is destroyed. The objects
  /// of a 1.0 plugin come wrapped in adapters that translate its layouts, so that callers see
  /// only objects of this host's ABI.
  [[nodiscard]] std::shared_ptr<environment> make_environment(const nlohmann::json& params) const;
  [[nodiscard]] std::shared_ptr<learner> make_learner(const nlohmann::json& params,
                                                      const learner_context& ctx) const;
  [[nodiscard]] std::shared_ptr<motivation> make_motivation(const nlohmann::json& params,
                                                            const motivation_context& ctx) const;
  [[nodiscard]] std::shared_ptr<representation> make_representation(const nlohmann::json& params,
                                                                    const representation_context& ctx) const;

  loaded_plugin(std::shared_ptr<void> library, const plugin_descriptor& d, std::filesystem::path p)
      : library_(std::move(library)), descriptor_(d), path_(std::move(p)) {}

private:
  std::shared_ptr<void> library_; // a boost::dll::shared_library, or null for linked-in plugins
  plugin_descriptor descriptor_;
  std::filesystem::path path_;
};

/// The one-sentence reason `abi_major`/`abi_minor`/`fingerprint` cannot load in this host, naming
/// the field, the plugin's value and the host's; nullopt when compatible. `what` names the plugin
/// (its file) in the sentence.
[[nodiscard]] std::optional<std::string> compatibility_problem(std::uint32_t abi_major, std::uint32_t abi_minor,
                                                               const build_fingerprint& fingerprint,
                                                               std::string_view what);

/// What is wrong with a descriptor's fields (kind, id grammar, version, summary, schema defaults
/// against their own types and ranges, the factory matching the kind); nullopt when valid.
[[nodiscard]] std::optional<std::string> descriptor_problem(const plugin_descriptor& d);

/// True when `id` has the form namespace/name-vN (lowercase letters, digits, '-', '_').
[[nodiscard]] bool valid_plugin_id(std::string_view id);

/// An exception thrown by plugin code, or a contract it broke (a non-finite reward), reported
/// with the plugin id, the call and, when known, the step.
class plugin_error : public user_error {
public:
  plugin_error(std::string plugin_id, std::string call, const std::string& what, std::int64_t step = -1);
  [[nodiscard]] const std::string& plugin_id() const noexcept { return plugin_id_; }
  [[nodiscard]] const std::string& call() const noexcept { return call_; }

private:
  std::string plugin_id_, call_;
};

/// The plugin call a thread is making, so that a plugin ending the process in it (exit()) can be
/// named: see report_plugins_ending_the_process.
struct plugin_call {
  std::string_view plugin_id;
  const char* call;
  std::int64_t step;
};

/// The innermost plugin call under way on this thread, or null; guarded sets it.
inline thread_local const plugin_call* plugin_call_in_progress = nullptr;

/// Marks `call` as the one under way on this thread for its lifetime, restoring the outer one.
class plugin_call_mark {
public:
  explicit plugin_call_mark(const plugin_call& call) noexcept : outer_(plugin_call_in_progress) {
    plugin_call_in_progress = &call;
  }
  ~plugin_call_mark() { plugin_call_in_progress = outer_; }
  plugin_call_mark(const plugin_call_mark&) = delete;
  plugin_call_mark& operator=(const plugin_call_mark&) = delete;

private:
  const plugin_call* outer_;
};

/// Once this has been called, a plugin that calls exit() or quick_exit() during a guarded call ends
/// the process with status plugin_ended_process_status and the message
/// "[imrl.plugin.ended_process] plugin X ended the process (exit) from step() at step N ..." on
/// stderr, instead of with the status it chose (often 0, which would pass for success). An exit
/// outside plugin calls is left alone. Registers its handlers once however often it is called.
void report_plugins_ending_the_process();
inline constexpr int plugin_ended_process_status = 3;

/// Runs `f()`, rethrowing any exception it lets out as plugin_error(plugin_id, call, step), and
/// marks the call as under way while it runs. Costs two thread-local stores on the normal path.
template <class F>
decltype(auto) guarded(std::string_view plugin_id, const char* call, std::int64_t step, F&& f) {
  const plugin_call here{plugin_id, call, step};
  const plugin_call_mark mark(here);
  try {
    return f();
  } catch (const plugin_error&) {
    throw;
  } catch (const std::exception& e) {
    throw plugin_error(std::string(plugin_id), call, e.what(), step);
  } catch (...) {
    throw plugin_error(std::string(plugin_id), call, "an exception that is not a std::exception", step);
  }
}

} // namespace imrl::runtime
