#pragma once
/// Errors the host reports to users. Each has a stable id (as nlohmann-json's do) so tests and
/// docs/errors.md can name it, and a message that says what is wrong and what to do.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace imrl::runtime {

/// The length in bytes of the UTF-8 character at `text[i]` when it is a C1 control (U+0080 to
/// U+009F) or a bidirectional formatting character (U+202A to U+202E, U+2066 to U+2069), else 0.
/// Neither is visible, and the second can make a name or a message display as another.
[[nodiscard]] inline std::size_t unicode_control_at(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return i + k < text.size() ? static_cast<unsigned char>(text[i + k]) : 0U; };
  if (byte(0) == 0xC2 && byte(1) >= 0x80 && byte(1) <= 0x9F) return 2;
  if (byte(0) == 0xE2 && byte(1) == 0x80 && byte(2) >= 0xAA && byte(2) <= 0xAE) return 3;
  if (byte(0) == 0xE2 && byte(1) == 0x81 && byte(2) >= 0xA6 && byte(2) <= 0xA9) return 3;
  return 0;
}

/// `text` with each control character other than newline and tab, DEL, and each character that
/// unicode_control_at finds written as \uXXXX, as JSON writes it: a message quotes what the user
/// wrote (keys, ids, values), and a NUL in it would end the message early wherever it is read as
/// a C string (what(), a terminal), and the others are invisible or reorder what is shown.
[[nodiscard]] inline std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  constexpr char hex[] = "0123456789abcdef";
  const auto escape = [&](unsigned code) {
    out += "\\u";
    for (int shift = 12; shift >= 0; shift -= 4) out += hex[(code >> shift) & 0xf];
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (const std::size_t length = unicode_control_at(text, i); length == 2) {
      escape(((byte & 0x1fU) << 6) | (static_cast<unsigned char>(text[i + 1]) & 0x3fU));
      i += 1;
    } else if (length == 3) {
      escape(((byte & 0x0fU) << 12) | ((static_cast<unsigned char>(text[i + 1]) & 0x3fU) << 6) |
             (static_cast<unsigned char>(text[i + 2]) & 0x3fU));
      i += 2;
    } else if ((byte < 0x20 && text[i] != '\n' && text[i] != '\t') || byte == 0x7f) {
      escape(byte);
    } else {
      out += text[i];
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
