#pragma once
/// Small helpers over JSON text and JSON pointers, used to say where in a file a value is.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imrl::runtime {

/// The unescaped reference tokens of `pointer`, outermost first ("/a~1b/0" gives "a/b", "0").
[[nodiscard]] std::vector<std::string> pointer_tokens(const nlohmann::json::json_pointer& pointer);

/// A 1-based line and column in a text.
struct text_position {
  int line = 1;
  int column = 1;
};

/// Where the `byte`-th character of `text` is (1-based, as nlohmann-json counts the characters it
/// has read; a count past the end means the end of the text). Lines end at '\n'.
[[nodiscard]] text_position position_of_byte(std::string_view text, std::size_t byte);

/// The 0-based offset of the first '[' or '{' outside strings that opens a value nested more than
/// `limit` deep in `text` (which need not be valid JSON); nullopt when there is none. The JSON
/// library copies, compares, merges and prints values recursively, so what it is handed must be
/// bounded in depth.
[[nodiscard]] std::optional<std::size_t> nesting_beyond(std::string_view text, std::size_t limit);

/// The array index a pointer token names: "0" or digits without a leading zero; -1 otherwise.
[[nodiscard]] long long array_index_of(std::string_view token);

/// Something in JSON text that nlohmann-json accepts without a word but that a manifest must not
/// say: a key an object holds twice (the parser keeps the last), or a number too small for a
/// double that is not zero (the parser reads it as 0).
struct text_problem {
  enum class kind { duplicate_key, underflow };
  kind what;
  nlohmann::json::json_pointer pointer; ///< the duplicate key's member, or the number
  int line = 0;                         ///< of the second key, or of the number
  int first_line = 0;                   ///< of the first key (duplicate_key only)
  std::string number;                   ///< as written (underflow only)
};

/// The first such problem in `text`, which nlohmann-json has parsed, in text order; nullopt when
/// there is none.
[[nodiscard]] std::optional<text_problem> first_text_problem(std::string_view text);

} // namespace imrl::runtime
