#include "describe.hpp"

#include <cxxabi.h>
#include <fmt/format.h>

#include <cstdlib>
#include <memory>
#include <typeinfo>

namespace imrl::conformance::detail {

std::string demangle(const char* symbol) {
  int status = 0;
  const std::unique_ptr<char, decltype(&std::free)> demangled(abi::__cxa_demangle(symbol, nullptr, nullptr, &status),
                                                              &std::free);
  return status == 0 && demangled ? std::string(demangled.get()) : std::string(symbol);
}

std::string type_name(const std::exception& e) { return demangle(typeid(e).name()); }

std::string describe_exception(const std::exception& e) {
  const char* what = e.what();
  if (what == nullptr || *what == '\0') return type_name(e) + " with an empty message";
  return fmt::format("{}: {}", type_name(e), what);
}

std::string event_names(event_set events, std::span<const std::string> catalogue) {
  if (events.empty()) return "no event";
  std::vector<std::string> names;
  events.for_each([&](event_id e) {
    names.push_back(static_cast<std::size_t>(e) < catalogue.size() ? catalogue[static_cast<std::size_t>(e)]
                                                                   : fmt::format("#{}", e));
  });
  return fmt::format("{}", fmt::join(names, ", "));
}

std::string join_and(const std::vector<std::string>& items) {
  if (items.empty()) return "";
  if (items.size() == 1) return items.front();
  std::string text;
  for (std::size_t i = 0; i + 1 < items.size(); ++i)
    text += (i > 0 ? ", " : "") + items[i];
  return text + " and " + items.back();
}

} // namespace imrl::conformance::detail
