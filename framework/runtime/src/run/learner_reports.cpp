#include "learner_reports.hpp"

#include "csv_text.hpp"

#include <imrl/runtime/errors.hpp>
#include <imrl/runtime/results.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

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

// Every cell of every report is checked: `where` (a function giving the place's description) is
// called only for a problem.
template <class Where> std::optional<std::string> name_problem(std::string_view name, const Where& where) {
  if (!valid_name(name))
    return fmt::format("{} '{}' is not a name of letters, digits and '_'", where(), printable(name));
  if (name == "variant" || name == "seed" || name == "phase" || name == "step")
    return fmt::format("{} '{}' is a column the host writes itself", where(), name);
  return std::nullopt;
}

/// Whether `text` is UTF-8, as the result files are.
bool is_utf8(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto lead = static_cast<unsigned char>(text[i]);
    const std::size_t length = lead < 0x80 ? 1 : (lead >> 5) == 0x6 ? 2 : (lead >> 4) == 0xE ? 3 : (lead >> 3) == 0x1E ? 4 : 0;
    if (length == 0 || i + length > text.size()) return false;
    std::uint32_t code = length == 1 ? lead : lead & (0x7FU >> length);
    for (std::size_t k = 1; k < length; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      if ((next >> 6) != 0x2) return false;
      code = (code << 6) | (next & 0x3FU);
    }
    // Overlong forms, surrogates and what lies past Unicode are not UTF-8.
    constexpr std::uint32_t least[] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < least[length] || (code >= 0xD800 && code <= 0xDFFF) || code > 0x10FFFF) return false;
    i += length;
  }
  return true;
}

template <class Where> std::optional<std::string> cell_problem(const json& cell, const Where& where) {
  if (!is_scalar(cell))
    return fmt::format("{} holds {}; a cell is a number, a string, a boolean or null", where(), cell.type_name());
  if (cell.is_string() && !is_utf8(cell.get_ref<const std::string&>()))
    return fmt::format("{} holds text that is not UTF-8", where());
  return std::nullopt;
}

/// Appends the CSV text of `cell`, a scalar, to `out` (see report_table).
void append_cell(std::string& out, const json& cell) {
  switch (cell.type()) {
  case json::value_t::boolean:
    out.push_back(cell.get<bool>() ? '1' : '0');
    break;
  case json::value_t::number_integer:
    fmt::format_to(std::back_inserter(out), "{}", cell.get<std::int64_t>());
    break;
  case json::value_t::number_unsigned:
    fmt::format_to(std::back_inserter(out), "{}", cell.get<std::uint64_t>());
    break;
  case json::value_t::number_float:
    // As JSON has it: a number that is not finite is null.
    if (const double x = cell.get<double>(); std::isfinite(x)) fmt::format_to(std::back_inserter(out), "{}", x);
    break;
  case json::value_t::string:
    append_csv_field(out, cell.get_ref<const std::string&>());
    break;
  case json::value_t::null:
    break;
  default:
    throw std::logic_error("a report's cell is not a scalar: report_problem refuses such a report");
  }
}

/// The table named `name` whose rows are `rows`, JSON objects of scalars.
report_table digest_table(std::string name, const json& rows) {
  report_table table{std::move(name), {}, {}};
  for (const json& row : rows)
    for (const auto& [column, cell] : row.items())
      if (std::find(table.columns.begin(), table.columns.end(), column) == table.columns.end())
        table.columns.push_back(column);
  table.rows.reserve(rows.size());
  for (const json& row : rows) {
    std::string text;
    for (std::size_t i = 0; i < table.columns.size(); ++i) {
      if (i != 0) text.push_back(',');
      if (const auto cell = row.find(table.columns[i]); cell != row.end()) append_cell(text, *cell);
    }
    table.rows.push_back(std::move(text));
  }
  return table;
}

/// Splits `row`, report_table cells joined by ',', into its `count` cells; a quoted cell may
/// hold ','.
std::vector<std::string_view> split_cells(std::string_view row, std::size_t count) {
  std::vector<std::string_view> cells;
  cells.reserve(count);
  bool quoted = false;
  std::size_t begin = 0;
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (row[i] == '"') quoted = !quoted; // a doubled quote inside turns it off and on again
    if (row[i] == ',' && !quoted) {
      cells.push_back(row.substr(begin, i - begin));
      begin = i + 1;
    }
  }
  if (count != 0) cells.push_back(row.substr(begin));
  if (cells.size() != count) throw std::logic_error("a digested report's row does not have its table's cells");
  return cells;
}

/// One file's columns, in the order they first appear in any run's report, and its text.
struct table_text {
  std::vector<std::string> columns;
  std::map<std::string, std::size_t, std::less<>> index;
  std::string text;

  void add_columns(const std::vector<std::string>& names) {
    for (const std::string& name : names)
      if (index.try_emplace(name, columns.size()).second) columns.push_back(name);
  }

