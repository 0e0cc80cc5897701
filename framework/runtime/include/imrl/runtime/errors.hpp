#pragma once
/// Errors the host reports to users. Each has a stable id (as nlohmann-json's do) so tests and
/// docs/errors.md can name it, and a message that says what is wrong and what to do.

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace imrl::runtime {

/// `text` with each control character other than newline and tab written as \u00XX, as JSON
/// writes it: a message quotes what the user wrote (keys, ids, values), and a NUL in it would end
/// the message early wherever it is read as a C string (what(), a terminal).
[[nodiscard]] inline std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  constexpr char hex[] = "0123456789abcdef";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 && c != '\n' && c != '\t') {
      out += "\\u00";
      out += hex[byte >> 4];
      out += hex[byte & 0xf];
    } else {
      out += c;
    }
  }
  return out;
}

class user_error : public std::runtime_error {
public:
  user_error(std::string id, const std::string& message)
      : std::runtime_error("[imrl." + id + "] " + printable(message)), id_(std::move(id)) {}
  /// e.g. "manifest.unknown_key", "loader.abi_mismatch"
  [[nodiscard]] const std::string& id() const noexcept { return id_; }

private:
  std::string id_;
};

/// Several errors found in one pass (every problem of a manifest): id() and the first line of
/// what() are the first error's; errors() holds each, to be reported one per line.
class user_errors : public user_error {
public:
  /// `errors`: at least two; `summary`: the closing line, e.g. "3 errors in exp.json".
  user_errors(std::vector<user_error> errors, std::string summary)
      : user_error(errors.front().id(), joined(errors, summary)), errors_(std::move(errors)),
        summary_(std::move(summary)) {}
  [[nodiscard]] const std::vector<user_error>& errors() const noexcept { return errors_; }
  [[nodiscard]] const std::string& summary() const noexcept { return summary_; }

private:
  static std::string joined(const std::vector<user_error>& errors, const std::string& summary) {
    // user_error puts the first id in front; each other line carries its own.
    std::string text = std::string(errors.front().what()).substr(errors.front().id().size() + 8);
    for (std::size_t i = 1; i < errors.size(); ++i) text += std::string("\n") + errors[i].what();
    return text + "\n" + summary;
  }
  std::vector<user_error> errors_;
  std::string summary_;
};

} // namespace imrl::runtime
