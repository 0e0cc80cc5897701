#include <imrl/runtime/elf_check.hpp>

#include <elf.h>
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>
#include <system_error>
#include <vector>

namespace imrl::runtime {

namespace {

#if defined(__x86_64__)
constexpr std::uint16_t host_machine = EM_X86_64;
#elif defined(__aarch64__)
constexpr std::uint16_t host_machine = EM_AARCH64;
#elif defined(__i386__)
constexpr std::uint16_t host_machine = EM_386;
#elif defined(__arm__)
constexpr std::uint16_t host_machine = EM_ARM;
#elif defined(__riscv)
constexpr std::uint16_t host_machine = EM_RISCV;
#elif defined(__powerpc64__)
constexpr std::uint16_t host_machine = EM_PPC64;
#elif defined(__s390x__)
constexpr std::uint16_t host_machine = EM_S390;
#else
constexpr std::uint16_t host_machine = EM_NONE; // unknown here: the machine is not checked
#endif

std::string machine_name(std::uint16_t machine) {
  switch (machine) {
  case EM_X86_64: return "x86-64";
  case EM_AARCH64: return "aarch64";
  case EM_386: return "i386";
  case EM_ARM: return "arm";
  case EM_RISCV: return "risc-v";
  case EM_PPC64: return "ppc64";
  case EM_PPC: return "ppc";
  case EM_S390: return "s390";
  case EM_MIPS: return "mips";
  case EM_SPARCV9: return "sparc64";
  case EM_LOONGARCH: return "loongarch";
  default: return fmt::format("ELF machine {}", machine);
  }
}

constexpr bool host_is_64_bit = sizeof(void*) == 8;
constexpr unsigned char host_data = std::endian::native == std::endian::little ? ELFDATA2LSB : ELFDATA2MSB;

using elf_header = std::conditional_t<host_is_64_bit, Elf64_Ehdr, Elf32_Ehdr>;
using program_header = std::conditional_t<host_is_64_bit, Elf64_Phdr, Elf32_Phdr>;
using section_header = std::conditional_t<host_is_64_bit, Elf64_Shdr, Elf32_Shdr>;
using dynamic_symbol = std::conditional_t<host_is_64_bit, Elf64_Sym, Elf32_Sym>;

/// Reads `size` bytes at `offset`; false when the file is shorter.
bool read_at(std::ifstream& in, std::uint64_t offset, void* out, std::size_t size) {
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(static_cast<char*>(out), static_cast<std::streamsize>(size));
  return in.gcount() == static_cast<std::streamsize>(size);
}

/// offset + count * each, saturating: damaged headers may hold any values.
std::uint64_t end_of(std::uint64_t offset, std::uint64_t count, std::uint64_t each) {
  std::uint64_t length = 0, end = 0;
  if (__builtin_mul_overflow(count, each, &length) || __builtin_add_overflow(offset, length, &end))
    return std::numeric_limits<std::uint64_t>::max();
  return end;
}

elf_problem truncated(std::uint64_t size, std::uint64_t needed) {
  return {"loader.truncated",
          fmt::format("the file is truncated: it has {} bytes but its ELF headers describe at least {} (an "
                      "interrupted copy or build?); build or copy it again",
                      size, needed)};
}

} // namespace

std::optional<elf_problem> check_elf_file(const std::filesystem::path& file) {
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(file, ec);
  if (ec) return std::nullopt; // the dynamic linker says why it cannot open it
  std::ifstream in(file, std::ios::binary);
  unsigned char ident[EI_NIDENT];
  if (!in || !read_at(in, 0, ident, sizeof ident) || std::memcmp(ident, ELFMAG, SELFMAG) != 0) return std::nullopt;

  if (ident[EI_CLASS] != (host_is_64_bit ? ELFCLASS64 : ELFCLASS32))
    return elf_problem{"loader.wrong_architecture",
                       fmt::format("it is a {}-bit library and this host is {}-bit: build it for this machine",
                                   ident[EI_CLASS] == ELFCLASS64 ? 64 : 32, host_is_64_bit ? 64 : 32)};
  if (ident[EI_DATA] != host_data)
    return elf_problem{"loader.wrong_architecture",
                       fmt::format("it is a {}-endian library and this host is {}-endian: build it for this machine",
                                   ident[EI_DATA] == ELFDATA2LSB ? "little" : "big",
                                   host_data == ELFDATA2LSB ? "little" : "big")};
  elf_header header{};
  if (!read_at(in, 0, &header, sizeof header)) return truncated(size, sizeof header);
  if (host_machine != EM_NONE && header.e_machine != host_machine)
    return elf_problem{"loader.wrong_architecture",
                       fmt::format("it was built for {} and this host is {}: build it for this machine",
                                   machine_name(header.e_machine), machine_name(host_machine))};
  if (header.e_type != ET_DYN)
    return elf_problem{"loader.not_a_library",
                       header.e_type == ET_REL    ? "it is an object file (.o), not a shared library: link it as one"
                       : header.e_type == ET_EXEC ? "it is an executable, not a shared library"
                                                  : fmt::format("its ELF type is {}, not a shared library", header.e_type)};

  std::uint64_t needed = end_of(header.e_phoff, header.e_phnum, header.e_phentsize);
  if (header.e_shoff != 0) needed = std::max(needed, end_of(header.e_shoff, header.e_shnum, header.e_shentsize));
  if (needed > size) return truncated(size, needed);
  if (header.e_phentsize != sizeof(program_header))
    return elf_problem{"loader.not_a_library",
                       fmt::format("its program headers are {} bytes each, not {}: the file is damaged",
                                   header.e_phentsize, sizeof(program_header))};
  for (std::uint16_t i = 0; i < header.e_phnum; ++i) {
    program_header segment{};
    if (!read_at(in, header.e_phoff + std::uint64_t{i} * sizeof segment, &segment, sizeof segment))
      return truncated(size, end_of(header.e_phoff, i + 1U, sizeof segment));
    needed = std::max(needed, end_of(segment.p_offset, 1, segment.p_filesz));
  }
  if (needed > size) return truncated(size, needed);
  return std::nullopt;
}

std::optional<bool> elf_defines_dynamic_symbol(const std::filesystem::path& file, std::string_view name) {
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(file, ec);
  if (ec) return std::nullopt;
  std::ifstream in(file, std::ios::binary);
  elf_header header{};
  if (!in || !read_at(in, 0, &header, sizeof header) || std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0 ||
      header.e_ident[EI_CLASS] != (host_is_64_bit ? ELFCLASS64 : ELFCLASS32) || header.e_ident[EI_DATA] != host_data)
    return std::nullopt;
  if (header.e_shoff == 0 || header.e_shentsize != sizeof(section_header) ||
      end_of(header.e_shoff, header.e_shnum, sizeof(section_header)) > size)
    return std::nullopt;
  for (std::uint16_t i = 0; i < header.e_shnum; ++i) {
    section_header symbols{};
    if (!read_at(in, header.e_shoff + std::uint64_t{i} * sizeof symbols, &symbols, sizeof symbols)) return std::nullopt;
    if (symbols.sh_type != SHT_DYNSYM) continue;
    section_header strings{};
    if (symbols.sh_link >= header.e_shnum || symbols.sh_entsize != sizeof(dynamic_symbol) ||
        !read_at(in, header.e_shoff + std::uint64_t{symbols.sh_link} * sizeof strings, &strings, sizeof strings) ||
        end_of(symbols.sh_offset, 1, symbols.sh_size) > size || end_of(strings.sh_offset, 1, strings.sh_size) > size)
      return std::nullopt;
    std::string names(strings.sh_size, '\0');
    if (!read_at(in, strings.sh_offset, names.data(), names.size())) return std::nullopt;
    std::vector<dynamic_symbol> table(symbols.sh_size / sizeof(dynamic_symbol));
    if (!read_at(in, symbols.sh_offset, table.data(), table.size() * sizeof(dynamic_symbol))) return std::nullopt;
    // An undefined entry is a symbol the library uses, not one it exports.
    return std::any_of(table.begin(), table.end(), [&](const dynamic_symbol& symbol) {
      return symbol.st_shndx != SHN_UNDEF && symbol.st_name < names.size() &&
             std::string_view(names.c_str() + symbol.st_name) == name;
    });
  }
  return std::nullopt;
}

} // namespace imrl::runtime
