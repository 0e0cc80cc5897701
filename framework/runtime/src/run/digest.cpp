#include <imrl/runtime/digest.hpp>
#include <imrl/runtime/errors.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <vector>

namespace imrl::runtime {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

/// `object[key]` when `object` is an object holding it, else null: a digest is made of what the
/// files hold, and a field that is missing shows as "-" rather than stopping the command.
const json& member(const json& object, const char* key) {
  static const json null;
  if (!object.is_object()) return null;
  const auto found = object.find(key);
  return found == object.end() ? null : *found;
}

json read_json_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return json();
  return json::parse(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), nullptr, false);
}

/// A number as the tables show it: integers with thousands separators, others with `decimals`
/// decimals; "-" for null (no value: never acquired, no evaluations).
std::string shown(const json& value, int decimals = 0) {
  if (!value.is_number()) return "-";
  const double x = value.get<double>();
  if (decimals == 0) {
    const long long rounded = std::llround(x);
    const std::string digits = fmt::format("{}", rounded < 0 ? -rounded : rounded);
    std::string grouped = rounded < 0 ? "-" : "";
    for (std::size_t i = 0; i < digits.size(); ++i) {
      if (i > 0 && (digits.size() - i) % 3 == 0) grouped.push_back(',');
      grouped.push_back(digits[i]);
    }
    return grouped;
  }
  return fmt::format("{:.{}f}", x, decimals);
}

std::string interval(const json& low, const json& high, int decimals) {
  if (!low.is_number() || !high.is_number()) return "";
  return fmt::format(" [{}, {}]", shown(low, decimals), shown(high, decimals));
}

/// Rows of cells as columns padded to their widest cell (the last column unpadded).
std::string table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    widths.resize(std::max(widths.size(), row.size()));
    for (std::size_t i = 0; i < row.size(); ++i)
      widths[i] = std::max(widths[i], row[i].size());
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line = "  ";
    for (std::size_t i = 0; i < row.size(); ++i)
      line += i + 1 < row.size() ? fmt::format("{:<{}}  ", row[i], widths[i]) : row[i];
    while (line.ends_with(' '))
      line.pop_back();
    out += line + "\n";
  }
  return out;
}

std::string label(std::string event) {
  std::replace(event.begin(), event.end(), '_', ' ');
  return event;
}

/// The comparison's first metric group (the acquisition step when there are evaluations): the
/// one the report opens with.
json headline(const json& comparison) {
  const json& groups = member(comparison, "groups");
  if (!groups.is_array() || groups.empty()) return json();
  const json& group = groups.front();
  json rows = json::array();
  const json& metrics = member(group, "metrics");
  if (metrics.is_array()) {
    for (const json& metric : metrics) {
      const json& variants = member(metric, "variants");
      if (!variants.is_object()) continue;
      const json& order = member(comparison, "variants");
      for (const json& name : order.is_array() ? order : json::array()) {
        if (!name.is_string() || !variants.contains(name.get<std::string>())) continue;
        const json& entry = variants[name.get<std::string>()];
        rows.push_back({{"metric", member(metric, "label")},
                        {"variant", name},
                        {"iqm", member(entry, "iqm")},
                        {"ci", member(entry, "ci")},
                        {"p_beats_baseline", member(entry, "p_beats_baseline")},
                        {"p_ci", member(entry, "p_ci")},
                        {"seeds", member(entry, "n")}});
      }
    }
  }
  return {{"baseline", member(comparison, "baseline")},
          {"group", member(group, "id")},
          {"title", member(group, "title")},
          {"unit", member(group, "unit")},
          {"better", member(group, "better")},
          {"rows", rows}};
}

} // namespace

json results_digest(const json& summary, const json& comparison, const std::string& figures) {
  json events = json::array();
  const json& variants = member(summary, "variants");
  std::size_t seeds = 0;
  if (variants.is_object()) {
    for (const auto& [variant, entry] : variants.items()) {
      const std::size_t runs =
          member(entry, "runs").is_number_unsigned() ? member(entry, "runs").get<std::size_t>() : 0;
      seeds = std::max(seeds, runs);
      const json& by_event = member(entry, "events");
      if (!by_event.is_object()) continue;
      for (const auto& [event, e] : by_event.items()) {
        const json& acquisition = member(e, "acquisition_step");
        const json& final = member(e, "final");
        // Without evaluations (a manifest that disables them) nothing could be acquired: a row
        // would read as every seed failing.
        if (const json& evaluations = member(final, "evaluations_per_seed");
            evaluations.is_number() && evaluations.get<double>() == 0)
          continue;
        const json& acquired = member(acquisition, "acquired");
        events.push_back(
            {{"variant", variant},
             {"event", event},
             {"seeds", runs},
             {"never",
              acquired.is_number_unsigned() ? json(runs - std::min(runs, acquired.get<std::size_t>())) : json()},
             {"median", member(acquisition, "median")},
             {"q1", member(acquisition, "q1")},
             {"q3", member(acquisition, "q3")},
             {"final_rate", member(final, "achievement_rate")},
             {"final_median_steps", member(final, "median_steps")}});
      }
    }
  }
  const json& failed = member(summary, "failed_runs");
  return {{"name", member(summary, "name")},
          {"steps", member(summary, "steps")},
          {"variants", variants.is_object() ? variants.size() : 0},
          {"seeds", seeds},
          {"acquisition", member(summary, "acquisition")},
          {"failed_runs", failed.is_array() ? failed.size() : 0},
          {"events", events},
          {"comparison", comparison.is_object() ? headline(comparison) : json()},
          {"figures", figures}};
}

