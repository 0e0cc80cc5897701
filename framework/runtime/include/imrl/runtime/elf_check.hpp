#pragma once
/// Checks a library file's ELF headers before the dynamic linker maps it. The dynamic linker
/// trusts them: a truncated library makes it touch pages past the end of the file, which kills the
/// process with SIGBUS, and a library for another machine is refused as "No such file or
/// directory". Reading the headers first turns both into a sentence, and keeps the process alive.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace imrl::runtime {

/// Why `file` cannot be a shared library for this process, as an error id ("loader.truncated",
/// "loader.wrong_architecture", "loader.not_a_library") and a reason completing "cannot load
/// '<file>' as a shared library: ..."; nullopt when its headers fit this process and the file.
/// A file that does not start with the ELF magic is left to the dynamic linker, whose reason
/// ("invalid ELF header", "file too short") is already clear.
struct elf_problem {
  std::string id;
  std::string reason;
};
[[nodiscard]] std::optional<elf_problem> check_elf_file(const std::filesystem::path& file);

/// Whether `file`'s dynamic symbol table (.dynsym) defines `name`, read from the file without
/// mapping it, so that none of the library's code runs: a library in the search path that is not
/// a plugin (a system library on a manifest's plugin_path) is told apart without loading it.
/// nullopt when the file cannot tell: no ELF magic, no section headers, no .dynsym, or a table
/// that does not fit the file (check_elf_file reports what is damaged).
[[nodiscard]] std::optional<bool> elf_defines_dynamic_symbol(const std::filesystem::path& file, std::string_view name);

} // namespace imrl::runtime
