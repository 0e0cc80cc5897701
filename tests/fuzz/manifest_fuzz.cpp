// libFuzzer target over manifest parsing, overrides, validation and resolution: see
// manifest_input.hpp for what an input is and what is checked. Built only with clang
// (-fsanitize=fuzzer), in the sanitizer build; run_fuzz.sh runs it.
#include "manifest_input.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  if (const auto problem = imrl::fuzz::manifest_input_problem(input)) {
    std::fprintf(stderr, "manifest fuzz: %s\n", problem->c_str());
    std::abort();
  }
  return 0;
}