json read_results_digest(const fs::path& dir) {
  const fs::path summary_file = dir / "summary.json";
  const json summary = read_json_file(summary_file);
  if (!summary.is_object())
    throw user_error("summary.unreadable",
                     fmt::format("{} is missing or damaged: is {} a run directory that imrl run finished? "
                                 "(an interrupted sweep writes it once `imrl run ... --resume` completes it)",
                                 summary_file.string(), dir.string()));
  const json comparison = read_json_file(dir / "comparison.json");
  std::error_code ec;
  const bool drawn = fs::is_directory(dir / "figures", ec);
  return results_digest(summary, comparison.is_object() ? comparison : json(),
                        drawn ? (dir / "figures").string() : std::string());
}

std::string format_digest(const json& digest) {
  std::string out;
  const json& acquisition = member(digest, "acquisition");
  out += fmt::format("{}: {} variant(s) x {} seed(s), {} steps each\n",
                     member(digest, "name").is_string() ? member(digest, "name").get<std::string>() : "?",
                     shown(member(digest, "variants")), shown(member(digest, "seeds")), shown(member(digest, "steps")));
  out += fmt::format("acquired at: the first evaluation from which the event is achieved in {} of {} evaluations "
                     "(median [q1, q3] over seeds; never: seeds that never acquired it); final: the last 20 "
                     "evaluations\n",
                     shown(member(acquisition, "needed")), shown(member(acquisition, "window")));
  std::vector<std::vector<std::string>> rows{{"variant", "event", "acquired at", "never", "final rate", "final steps"}};
  const json& events = member(digest, "events");
  for (const json& e : events.is_array() ? events : json::array()) {
    rows.push_back({member(e, "variant").get<std::string>(), label(member(e, "event").get<std::string>()),
                    shown(member(e, "median")) + interval(member(e, "q1"), member(e, "q3"), 0),
                    fmt::format("{}/{}", shown(member(e, "never")), shown(member(e, "seeds"))),
                    shown(member(e, "final_rate"), 2), shown(member(e, "final_median_steps"), 1)});
  }
  out += rows.size() > 1 ? table(rows) : "  no events: the runs recorded no evaluation\n";
  if (const json& failed = member(digest, "failed_runs"); failed.is_number() && failed.get<double>() > 0)
    out += fmt::format("{} run(s) failed: see runs.csv\n", shown(failed));

  const json& comparison = member(digest, "comparison");
  if (comparison.is_object()) {
    const bool ranked = member(comparison, "better").is_string();
    const std::string baseline =
        member(comparison, "baseline").is_string() ? member(comparison, "baseline").get<std::string>() : "the baseline";
    out += fmt::format("comparison.md, {}: IQM over seeds [95% CI]{}{}\n",
                       member(comparison, "title").is_string() ? member(comparison, "title").get<std::string>() : "",
                       ranked ? fmt::format(", P(beats {}) [95% CI]", baseline) : "",
                       ranked ? fmt::format("; {} is better", member(comparison, "better").get<std::string>()) : "");
    std::vector<std::vector<std::string>> compared{{"metric", "variant", "IQM [95% CI]"}};
    if (ranked) compared.front().emplace_back(fmt::format("P(beats {})", baseline));
    const bool whole = member(comparison, "group") == "acquisition-step";
    const int decimals = whole ? 0 : 2;
    for (const json& row : member(comparison, "rows")) {
      const json& ci = member(row, "ci");
      std::vector<std::string> cells{member(row, "metric").is_string() ? member(row, "metric").get<std::string>() : "?",
                                     member(row, "variant").get<std::string>(),
                                     shown(member(row, "iqm"), decimals) + (ci.is_array() && ci.size() == 2
                                                                                ? interval(ci[0], ci[1], decimals)
                                                                                : std::string())};
      if (ranked) {
        const json& p_ci = member(row, "p_ci");
        cells.push_back(member(row, "variant") == member(comparison, "baseline")
                            ? "baseline"
                            : shown(member(row, "p_beats_baseline"), 2) +
                                  (p_ci.is_array() && p_ci.size() == 2 ? interval(p_ci[0], p_ci[1], 2) : ""));
      }
      compared.push_back(std::move(cells));
    }
    out += table(compared);
  }
  if (const json& figures = member(digest, "figures"); figures.is_string() && !figures.get<std::string>().empty())
    out += fmt::format("figures: {}\n", figures.get<std::string>());
  return out;
}

} // namespace imrl::runtime
