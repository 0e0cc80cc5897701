#include "json_text.hpp"

#include <imrl/runtime/manifest.hpp>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <optional>

namespace imrl::runtime {

std::vector<std::string> pointer_tokens(const nlohmann::json::json_pointer& pointer) {
  std::vector<std::string> tokens;
  for (auto rest = pointer; !rest.empty(); rest = rest.parent_pointer())
    tokens.push_back(rest.back());
  std::reverse(tokens.begin(), tokens.end());
  return tokens;
}

text_position position_of_byte(std::string_view text, std::size_t byte) {
  const std::size_t offset = std::min(byte == 0 ? 0 : byte - 1, text.size());
  const auto before = text.substr(0, offset);
  const auto line_start = before.rfind('\n');
  const std::size_t column_start = line_start == std::string_view::npos ? 0 : line_start + 1;
  return {static_cast<int>(std::count(before.begin(), before.end(), '\n')) + 1,
          static_cast<int>(offset - column_start) + 1};
}

std::optional<std::size_t> nesting_beyond(std::string_view text, std::size_t limit) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return i;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

long long array_index_of(std::string_view token) {
  // 18 digits always fit a long long; longer indices cannot name an element anyway.
  if (token.empty() || token.size() > 18 || (token.size() > 1 && token[0] == '0')) return -1;
  long long index = 0;
  for (const char c : token) {
    if (c < '0' || c > '9') return -1;
    index = index * 10 + (c - '0');
  }
  return index;
}

namespace {

/// Walks JSON text that nlohmann-json has accepted. Every step checks the bounds, so text that is
/// not valid JSON ends the walk ("not found") instead of reading past the end.
class json_scanner {
public:
  explicit json_scanner(std::string_view text) : text_(text) {
    if (text_.starts_with("\xEF\xBB\xBF")) pos_ = 3; // nlohmann-json skips a UTF-8 byte order mark
  }

  [[nodiscard]] std::size_t position() const noexcept { return pos_; }

  void skip_whitespace() noexcept {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }

  /// The next character, or '\0' at the end.
  [[nodiscard]] char peek() const noexcept { return pos_ < text_.size() ? text_[pos_] : '\0'; }

  /// Consumes `c` when it is next.
  bool accept(char c) noexcept {
    if (peek() != c) return false;
    ++pos_;
    return true;
  }

  /// Skips a string literal starting here and returns its text between the quotes (escapes kept).
  std::optional<std::string_view> skip_string() noexcept {
    if (!accept('"')) return std::nullopt;
    const std::size_t start = pos_;
    while (pos_ < text_.size()) {
      if (text_[pos_] == '\\') {
        pos_ += 2;
      } else if (text_[pos_] == '"') {
        return text_.substr(start, pos_++ - start);
      } else {
        ++pos_;
      }
    }
    return std::nullopt;
  }

  /// Skips one value of any type starting here.
  bool skip_value() noexcept {
    const char first = peek();
    if (first == '"') return skip_string().has_value();
    if (first == '{' || first == '[') {
      // Brackets nest properly in valid JSON, so counting them (outside strings) is enough.
      int depth = 0;
      while (pos_ < text_.size()) {
        const char c = text_[pos_];
        if (c == '"') {
          if (!skip_string()) return false;
          continue;
        }
        ++pos_;
        if (c == '{' || c == '[') ++depth;
        if ((c == '}' || c == ']') && --depth == 0) return true;
      }
      return false;
    }
    const std::size_t start = pos_;
    while (pos_ < text_.size() && std::string_view(",}] \t\r\n").find(text_[pos_]) == std::string_view::npos)
      ++pos_;
    return pos_ > start;
  }

  /// Moves to the value of `key` in the object starting here; false when it has no such key.
  /// With duplicate keys the last one counts, as it does for nlohmann-json.
  bool enter_member(std::string_view key) {
    if (!accept('{')) return false;
    std::optional<std::size_t> found;
    skip_whitespace();
    if (accept('}')) return false;
    while (true) {
      skip_whitespace();
      const auto raw_key = skip_string();
      skip_whitespace();
      if (!raw_key || !accept(':')) return false;
      skip_whitespace();
      if (decoded(*raw_key) == key) found = pos_;
      if (!skip_value()) return false;
      skip_whitespace();
      if (accept(',')) continue;
      if (accept('}')) break;
      return false;
    }
    if (found) pos_ = *found;
    return found.has_value();
  }

