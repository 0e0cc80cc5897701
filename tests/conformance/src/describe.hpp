#pragma once
// Words for the suite's messages: exception types by their C++ names, lists of names.

#include <imrl/types.hpp>

#include <exception>
#include <span>
#include <string>
#include <vector>

namespace imrl::conformance::detail {

/// A symbol's name as C++ spells it (a name that is not mangled comes back as it is).
[[nodiscard]] std::string demangle(const char* symbol);

/// The dynamic type of `e` as C++ spells it, e.g. "std::invalid_argument".
[[nodiscard]] std::string type_name(const std::exception& e);

/// "std::invalid_argument: <what>", or "std::invalid_argument with an empty message".
[[nodiscard]] std::string describe_exception(const std::exception& e);

/// The names of `events` in `catalogue` ("bell, light_on"), "no event" when empty, and "#7" for an
/// id the catalogue does not name.
[[nodiscard]] std::string event_names(event_set events, std::span<const std::string> catalogue);

/// "a, b and c".
[[nodiscard]] std::string join_and(const std::vector<std::string>& items);

} // namespace imrl::conformance::detail
