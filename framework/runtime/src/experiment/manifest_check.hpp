#pragma once
/// Checking manifest values and saying where a bad one is.

#include <imrl/plugin.hpp>
#include <imrl/runtime/errors.hpp>
#include <imrl/runtime/manifest.hpp>

#include "json_text.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace imrl::runtime {

/// A value as "found ..." shows it: scalars as JSON (long strings shortened), containers by kind.
[[nodiscard]] std::string describe_value(const nlohmann::json& value);

/// The error a text_problem of JSON text is reported with: "manifest.duplicate" or
/// "manifest.range", after `place` (the file and the line, or the override), naming the pointer
/// and, for a key given twice in a file (`lines`), both of its lines.
[[nodiscard]] user_error text_problem_error(std::string_view place, const text_problem& problem, bool lines);

/// Reports manifest errors naming the file, the line and the JSON pointer of the bad value.
///
/// Every error of a manifest is reported in one pass. fail() records the error and abandons the
/// part being checked; the resolution goes on with the next independent part (each top-level key,
/// component, parameter, variant), each run through part(); report() then throws them all. A
/// check written anywhere inside a part gets this by calling fail(). After max_reported errors,
/// fail() stops the pass at once.
///
/// A variant is checked as the base merged with its patch. A value the patch holds is reported
/// where the patch has it (/variants/<name>/...); any other comes from the base and is reported
/// where the base has it, marked "(in variant '<name>')". A point of a sweep is checked as that
/// document with the point's values set: a value a point sets is reported where the sweep lists it
/// (/sweep/<pointer>/<index>), marked with the point's variant name, as is any other value. A
/// phase is checked as its document merged with the phase's patch: a value the patch sets is
/// reported where the phase lists it (/phases/<index>/..., itself inside a variant's patch when
/// the variant sets the phases), marked with the phase's name.
class manifest_checker {
public:
  using json = nlohmann::json;
  using json_pointer = json::json_pointer;

  /// Errors one pass reports at most; past this many it stops.
  static constexpr std::size_t max_reported = 20;

  /// `source` must outlive the checker.
  explicit manifest_checker(const manifest_source& source)
      : source_(&source), errors_(std::make_shared<std::vector<error>>()) {}

  /// A checker for the merged document of variant `name`; `patch` must outlive it.
  [[nodiscard]] manifest_checker for_variant(std::string name, const json& patch) const;

  /// This checker for variant `name`, a point of a sweep: each pair of `sources` is a pointer the
  /// point sets and where the sweep lists its value.
  [[nodiscard]] manifest_checker for_point(std::string name,
                                           std::vector<std::pair<json_pointer, json_pointer>> sources) const;

  /// This checker for phase `name` of the document it checks, resolved as that document merged
  /// with the phase's patch: each pair of `sources` is a pointer the patch sets and where the
  /// document holds the patch's value (/phases/<index>/...).
  [[nodiscard]] manifest_checker for_phase(std::string name,
                                           std::vector<std::pair<json_pointer, json_pointer>> sources) const;
  /// "file:line: pointer: " for the value at `where` of the checked document (the line of its
  /// nearest enclosing value that the text holds; no line when the text holds none).
  [[nodiscard]] std::string location(const json_pointer& where) const;

  /// Records error `id` with location(where) followed by `message`, and abandons the current
  /// part (or, past max_reported errors, the whole pass: it throws them as user_errors). A base
  /// value that a variant rejects as the base does is recorded once, for the base.
  [[noreturn]] void fail(const std::string& id, const json_pointer& where, std::string_view message) const;

  /// Runs `check_part`; returns false when it failed (its error recorded), so that the caller can
  /// go on with the next independent part.
  template <class F> bool part(F&& check_part) const {
    try {
      check_part();
      return true;
    } catch (const abandoned_part&) {
      return false;
    }
  }

  /// Leaves the current part without recording anything: for a part that goes on past some
  /// failed sub-parts (their errors recorded already) to check the rest, and then gives up.
  [[noreturn]] void abandon() const { throw abandoned_part{}; }

  /// Errors recorded so far, by this checker and every checker made from it.
  [[nodiscard]] std::size_t error_count() const noexcept { return errors_->size(); }

  /// Throws the errors recorded, if any: one as a user_error, several as user_errors.
  void report() const;

  /// Records each key of `object` that is not in `known` (manifest.unknown_key), and returns: the
  /// known keys are worth checking still. The message
  /// is `what` followed by "did you mean" for a near miss, else by the known keys.
  void check_keys(const json& object, const json_pointer& where, std::span<const std::string> known,
                  std::string_view what) const;

  /// `value` checked against `spec`'s type, range and choices (manifest.type, manifest.range,
  /// manifest.choice), normalised: for an integer spec a real with no fractional part becomes an
  /// integer, for a real spec an integer becomes a real.
  [[nodiscard]] json checked_value(const param_spec& spec, const json& value, const json_pointer& where) const;

private:
  struct error {
    std::string id;
    std::string place;   ///< "file:line: pointer: " without a variant's note
    std::string message; ///< the whole message, location included
    std::string detail;  ///< what follows the location
    /// For an unknown key with a near miss that the object lacks: the pointer of that key.
    std::string near_miss;
  };
  /// Thrown by fail() to leave a part; part() catches it.
  struct abandoned_part {};

  /// Throws every error recorded as user_errors.
  [[noreturn]] void report_all(bool stopped_early) const;

  const manifest_source* source_;
  std::shared_ptr<std::vector<error>> errors_;
  std::string variant_; ///< the key of the patch in /variants
  const json* patch_ = nullptr;
  std::string shown_name_; ///< the variant's name in messages: variant_, or a sweep point's name
  std::vector<std::pair<json_pointer, json_pointer>> point_sources_;
  std::string phase_; ///< the phase checked, when the document is a phase's
  /// For a phase: each pointer its patch sets, and where in the phased document that value is.
  std::vector<std::pair<json_pointer, json_pointer>> phase_sources_;
};

/// The longest name a folder may have: NAME_MAX of Linux and of the common file systems.
inline constexpr std::size_t max_folder_name_bytes = 255;

/// Fails at `where` (id `id`) when `name`, the `what` that names a folder (the run directory
/// runs/<name>, a variant's saved runs), is longer than max_folder_name_bytes: found when the
/// manifest is checked, not by the first folder a run fails to make after making others.
void check_folder_name_length(const std::string& id, std::string_view what, const std::string& name,
                              const nlohmann::json::json_pointer& where, const manifest_checker& check);

} // namespace imrl::runtime
