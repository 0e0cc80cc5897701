#include "learner_reports.hpp"

#include <imrl/runtime/errors.hpp>
#include <imrl/runtime/results.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <deque>
#include <future>
#include <map>
#include <thread>

namespace imrl::runtime {
namespace {

using json = nlohmann::json;

constexpr std::string_view scalars_file = "learner.csv";
constexpr std::string_view table_prefix = "learner_";
constexpr std::string_view csv_extension = ".csv";

bool is_scalar(const json& value) { return !value.is_object() && !value.is_array(); }

bool valid_name(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::optional<std::string> name_problem(std::string_view name, std::string_view where) {
  if (!valid_name(name)) return fmt::format("{} '{}' is not a name of letters, digits and '_'", where, printable(name));
  if (name == "variant" || name == "seed" || name == "phase" || name == "step")
    return fmt::format("{} '{}' is a column the host writes itself", where, name);
  return std::nullopt;
}

/// RFC 4180 quoting where a text needs it.
std::string csv_text(std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
  return out;
}

void append_cell(std::string& out, const json& value) {
  switch (value.type()) {
  case json::value_t::string:
    out += csv_text(value.get_ref<const std::string&>());
    break;
  case json::value_t::boolean:
    out += value.get<bool>() ? '1' : '0';
    break;
  case json::value_t::number_integer:
    fmt::format_to(std::back_inserter(out), "{}", value.get<std::int64_t>());
    break;
  case json::value_t::number_unsigned:
    fmt::format_to(std::back_inserter(out), "{}", value.get<std::uint64_t>());
    break;
  case json::value_t::number_float:
    fmt::format_to(std::back_inserter(out), "{}", value.get<double>());
    break;
  default:
    break; // null: an empty cell
  }
}

/// One file's rows so far and the columns they use, in the order the columns first appeared.
struct table_text {
  std::vector<std::string> columns;
  std::map<std::string, std::size_t, std::less<>> index;
  struct row_text {
    std::string prefix;              // variant,seed,step
    std::vector<const json*> cells;  // one per column, null for none
    const std::string* phase;
  };
  std::vector<row_text> rows;

  void add(std::string prefix, const json& row, const std::string& phase) {
    std::vector<const json*> cells(columns.size(), nullptr);
    for (const auto& [key, value] : row.items()) {
      auto [at, fresh] = index.try_emplace(key, columns.size());
      if (fresh) {
        columns.push_back(key);
        cells.push_back(nullptr);
      }
      cells[at->second] = &value;
    }
    rows.push_back({std::move(prefix), std::move(cells), &phase});
  }

  /// The phase comes last, after the report's own columns, as in the other result files, where
  /// it was added after the columns that scripts already read by position.
  [[nodiscard]] std::string text() const {
    std::string out = "variant,seed,step";
    for (const std::string& c : columns)
      out += "," + c;
    out += ",phase\n";
    for (const row_text& row : rows) {
      out += row.prefix;
      for (std::size_t i = 0; i < columns.size(); ++i) {
        out += ',';
        if (i < row.cells.size() && row.cells[i] != nullptr) append_cell(out, *row.cells[i]);
      }
      out += ',';
      out += *row.phase;
      out += '\n';
    }
    return out;
  }
};

} // namespace

std::optional<std::string> report_problem(const json& report) {
  if (!report.is_object()) return fmt::format("a report must be a JSON object, not {}", report.type_name());
  for (const auto& [name, value] : report.items()) {
    if (auto problem = name_problem(name, "member")) return problem;
    if (is_scalar(value)) continue;
    if (!value.is_array()) return fmt::format("member '{}' is an object; a member is a scalar or a table", name);
    for (const json& row : value) {
      if (!row.is_object())
        return fmt::format("table '{}' holds {}; a table is an array of objects (rows)", name, row.type_name());
      for (const auto& [column, cell] : row.items()) {
        if (auto problem = name_problem(column, fmt::format("table '{}': column", name))) return problem;
        if (!is_scalar(cell))
          return fmt::format("table '{}': column '{}' holds {}; a cell is a number, a string, a boolean or null", name,
                             column, cell.type_name());
      }
    }
  }
  return std::nullopt;
}

bool is_learner_report_file(std::string_view name) {
  if (name == scalars_file) return true;
  if (!name.starts_with(table_prefix) || !name.ends_with(csv_extension)) return false;
  return valid_name(name.substr(table_prefix.size(), name.size() - table_prefix.size() - csv_extension.size()));
}

void write_learner_reports(const std::filesystem::path& dir, const manifest& m,
                           const std::vector<run_result>& results) {
  // Parsing the reports is most of this function's time, and each run's parse on its own: the runs
  // are parsed on every core, then their rows gathered in order. The parsed reports, and the rows of
  // their scalars, stay in place while the tables point into them.
  std::vector<std::vector<json>> parsed_reports(results.size());
  std::atomic<std::size_t> next_run{0};
  const auto parse_runs = [&] {
    for (std::size_t i = next_run++; i < results.size(); i = next_run++) {
      if (!results[i].ok) continue;
      for (const learner_report& report : results[i].reports) parsed_reports[i].push_back(json::parse(report.json));
    }
  };
  std::vector<std::future<void>> helpers;
  for (unsigned k = 1; k < std::thread::hardware_concurrency(); ++k)
    helpers.push_back(std::async(std::launch::async, parse_runs));
  parse_runs();
  for (std::future<void>& helper : helpers) helper.get();

  std::deque<json> scalar_rows;
  std::optional<table_text> scalars;
  std::map<std::string, table_text> tables;
  const std::vector<phase_index> phases = phase_indices(m);
  for (std::size_t run = 0; run < results.size(); ++run) {
    const run_result& r = results[run];
    if (!r.ok) continue;
    for (std::size_t k = 0; k < r.reports.size(); ++k) {
      const learner_report& report = r.reports[k];
      const json& parsed = parsed_reports[run][k];
      const std::string prefix = fmt::format("{},{},{}", m.variants[r.variant_index].variant, r.seed, report.step);
      const std::string& phase = phases[r.variant_index].ending_at(report.step);
      json row = json::object();
      for (const auto& [name, value] : parsed.items()) {
        if (is_scalar(value)) {
          row[name] = value;
          continue;
        }
        table_text& table = tables[name];
        for (const json& entry : value)
          table.add(prefix, entry, phase);
      }
      if (!row.empty()) {
        if (!scalars) scalars.emplace();
        scalars->add(prefix, scalar_rows.emplace_back(std::move(row)), phase);
      }
    }
  }
  if (scalars) write_file_atomically(dir / scalars_file, scalars->text());
  for (const auto& [name, table] : tables)
    write_file_atomically(dir / fmt::format("{}{}{}", table_prefix, name, csv_extension), table.text());
}

} // namespace imrl::runtime
