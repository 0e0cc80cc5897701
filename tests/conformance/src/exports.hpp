#pragma once
// The symbols a shared library exports, read from its ELF dynamic symbol table (what the dynamic
// linker sees, so what can clash with the host's or another plugin's symbols).

#include <filesystem>
#include <string>
#include <vector>

namespace imrl::conformance::detail {

struct exported_symbol {
  std::string name;  ///< as in the file (mangled)
  bool weak = false; ///< weak or unique binding: inline and template code, which every user has a copy of
};

/// The dynamic symbols `file` defines and exports: global, weak or unique binding with default or
/// protected visibility, not the linker's own absolute symbols; strong ones first. Throws
/// std::runtime_error when the file is not an ELF file of this process's word size.
[[nodiscard]] std::vector<exported_symbol> exported_symbols(const std::filesystem::path& file);

} // namespace imrl::conformance::detail
