#pragma once
// RFC 4180 quoting for the text fields of every result file: free text (a failed run's reason),
// variant names (a sweep's points hold commas: "gamma=0.9,tau=1.0") and the text cells of the
// learner's reports (results.cpp, learner_reports.cpp).

#include <string>
#include <string_view>

namespace imrl::runtime {

/// Appends `s` to `out`, quoted where it holds a comma, a quote or a line break.
inline void append_csv_field(std::string& out, std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) {
    out += s;
    return;
  }
  out.push_back('"');
  for (const char c : s) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

/// `s` as a CSV field (see append_csv_field).
inline std::string csv_field(std::string_view s) {
  std::string out;
  append_csv_field(out, s);
  return out;
}

} // namespace imrl::runtime
