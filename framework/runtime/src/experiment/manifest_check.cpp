#include "manifest_check.hpp"

#include "json_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

namespace imrl::runtime {

namespace {

using json = nlohmann::json;

/// Edit distance where inserting, deleting or replacing a character, or swapping two adjacent
/// ones, costs 1 (optimal string alignment). Swaps count once because they are the commonest
/// typing slip ("alpah"): plain Levenshtein would count 2 and miss it for short words.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i)
    d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j)
    d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + substitution});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::string format_bound(double bound) { return fmt::format("{}", bound); }

bool bounded_below(const param_spec& spec) { return spec.min > -unbounded; }
bool bounded_above(const param_spec& spec) { return spec.max < unbounded; }

/// " in [0, 1]", " >= 1", " <= 5" or "": the range as it completes "expected an integer...".
std::string range_phrase(const param_spec& spec) {
  if (bounded_below(spec) && bounded_above(spec))
    return fmt::format(" in [{}, {}]", format_bound(spec.min), format_bound(spec.max));
  if (bounded_below(spec)) return " >= " + format_bound(spec.min);
  if (bounded_above(spec)) return " <= " + format_bound(spec.max);
  return "";
}

std::vector<std::string> split_choices(std::string_view choices) {
  std::vector<std::string> result;
  while (!choices.empty()) {
    const auto bar = choices.find('|');
    result.emplace_back(choices.substr(0, bar));
    choices = bar == std::string_view::npos ? std::string_view{} : choices.substr(bar + 1);
  }
  return result;
}

std::string suggestion_suffix(std::string_view word, const std::vector<std::string>& candidates) {
  const auto close = did_you_mean(word, candidates);
  return close ? fmt::format("; did you mean '{}'?", *close) : std::string{};
}

} // namespace