  /// Moves to element `index` of the array starting here; false when it is shorter.
  bool enter_element(long long index) {
    if (!accept('[')) return false;
    skip_whitespace();
    if (peek() == ']') return false;
    for (long long i = 0; i < index; ++i) {
      if (!skip_value()) return false;
      skip_whitespace();
      if (!accept(',')) return false;
      skip_whitespace();
    }
    return true;
  }

  /// Walks the value starting here, and every value inside it, `at` being its pointer: the first
  /// text_problem in it, or nullopt. Depth is bounded by the nesting check parsing makes first.
  std::optional<text_problem> problem_in_value(const nlohmann::json::json_pointer& at) {
    if (accept('{')) {
      std::map<std::string, std::size_t> key_offsets;
      skip_whitespace();
      if (accept('}')) return std::nullopt;
      while (true) {
        skip_whitespace();
        const std::size_t key_offset = pos_;
        const auto raw_key = skip_string();
        skip_whitespace();
        if (!raw_key || !accept(':')) return std::nullopt;
        const std::string key = decoded(*raw_key);
        if (const auto [earlier, first] = key_offsets.emplace(key, key_offset); !first)
          return text_problem{.what = text_problem::kind::duplicate_key,
                              .pointer = at / key,
                              .line = line_at(key_offset),
                              .first_line = line_at(earlier->second),
                              .number = {}};
        skip_whitespace();
        if (auto found = problem_in_value(at / key)) return found;
        skip_whitespace();
        if (accept(',')) continue;
        accept('}');
        return std::nullopt;
      }
    }
    if (accept('[')) {
      skip_whitespace();
      if (accept(']')) return std::nullopt;
      for (std::size_t i = 0;; ++i) {
        skip_whitespace();
        if (auto found = problem_in_value(at / i)) return found;
        skip_whitespace();
        if (accept(',')) continue;
        accept(']');
        return std::nullopt;
      }
    }
    const std::size_t start = pos_;
    const char first = peek();
    if (!skip_value()) return std::nullopt;
    const std::string_view scalar = text_.substr(start, pos_ - start);
    if (first == '-' || (first >= '0' && first <= '9')) {
      if (underflows(scalar))
        return text_problem{.what = text_problem::kind::underflow,
                            .pointer = at,
                            .line = line_at(start),
                            .first_line = 0,
                            .number = std::string(scalar)};
    }
    return std::nullopt;
  }

private:
  /// Whether the JSON number `written` has a nonzero digit before its exponent yet reads as 0.
  static bool underflows(std::string_view written) {
    const std::string_view digits = written.substr(0, written.find_first_of("eE"));
    if (digits.find_first_of("123456789") == std::string_view::npos) return false;
    const std::string copy(written);
    return std::strtod(copy.c_str(), nullptr) == 0.0;
  }

  [[nodiscard]] int line_at(std::size_t offset) const {
    const auto before = text_.substr(0, offset);
    return static_cast<int>(std::count(before.begin(), before.end(), '\n')) + 1;
  }

  /// A key as the parser reads it: its escapes decoded.
  static std::string decoded(std::string_view raw) {
    if (raw.find('\\') == std::string_view::npos) return std::string(raw);
    std::string literal(1, '"');
    literal.append(raw).push_back('"');
    const auto parsed = nlohmann::json::parse(literal, nullptr, false);
    return parsed.is_string() ? parsed.get<std::string>() : std::string(raw);
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

} // namespace

int line_of(std::string_view text, const nlohmann::json::json_pointer& pointer) {
  json_scanner scanner(text);
  scanner.skip_whitespace();
  for (const auto& token : pointer_tokens(pointer)) {
    if (scanner.peek() == '{') {
      if (!scanner.enter_member(token)) return 0;
    } else if (scanner.peek() == '[') {
      const long long index = array_index_of(token);
      if (index < 0 || !scanner.enter_element(index)) return 0;
    } else {
      return 0;
    }
  }
  if (scanner.position() >= text.size()) return 0;
  const auto before = text.substr(0, scanner.position());
  return static_cast<int>(std::count(before.begin(), before.end(), '\n')) + 1;
}

std::optional<text_problem> first_text_problem(std::string_view text) {
  json_scanner scanner(text);
  scanner.skip_whitespace();
  return scanner.problem_in_value(nlohmann::json::json_pointer());
}

} // namespace imrl::runtime
