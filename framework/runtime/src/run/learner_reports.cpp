#include "learner_reports.hpp"

#include <imrl/runtime/errors.hpp>
#include <imrl/runtime/results.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <deque>
#include <future>
#include <map>
#include <set>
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

/// A row of a report, as CSV text: (name, the cell's text) in the order of the names, as a parsed
/// report's members (JSON objects, which sort their keys) are iterated. The names point into the
/// reader's set of names: a report's rows repeat a few names many times.
using cell_row = std::vector<std::pair<const std::string*, std::string>>;

/// Sorts `row` by name and, where a name repeats, keeps its last value, as a parsed object would.
void as_object(cell_row& row) {
  std::stable_sort(row.begin(), row.end(), [](const auto& x, const auto& y) { return *x.first < *y.first; });
  cell_row kept;
  kept.reserve(row.size());
  for (std::size_t i = 0; i < row.size(); ++i)
    if (i + 1 == row.size() || *row[i + 1].first != *row[i].first) kept.push_back(std::move(row[i]));
  row = std::move(kept);
}

/// One report (report_problem found nothing wrong with it): its scalars and each table's rows,
/// every cell already its CSV text.
struct report_cells {
  cell_row scalars;
  std::map<std::string, std::vector<cell_row>> tables;
};

/// Reads a report with the JSON library's event (SAX) interface into report_cells: most of the
/// time of writing the reports' files was building and freeing the parsed documents, which this
/// does not.
class report_reader final : public nlohmann::json_sax<json> {
public:
  report_reader(report_cells& out, std::set<std::string, std::less<>>& names) : out_(out), names_(names) {}

  bool null() override { return cell({}); }
  bool boolean(bool value) override { return cell(value ? "1" : "0"); }
  bool number_integer(number_integer_t value) override { return cell(fmt::format("{}", value)); }
  bool number_unsigned(number_unsigned_t value) override { return cell(fmt::format("{}", value)); }
  bool number_float(number_float_t value, const string_t&) override { return cell(fmt::format("{}", value)); }
  bool string(string_t& value) override { return cell(csv_text(value)); }
  bool binary(binary_t&) override { return unexpected(); }
  bool key(string_t& name) override {
    (depth_ == 1 ? member_ : column_) = &*names_.insert(name).first;
    return true;
  }
  bool start_object(std::size_t) override {
    if (depth_ != 0 && depth_ != 2) return unexpected();
    if (depth_ == 2) row_.clear();
    ++depth_;
    return true;
  }
  bool end_object() override {
    if (--depth_ == 2) {
      as_object(row_);
      out_.tables[*member_].push_back(std::move(row_));
      row_.clear();
    } else if (depth_ == 0) {
      as_object(out_.scalars);
    }
    return true;
  }
  bool start_array(std::size_t) override {
    if (depth_ != 1) return unexpected();
    out_.tables[*member_]; // a table without rows still has its file
    ++depth_;
    return true;
  }
  bool end_array() override {
    --depth_;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& error) override {
    throw user_error("learner.report", fmt::format("a learner's report is not JSON: {}", error.what()));
  }

private:
  bool cell(std::string text) {
    if (depth_ == 1) {
      out_.scalars.emplace_back(member_, std::move(text));
    } else if (depth_ == 3) {
      row_.emplace_back(column_, std::move(text));
    } else {
      return unexpected();
    }
    return true;
  }
  // report_problem checks every report as the learner gives it; this is not reached.
  static bool unexpected() { throw std::logic_error("a learner's report has a shape report_problem refuses"); }

  report_cells& out_;
  std::set<std::string, std::less<>>& names_;
  int depth_ = 0;
  const std::string* member_ = nullptr;
  const std::string* column_ = nullptr;
  cell_row row_;
};

/// One file's rows so far and the columns they use, in the order the columns first appeared.
struct table_text {
  std::vector<std::string> columns;
  std::map<std::string, std::size_t, std::less<>> index;
  struct row_text {
    std::string prefix;                    // variant,seed,step
    std::vector<const std::string*> cells; // one per column, null for none
    const std::string* phase;
  };
  std::vector<row_text> rows;

  void add(std::string prefix, const cell_row& row, const std::string& phase) {
    std::vector<const std::string*> cells(columns.size(), nullptr);
    for (const auto& [name, text] : row) {
      auto [at, fresh] = index.try_emplace(*name, columns.size());
      if (fresh) {
        columns.push_back(*name);
        cells.push_back(nullptr);
      }
      cells[at->second] = &text;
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
        if (i < row.cells.size() && row.cells[i] != nullptr) out += *row.cells[i];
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
  // Reading the reports is most of this function's time, and each run's on its own: the runs are
  // read on every core, then their rows gathered in order. The cells stay in place while the
  // tables point into them.
  std::vector<std::vector<report_cells>> read_reports(results.size());
  std::deque<std::set<std::string, std::less<>>> names; // one per reading thread
  std::atomic<std::size_t> next_run{0};
  const auto read_runs = [&](std::set<std::string, std::less<>>& thread_names) {
    for (std::size_t i = next_run++; i < results.size(); i = next_run++) {
      if (!results[i].ok) continue;
      read_reports[i].resize(results[i].reports.size());
      for (std::size_t k = 0; k < results[i].reports.size(); ++k) {
        report_reader reader(read_reports[i][k], thread_names);
        json::sax_parse(results[i].reports[k].json, &reader);
      }
    }
  };
  names.emplace_back();
  std::vector<std::future<void>> helpers;
  for (unsigned k = 1; k < std::thread::hardware_concurrency(); ++k)
    helpers.push_back(std::async(std::launch::async, read_runs, std::ref(names.emplace_back())));
  read_runs(names.front());
  for (std::future<void>& helper : helpers) helper.get();

  std::optional<table_text> scalars;
  std::map<std::string, table_text> tables;
  const std::vector<phase_index> phases = phase_indices(m);
  for (std::size_t run = 0; run < results.size(); ++run) {
    const run_result& r = results[run];
    if (!r.ok) continue;
    for (std::size_t k = 0; k < r.reports.size(); ++k) {
      const report_cells& report = read_reports[run][k];
      const std::int64_t step = r.reports[k].step;
      const std::string prefix = fmt::format("{},{},{}", m.variants[r.variant_index].variant, r.seed, step);
      const std::string& phase = phases[r.variant_index].ending_at(step);
      for (const auto& [name, rows] : report.tables) {
        table_text& table = tables[name];
        for (const cell_row& row : rows) table.add(prefix, row, phase);
      }
      if (!report.scalars.empty()) {
        if (!scalars) scalars.emplace();
        scalars->add(prefix, report.scalars, phase);
      }
    }
  }
  if (scalars) write_file_atomically(dir / scalars_file, scalars->text());
  for (const auto& [name, table] : tables)
    write_file_atomically(dir / fmt::format("{}{}{}", table_prefix, name, csv_extension), table.text());
}

} // namespace imrl::runtime
