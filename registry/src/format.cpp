#include <imrl/registry/registry.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

namespace imrl::registry {

namespace {

std::string text(const char* s) { return s != nullptr ? s : ""; }

std::vector<std::string> strings_of(std::span<const char* const> list) {
  std::vector<std::string> out;
  for (const char* s : list) out.push_back(text(s));
  return out;
}

std::string list_or_nothing(std::span<const char* const> list) {
  return list.empty() ? std::string("nothing") : fmt::format("{}", fmt::join(strings_of(list), ", "));
}

/// The observation parts in `parts`, by name: "state_ids", "dense_features", "sparse_features".
std::vector<std::string> parts_of(std::uint32_t parts) {
  std::vector<std::string> names;
  if ((parts & observation_parts::state_ids) != 0) names.emplace_back("state_ids");
  if ((parts & observation_parts::dense_features) != 0) names.emplace_back("dense_features");
  if ((parts & observation_parts::sparse_features) != 0) names.emplace_back("sparse_features");
  return names;
}

/// Environments and representations say what they yield; learners, signals and representations
/// what they read.
bool yields_matter(plugin_kind kind) { return kind == plugin_kind::environment || kind == plugin_kind::representation; }
bool reads_matter(plugin_kind kind) { return kind != plugin_kind::environment; }

std::string parts_line(std::uint32_t parts) {
  const std::vector<std::string> names = parts_of(parts);
  return names.empty() ? std::string("nothing") : fmt::format("{}", fmt::join(names, ", "));
}

std::string range_of(const param_spec& p) {
  if (p.type == param_type::string) return text(p.choices);
  if (p.type != param_type::real && p.type != param_type::integer) return "";
  const bool low = std::isfinite(p.min);
  const bool high = std::isfinite(p.max);
  if (low && high) return fmt::format("[{}, {}]", p.min, p.max);
  if (low) return fmt::format(">= {}", p.min);
  if (high) return fmt::format("<= {}", p.max);
  return "";
}

// Characters as a terminal shows them: UTF-8 continuation bytes take no column.
std::size_t display_width(std::string_view text) {
  return static_cast<std::size_t>(std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0U) != 0x80U;
  }));
}

/// Rows of cells as lines, each column padded to its widest cell and two spaces apart; no trailing
/// spaces.
std::string aligned(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    widths.resize(std::max(widths.size(), row.size()), 0);
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], display_width(row[c]));
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += row[c];
      if (c + 1 < row.size()) line.append(widths[c] - display_width(row[c]) + 2, ' ');
    }
    line.erase(line.find_last_not_of(' ') + 1);
    out += line;
    out += '\n';
  }
  return out;
}

} // namespace

nlohmann::json to_json(const std::vector<entry>& entries) {
  auto out = nlohmann::json::array();
  for (const entry& e : entries) {
    nlohmann::json item;
    if (e.status == entry_status::ok) {
      const plugin_descriptor& d = e.plugin->descriptor();
      item["id"] = e.id;
      item["kind"] = to_string(d.kind);
      item["version"] = text(d.version);
      item["summary"] = text(d.summary);
      item["path"] = e.path.string();
      item["status"] = to_string(e.status);
      item["provides"] = strings_of(d.provides);
      item["needs"] = strings_of(d.needs);
      if (reads_matter(d.kind)) item["reads"] = parts_of(d.reads);
      if (yields_matter(d.kind)) item["yields"] = parts_of(d.yields);
    } else {
      item["id"] = e.id.empty() ? nlohmann::json(nullptr) : nlohmann::json(e.id);
      item["path"] = e.path.string();
      item["status"] = to_string(e.status);
      item["error"] = e.error;
    }
    out.push_back(std::move(item));
  }
  return out;
}

std::string format_table(const std::vector<entry>& entries) {
  std::vector<std::vector<std::string>> rows{{"ID", "KIND", "VERSION", "SUMMARY", "PATH"}};
  std::string broken;
  for (const entry& e : entries) {
    if (e.status == entry_status::ok) {
      const plugin_descriptor& d = e.plugin->descriptor();
      rows.push_back({e.id, std::string(to_string(d.kind)), text(d.version), text(d.summary), e.path.string()});
    } else {
      broken += fmt::format("  {}: {}\n", e.path.string(), e.error);
    }
  }
  std::string out = aligned(rows);
  if (!broken.empty()) out += "\nbroken:\n" + broken;
  return out;
}

std::string format_parameters(const plugin_descriptor& d) {
  std::string out = fmt::format("{}  {}  {}  {}\nprovides: {}\nneeds: {}\n", text(d.id), to_string(d.kind),
                                text(d.version), text(d.summary), list_or_nothing(d.provides), list_or_nothing(d.needs));
  if (reads_matter(d.kind)) out += fmt::format("reads: {}\n", parts_line(d.reads));
  if (yields_matter(d.kind)) out += fmt::format("yields: {}\n", parts_line(d.yields));
  out += '\n';
  if (d.params.empty()) return out + "no parameters\n";
  std::vector<std::vector<std::string>> rows{{"NAME", "TYPE", "DEFAULT", "RANGE", "UNIT", "DESCRIPTION"}};
  // A long list of choices would push every description off the screen: it follows the table.
  constexpr std::size_t widest_range = 40;
  std::string long_choices;
  for (const param_spec& p : d.params) {
    std::string range = range_of(p);
    if (p.type == param_type::string && range.size() > widest_range) {
      std::string listed = "  ";
      for (std::string_view rest = range; !rest.empty();) {
        const std::size_t bar = rest.find('|');
        const std::string_view choice = rest.substr(0, bar);
        const std::size_t line_start = listed.rfind('\n') == std::string::npos ? 0 : listed.rfind('\n') + 1;
        if (listed.size() > 2) listed += listed.size() - line_start + choice.size() + 2 > 100 ? ",\n  " : ", ";
        listed += choice;
        rest = bar == std::string_view::npos ? std::string_view() : rest.substr(bar + 1);
      }
      const auto count = static_cast<std::size_t>(std::count(range.begin(), range.end(), '|')) + 1;
      long_choices += fmt::format("\n{} is one of:\n{}\n", text(p.name), listed);
      range = fmt::format("one of {}, below", count);
    }
    rows.push_back({text(p.name), std::string(to_string(p.type)), text(p.default_json), std::move(range), text(p.unit),
                    text(p.description)});
  }
  return out + aligned(rows) + long_choices;
}

} // namespace imrl::registry
