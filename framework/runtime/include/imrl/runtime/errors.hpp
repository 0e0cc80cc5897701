#pragma once
/// Errors the host reports to users. Each has a stable id (as nlohmann-json's do) so tests and
/// docs/errors.md can name it, and a message that says what is wrong and what to do.

#include <stdexcept>
#include <string>
#include <string_view>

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

} // namespace imrl::runtime