  /// The phase comes last, after the report's own columns, as in the other result files, where
  /// it was added after the columns that scripts already read by position.
  void add_header() {
    text = "variant,seed,step";
    for (const std::string& c : columns)
      text += "," + c;
    text += ",phase\n";
  }

  /// Appends the rows of `table`, each after `prefix` (variant,seed,step) and before `phase`.
  void add_rows(std::string_view prefix, const report_table& table, std::string_view phase) {
    // A report that gives the file's first columns, in order, as the runs of one learner do, has
    // rows that need only the cells of the columns it lacks.
    bool leading = true;
    for (std::size_t i = 0; i < table.columns.size() && leading; ++i)
      leading = index.find(table.columns[i])->second == i;
    std::vector<std::string_view> cells;
    for (const std::string& row : table.rows) {
      text += prefix;
      if (leading) {
        if (!table.columns.empty()) {
          text.push_back(',');
          text += row;
        }
        text.append(columns.size() - table.columns.size(), ',');
      } else {
        cells.assign(columns.size(), std::string_view());
        const std::vector<std::string_view> given = split_cells(row, table.columns.size());
        for (std::size_t i = 0; i < given.size(); ++i) cells[index.find(table.columns[i])->second] = given[i];
        for (const std::string_view cell : cells) {
          text.push_back(',');
          text += cell;
        }
      }
      text.push_back(',');
      text += phase;
      text.push_back('\n');
    }
  }
};

} // namespace

std::optional<std::string> report_problem(const json& report) {
  if (!report.is_object()) return fmt::format("a report must be a JSON object, not {}", report.type_name());
  // Named references rather than structured bindings: lambdas capture them (clang 14 cannot
  // capture a binding).
  for (const auto& member : report.items()) {
    const std::string& name = member.key();
    const json& value = member.value();
    if (auto problem = name_problem(name, [] { return std::string("member"); })) return problem;
    if (is_scalar(value)) {
      if (auto problem = cell_problem(value, [&name] { return fmt::format("member '{}'", name); })) return problem;
      continue;
    }
    if (!value.is_array()) return fmt::format("member '{}' is an object; a member is a scalar or a table", name);
    for (const json& row : value) {
      if (!row.is_object())
        return fmt::format("table '{}' holds {}; a table is an array of objects (rows)", name, row.type_name());
      for (const auto& entry : row.items()) {
        const std::string& column = entry.key();
        const json& cell = entry.value();
        if (auto problem = name_problem(column, [&name] { return fmt::format("table '{}': column", name); }))
          return problem;
        if (auto problem =
                cell_problem(cell, [&name, &column] { return fmt::format("table '{}': column '{}'", name, column); }))
          return problem;
      }
    }
  }
  return std::nullopt;
}

learner_report digest_report(std::int64_t step, const json& report) {
  learner_report digest{step, {}};
  report_table scalars{"", {}, {""}};
  for (const auto& [name, value] : report.items()) {
    if (value.is_array()) {
      digest.tables.push_back(digest_table(name, value));
      continue;
    }
    std::string& cells = scalars.rows.front();
    if (!scalars.columns.empty()) cells.push_back(',');
    append_cell(cells, value);
    scalars.columns.push_back(name);
  }
  if (!scalars.columns.empty()) digest.tables.insert(digest.tables.begin(), std::move(scalars));
  return digest;
}

bool is_learner_report_file(std::string_view name) {
  if (name == scalars_file) return true;
  if (!name.starts_with(table_prefix) || !name.ends_with(csv_extension)) return false;
  return valid_name(name.substr(table_prefix.size(), name.size() - table_prefix.size() - csv_extension.size()));
}

std::vector<std::string> write_learner_reports(const std::filesystem::path& dir, const manifest& m,
                                               const std::vector<run_result>& results) {
  // Every file's columns first, so that each row is written once, whole.
  std::map<std::string, table_text> files; // by table name: "" is learner.csv
  for (const run_result& r : results)
    if (r.ok)
      for (const learner_report& report : r.reports)
        for (const report_table& table : report.tables) files[table.name].add_columns(table.columns);
  for (auto& [name, file] : files) file.add_header();

  const std::vector<phase_index> phases = phase_indices(m);
  std::string prefix;
  for (const run_result& r : results) {
    if (!r.ok) continue;
    for (const learner_report& report : r.reports) {
      prefix.clear();
      append_csv_field(prefix, m.variants[r.variant_index].variant);
      fmt::format_to(std::back_inserter(prefix), ",{},{}", r.seed, report.step);
      const std::string& phase = phases[r.variant_index].ending_at(report.step);
      for (const report_table& table : report.tables) files[table.name].add_rows(prefix, table, phase);
    }
  }
  std::vector<std::string> written;
  for (const auto& [name, file] : files) {
    written.push_back(name.empty() ? std::string(scalars_file)
                                   : fmt::format("{}{}{}", table_prefix, name, csv_extension));
    write_file_atomically(dir / written.back(), file.text);
  }
  return written;
}

} // namespace imrl::runtime
