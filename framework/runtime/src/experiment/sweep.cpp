#include "sweep.hpp"

#include "json_text.hpp"

#include <imrl/plugin.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <string_view>

namespace imrl::runtime {

namespace {

using json = nlohmann::json;
using json_pointer = json::json_pointer;

const param_spec sweep_mode_spec{
    .name = "sweep_mode", .type = param_type::string, .default_json = "\"product\"", .choices = "product|zip"};

/// One swept pointer and its list of values.
struct axis {
  std::string key; ///< the pointer as the sweep writes it
  json_pointer target;
  std::vector<std::string> tokens;
  const json* values = nullptr;
  std::string label;              ///< names the pointer in variant names
  std::vector<std::string> texts; ///< names each value in variant names
};

/// Letters, digits, '_', '.', '+' and '-': a part of a variant name that is safe in a file name
/// and never holds the ',' and '=' that join the parts.
bool name_safe(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
           c == '+' || c == '-';
  });
}

/// A value's part of a variant name: a number, true, false or null as JSON writes it, a string as
/// itself when that is name_safe, anything else as its position in the list ("#3", from 1).
std::string value_text(const json& value, std::size_t index) {
  if (value.is_number() || value.is_boolean() || value.is_null()) return value.dump();
  if (value.is_string() && name_safe(value.get_ref<const std::string&>())) return value.get<std::string>();
  return fmt::format("#{}", index + 1);
}

/// The last `count` tokens of `tokens` joined by '.'.
std::string suffix_of(const std::vector<std::string>& tokens, std::size_t count) {
  const auto first = tokens.end() - static_cast<std::ptrdiff_t>(std::min(count, tokens.size()));
  return fmt::format("{}", fmt::join(first, tokens.end(), "."));
}

/// Gives each axis the shortest suffix of its pointer's tokens that no other axis shares at that
/// length: "tau", "gamma"; "learner.params.alpha" beside "0.params.alpha".
void label_axes(std::vector<axis>& axes) {
  for (axis& a : axes) {
    for (std::size_t count = 1;; ++count) {
      a.label = suffix_of(a.tokens, count);
      const bool shared = std::any_of(axes.begin(), axes.end(), [&](const axis& other) {
        return &other != &a && suffix_of(other.tokens, count) == a.label;
      });
      if (!shared || count >= a.tokens.size()) break;
    }
  }
}

json_pointer entry_at(const axis& a) { return json_pointer("/sweep") / a.key; }

} // namespace

