#include "exports.hpp"

#include <elf.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace imrl::conformance::detail {

namespace {

#if __SIZEOF_POINTER__ == 8
using elf_header = Elf64_Ehdr;
using section_header = Elf64_Shdr;
using elf_symbol = Elf64_Sym;
constexpr unsigned char native_class = ELFCLASS64;
#else
using elf_header = Elf32_Ehdr;
using section_header = Elf32_Shdr;
using elf_symbol = Elf32_Sym;
constexpr unsigned char native_class = ELFCLASS32;
#endif

/// A copy of the `T` at `offset` of `bytes`, or a runtime_error when it does not fit.
template <class T> T read_at(const std::vector<char>& bytes, std::uint64_t offset) {
  if (offset > bytes.size() || bytes.size() - offset < sizeof(T)) throw std::runtime_error("the ELF file is truncated");
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

} // namespace

std::vector<exported_symbol> exported_symbols(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const auto header = read_at<elf_header>(bytes, 0);
  if (std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0 || header.e_ident[EI_CLASS] != native_class)
    throw std::runtime_error("not an ELF file of this machine's word size");

  std::vector<exported_symbol> symbols;
  for (std::uint64_t i = 0; i < header.e_shnum; ++i) {
    const auto dynsym = read_at<section_header>(bytes, header.e_shoff + i * sizeof(section_header));
    if (dynsym.sh_type != SHT_DYNSYM || dynsym.sh_entsize != sizeof(elf_symbol)) continue;
    const auto strings =
        read_at<section_header>(bytes, header.e_shoff + std::uint64_t{dynsym.sh_link} * sizeof(section_header));
    // Entry 0 is the reserved null symbol.
    for (std::uint64_t k = 1; k < dynsym.sh_size / sizeof(elf_symbol); ++k) {
      const auto sym = read_at<elf_symbol>(bytes, dynsym.sh_offset + k * sizeof(elf_symbol));
      const unsigned bind = ELF64_ST_BIND(sym.st_info);
      const unsigned visibility = ELF64_ST_VISIBILITY(sym.st_other);
      const bool defined = sym.st_shndx != SHN_UNDEF && sym.st_shndx != SHN_ABS;
      const bool global = bind == STB_GLOBAL || bind == STB_WEAK || bind == STB_GNU_UNIQUE;
      if (!defined || !global || (visibility != STV_DEFAULT && visibility != STV_PROTECTED)) continue;
      const std::uint64_t at = strings.sh_offset + sym.st_name;
      if (at >= bytes.size()) throw std::runtime_error("the ELF file's symbol names are truncated");
      symbols.push_back(
          {std::string(bytes.data() + at, ::strnlen(bytes.data() + at, bytes.size() - at)), bind != STB_GLOBAL});
    }
  }
  std::stable_partition(symbols.begin(), symbols.end(), [](const exported_symbol& s) { return !s.weak; });
  return symbols;
}

} // namespace imrl::conformance::detail