std::optional<std::string> did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(1, word.size() / 3);
  std::optional<std::string> best;
  std::size_t best_distance = limit + 1;
  for (const auto& candidate : candidates) {
    const std::size_t distance = edit_distance(word, candidate);
    if (distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

std::string describe_value(const json& value) {
  switch (value.type()) {
  case json::value_t::object:
    return "an object";
  case json::value_t::array:
    return "an array";
  case json::value_t::string: {
    constexpr std::size_t longest = 40;
    auto text = value.dump();
    if (text.size() > longest) text = text.substr(0, longest - 4) + "...\"";
    return text;
  }
  default:
    return value.dump();
  }
}

user_error text_problem_error(std::string_view place, const text_problem& problem, bool lines) {
  if (problem.what == text_problem::kind::underflow)
    return user_error("manifest.range",
                      fmt::format("{}: {}: {} is too small for a double, which would read it as 0; write 0, or a "
                                  "number of magnitude at least {:.2g}",
                                  place, problem.pointer.to_string(), problem.number,
                                  std::numeric_limits<double>::min()));
  const std::string where = lines ? fmt::format(", at lines {} and {}", problem.first_line, problem.line) : "";
  return user_error("manifest.duplicate",
                    fmt::format("{}: {}: the key '{}' appears twice in one object{}; JSON would keep only the last "
                                "without a word, so give it once",
                                place, problem.pointer.to_string(), problem.pointer.back(), where));
}

void check_folder_name_length(const std::string& id, std::string_view what, const std::string& name,
                              const manifest_checker::json_pointer& where, const manifest_checker& check) {
  if (name.size() > max_folder_name_bytes)
    check.fail(id, where,
               fmt::format("{} {} is {} bytes long, but it names a folder, and a folder's name has at most {} bytes; "
                           "choose a shorter one",
                           what, describe_value(name), name.size(), max_folder_name_bytes));
}

manifest_checker manifest_checker::for_variant(std::string name, const json& patch) const {
  manifest_checker checker(*this);
  checker.shown_name_ = name;
  checker.variant_ = std::move(name);
  checker.patch_ = &patch;
  return checker;
}

manifest_checker manifest_checker::for_point(std::string name,
                                             std::vector<std::pair<json_pointer, json_pointer>> sources) const {
  manifest_checker checker = *this;
  checker.shown_name_ = std::move(name);
  checker.point_sources_ = std::move(sources);
  return checker;
}

manifest_checker manifest_checker::for_phase(std::string name,
                                             std::vector<std::pair<json_pointer, json_pointer>> sources) const {
  manifest_checker checker = *this;
  checker.phase_ = std::move(name);
  checker.phase_sources_ = std::move(sources);
  return checker;
}

namespace {

/// The pointer that the pair of `sources` whose first pointer holds `where` maps it to (the rest of
/// `where` below that pointer kept), or nothing.
std::optional<nlohmann::json::json_pointer>
mapped(const std::vector<std::pair<nlohmann::json::json_pointer, nlohmann::json::json_pointer>>& sources,
       const nlohmann::json::json_pointer& where) {
  const auto at = where.to_string();
  const auto found = std::find_if(sources.begin(), sources.end(), [&](const auto& source) {
    const auto target = source.first.to_string();
    return at.starts_with(target) && (at.size() == target.size() || at[target.size()] == '/');
  });
  if (found == sources.end()) return std::nullopt;
  return found->second / nlohmann::json::json_pointer(at.substr(found->first.to_string().size()));
}

} // namespace

std::string manifest_checker::location(const json_pointer& where) const {
  json_pointer shown = where;
  std::string note;
  const bool in_variant = patch_ != nullptr || !point_sources_.empty();
  if (in_variant) note = fmt::format(" (in variant '{}')", shown_name_);
  if (!phase_.empty()) {
    if (std::optional<json_pointer> in_phase = mapped(phase_sources_, where)) shown = *in_phase;
    note = in_variant ? fmt::format(" (in phase '{}' of variant '{}')", phase_, shown_name_)
                      : fmt::format(" (in phase '{}')", phase_);
  }
  if (std::optional<json_pointer> from_point = mapped(point_sources_, shown)) {
    shown = *from_point;
  } else if (patch_ != nullptr && patch_->contains(shown)) {
    shown = json_pointer("/variants") / variant_ / shown;
    if (point_sources_.empty() && phase_.empty()) note.clear();
  }
  int line = 0;
  for (auto enclosing = shown; line == 0; enclosing = enclosing.parent_pointer()) {
    line = line_of(source_->text, enclosing);
    if (enclosing.empty()) break;
  }
  std::string result = source_->name + (line > 0 ? fmt::format(":{}: ", line) : ": ");
  if (!shown.empty() || !note.empty()) result += shown.to_string() + note + ": ";
  return result;
}

void manifest_checker::fail(const std::string& id, const json_pointer& where, std::string_view message) const {
  // A key missing where a misspelt one was found ("stpes" for "steps", "cout" in seeds) is that
  // same slip, already reported with its "did you mean".
  if (id == "manifest.missing_key" && std::any_of(errors_->begin(), errors_->end(), [&](const error& e) {
        return e.id == "manifest.unknown_key" && !e.near_miss.empty() &&
               (e.near_miss == where.to_string() || json_pointer(e.near_miss).parent_pointer() == where);
      }))
    throw abandoned_part{};
  const std::string place = location(where);
  const bool from_base = phase_.empty() && (patch_ == nullptr || !patch_->contains(where));
  // The place as the base reports it: a variant's note dropped.
  const std::string base_place = patch_ == nullptr || !from_base ? place : manifest_checker(*source_).location(where);
  const bool reported = from_base && std::any_of(errors_->begin(), errors_->end(), [&](const error& e) {
                          return e.id == id && e.place == base_place && e.detail == message;
                        });
  if (!reported) errors_->push_back({id, base_place, place + std::string(message), std::string(message), {}});
  if (errors_->size() > max_reported) {
    errors_->pop_back();
    report_all(true);
  }
  throw abandoned_part{};
}

void manifest_checker::report() const {
  if (errors_->empty()) return;
  if (errors_->size() == 1) throw user_error(errors_->front().id, errors_->front().message);
  report_all(false);
}

void manifest_checker::report_all(bool stopped_early) const {
  std::vector<user_error> all;
  for (const error& e : *errors_)
    all.emplace_back(e.id, e.message);
  throw user_errors(std::move(all), stopped_early
                                        ? fmt::format("{}: stopped after the first {} errors; fix these and check "
                                                      "again for the rest",
                                                      source_->name, max_reported)
                                        : fmt::format("{}: {} errors", source_->name, errors_->size()));
}

void manifest_checker::check_keys(const json& object, const json_pointer& where, std::span<const std::string> known,
                                  std::string_view what) const {
  const std::vector<std::string> candidates(known.begin(), known.end());
  for (const auto& item : object.items()) {
    if (std::find(known.begin(), known.end(), item.key()) != known.end()) continue;
    const auto close = did_you_mean(item.key(), candidates);
    const std::string suffix = close ? fmt::format("; did you mean '{}'?", *close)
                                     : fmt::format("; expected one of {}", fmt::join(known, ", "));
    // Each unknown key is an error of its own, and the known keys are still checked.
    const std::size_t before = errors_->size();
    part([&] { fail("manifest.unknown_key", where / item.key(), std::string(what) + suffix); });
    if (close && !object.contains(*close) && errors_->size() > before)
      errors_->back().near_miss = (where / *close).to_string();
  }
}

json manifest_checker::checked_value(const param_spec& spec, const json& value, const json_pointer& where) const {
  const auto check_range = [&](double x) {
    if (x >= spec.min && x <= spec.max) return;
    std::string message;
    if (bounded_below(spec) && bounded_above(spec)) {
      message =
          fmt::format("{} is outside [{}, {}]", describe_value(value), format_bound(spec.min), format_bound(spec.max));
    } else if (x < spec.min) {
      message = fmt::format("{} is below the minimum {}", describe_value(value), format_bound(spec.min));
    } else {
      message = fmt::format("{} is above the maximum {}", describe_value(value), format_bound(spec.max));
    }
    fail("manifest.range", where, message);
  };
  const auto expected = [&](std::string_view what) {
    return fmt::format("expected {}, found {}", what, describe_value(value));
  };

  switch (spec.type) {
  case param_type::real: {
    if (!value.is_number()) fail("manifest.type", where, expected("a real number" + range_phrase(spec)));
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail("manifest.type", where, expected("a finite real number" + range_phrase(spec)));
    check_range(x);
    return json(x);
  }
  case param_type::integer: {
    // 2^63: every double below it in magnitude converts to std::int64_t exactly.
    constexpr double int64_limit = 9223372036854775808.0;
    std::int64_t n = 0;
    if (value.is_number_unsigned()) {
      if (value.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        fail("manifest.range", where, fmt::format("{} does not fit a 64-bit integer", describe_value(value)));
      n = value.get<std::int64_t>();
    } else if (value.is_number_integer()) {
      n = value.get<std::int64_t>();
    } else if (value.is_number_float() && std::isfinite(value.get<double>()) &&
               std::trunc(value.get<double>()) == value.get<double>()) {
      const double x = value.get<double>();
      if (x >= int64_limit || x < -int64_limit)
        fail("manifest.range", where, fmt::format("{} does not fit a 64-bit integer", describe_value(value)));
      n = static_cast<std::int64_t>(x);
    } else {
      fail("manifest.type", where, expected("an integer" + range_phrase(spec)));
    }
    check_range(static_cast<double>(n));
    return json(n);
  }
  case param_type::boolean:
    if (!value.is_boolean()) fail("manifest.type", where, expected("true or false"));
    return value;
  case param_type::string: {
    if (!value.is_string()) fail("manifest.type", where, expected("a string"));
    const auto choices = split_choices(spec.choices);
    const auto& text = value.get_ref<const std::string&>();
    if (!choices.empty() && std::find(choices.begin(), choices.end(), text) == choices.end()) {
      fail("manifest.choice", where,
           fmt::format("expected one of {}, found {}{}", spec.choices, describe_value(value),
                       suggestion_suffix(text, choices)));
    }
    // A file named relative to the manifest's folder is handed to the plugin as an absolute path,
    // since the plugin cannot know that folder; any other text (a module name) passes as it is.
    if (std::string_view(spec.unit) == "path" && !text.empty() && std::filesystem::path(text).is_relative()) {
      const std::filesystem::path beside = source_->base_dir / text;
      std::error_code unreadable;
      if (std::filesystem::exists(beside, unreadable))
        return json(std::filesystem::absolute(beside).lexically_normal().string());
    }
    return value;
  }
  case param_type::array:
    if (!value.is_array()) fail("manifest.type", where, expected("an array"));
    return value;
  case param_type::object:
    if (!value.is_object()) fail("manifest.type", where, expected("an object"));
    return value;
  }
  fail("manifest.type", where, "the plugin declares this parameter with a type this host does not know");
}

} // namespace imrl::runtime