sweep_plan read_sweep(const json& doc, std::span<const std::string> changeable, const manifest_checker& check) {
  sweep_plan plan;
  const std::string mode =
      doc.contains("sweep_mode")
          ? check.checked_value(sweep_mode_spec, doc["sweep_mode"], json_pointer("/sweep_mode")).get<std::string>()
          : "product";
  if (!doc.contains("sweep")) return plan;
  const json& sweep = doc["sweep"];
  if (!sweep.is_object())
    check.fail("manifest.type", json_pointer("/sweep"),
               fmt::format("expected an object mapping JSON pointers to lists of values, e.g. "
                           R"({{"/learner/params/gamma": [0.9, 0.99]}}, found {})",
                           describe_value(sweep)));
  if (sweep.empty()) return plan;

  std::vector<axis> axes;
  for (const auto& [key, values] : sweep.items()) {
    axis a;
    a.key = key;
    const json_pointer at = json_pointer("/sweep") / key;
    try {
      a.target = json_pointer(key);
    } catch (const json::parse_error&) {
      check.fail("manifest.sweep", at,
                 fmt::format("'{}' is not a JSON pointer; a pointer starts with '/' and writes '~' in a key as '~0' "
                             "and '/' as '~1', e.g. /learner/params/gamma",
                             key));
    }
    a.tokens = pointer_tokens(a.target);
    if (a.tokens.empty() || std::find(changeable.begin(), changeable.end(), a.tokens.front()) == changeable.end())
      check.fail("manifest.sweep", at,
                 fmt::format("a sweep may change only what a variant may change, {}; '{}' points elsewhere",
                             fmt::join(changeable, ", "), key));
    for (const std::string& token : a.tokens)
      if (!name_safe(token))
        check.fail("manifest.sweep", at,
                   fmt::format("the key '{}' cannot name a variant: variant names of a sweep are built from the "
                               "pointers' keys, which use letters, digits, '_', '.', '+' and '-'",
                               token));
    if (!values.is_array() || values.empty())
      check.fail("manifest.type", at,
                 fmt::format("expected a non-empty list of values for {}, found {}", key, describe_value(values)));
    a.values = &values;
    for (std::size_t i = 0; i < values.size(); ++i)
      a.texts.push_back(value_text(values[i], i));
    axes.push_back(std::move(a));
  }

  // A pointer inside another would set one value twice, the order deciding which one wins.
  for (std::size_t i = 0; i + 1 < axes.size(); ++i) {
    const std::string outer = axes[i].key + "/";
    for (std::size_t j = i + 1; j < axes.size(); ++j)
      if (axes[j].key.starts_with(outer))
        check.fail("manifest.conflict", entry_at(axes[j]),
                   fmt::format("{} lies inside {}, which the sweep also sets", axes[j].key, axes[i].key));
  }

  label_axes(axes);
  for (std::size_t i = 0; i < axes.size(); ++i)
    for (std::size_t j = i + 1; j < axes.size(); ++j)
      if (axes[i].label == axes[j].label)
        check.fail("manifest.sweep", entry_at(axes[j]),
                   fmt::format("{} and {} would both be named '{}' in variant names", axes[i].key, axes[j].key,
                               axes[i].label));

  const bool zip = mode == "zip";
  std::size_t count = 1;
  for (const axis& a : axes) {
    if (zip) {
      if (a.values->size() != axes.front().values->size())
        check.fail("manifest.sweep", entry_at(a),
                   fmt::format(R"(sweep_mode "zip" pairs lists of equal length, but {} has {} values and {} has {})",
                               a.key, a.values->size(), axes.front().key, axes.front().values->size()));
      count = a.values->size();
    } else {
      // Within one list of a grid, two equal values would give two variants of the same point.
      for (std::size_t i = 0; i < a.values->size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
          if ((*a.values)[i] == (*a.values)[j] || a.texts[i] == a.texts[j])
            check.fail("manifest.duplicate", entry_at(a) / i,
                       fmt::format("{} appears twice in the list of {} (also at index {})",
                                   describe_value((*a.values)[i]), a.key, j));
      count = a.values->size() > max_sweep_points / count ? max_sweep_points + 1 : count * a.values->size();
    }
    if (count > max_sweep_points)
      check.fail("manifest.range", json_pointer("/sweep"),
                 fmt::format("the sweep has more than {} points; split it into several manifests", max_sweep_points));
  }

  for (std::size_t p = 0; p < count; ++p) {
    sweep_point point;
    point.values = json::object();
    std::vector<std::string> parts;
    // Product: the index of each axis is a digit of p in mixed radix, the last axis the fastest.
    std::size_t rest = p;
    std::vector<std::size_t> index(axes.size());
    for (std::size_t k = axes.size(); k-- > 0;) {
      index[k] = zip ? p : rest % axes[k].values->size();
      rest /= axes[k].values->size();
    }
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const axis& a = axes[k];
      parts.push_back(a.label + "=" + a.texts[index[k]]);
      point.values[a.key] = (*a.values)[index[k]];
      point.settings.push_back({a.target, entry_at(a) / index[k], (*a.values)[index[k]]});
    }
    point.name = fmt::format("{}", fmt::join(parts, ","));
    for (std::size_t earlier = 0; earlier < plan.points.size(); ++earlier)
      if (plan.points[earlier].name == point.name)
        check.fail("manifest.duplicate", json_pointer("/sweep"),
                   fmt::format("points {} and {} of the zipped lists are the same point, {}", earlier, p, point.name));
    plan.points.push_back(std::move(point));
  }
  plan.resolved = {{"sweep", sweep}, {"sweep_mode", mode}};
  return plan;
}

std::string point_variant_name(const std::string& over, const sweep_point& point) {
  return over == "base" ? point.name : over + "," + point.name;
}

std::vector<std::pair<json_pointer, json_pointer>> sweep_point::sources() const {
  std::vector<std::pair<json_pointer, json_pointer>> result;
  for (const sweep_setting& s : settings)
    result.emplace_back(s.target, s.at);
  return result;
}

json with_point(json doc, const sweep_point& point, const manifest_checker& check) {
  for (const sweep_setting& setting : point.settings) {
    const json_pointer& target = setting.target;
    json* node = &doc;
    json_pointer walked;
    for (const std::string& token : pointer_tokens(target)) {
      if (node->is_null()) *node = json::object();
      if (node->is_object()) {
        node = &(*node)[token];
      } else if (node->is_array()) {
        const long long index = array_index_of(token);
        if (index < 0 || static_cast<std::size_t>(index) >= node->size())
          check.fail("manifest.sweep", target,
                     fmt::format("{} is an array of {}, which has no element '{}' for this point to set",
                                 walked.to_string(), node->size(), token));
        node = &(*node)[static_cast<std::size_t>(index)];
      } else {
        check.fail("manifest.sweep", target,
                   fmt::format("{} is {}, which has no member '{}' for this point to set", walked.to_string(),
                               describe_value(*node), token));
      }
      walked /= token;
    }
    *node = setting.value;
  }
  return doc;
}

} // namespace imrl::runtime
