// Files in the plugin search path that are not usable plugins: each is listed with its reason,
// none stops the others, and loading one on its own is a clear error. A truncated library is the
// dangerous one: handed to the dynamic linker it kills the process with SIGBUS.
#include "scratch.hpp"

#include <imrl/registry/registry.hpp>
#include <imrl/runtime/loader.hpp>

#include <elf.h>

#include <gtest/gtest.h>

#include <cstddef>
#include <string>

namespace {

namespace fs = std::filesystem;
using imrl::registry::entry_status;
using imrl::registry::registry;
using imrl::runtime::load_error;
using imrl::runtime::loaded_plugin;
using imrl::test::read_file;
using imrl::test::write_file;

struct failure {
  std::string id;
  std::string message;
};

failure load_failure(const fs::path& file) {
  try {
    static_cast<void>(loaded_plugin::load(file));
  } catch (const load_error& e) {
    return {e.id(), e.what()};
  }
  return {"", "it loaded"};
}

class BadPluginFiles : public imrl::test::scratch_test {
protected:
  /// A copy of the faulty-world plugin, cut to `size` bytes.
  fs::path truncated(const std::string& name, std::uintmax_t size) const {
    const fs::path file = path(name);
    fs::copy_file(FAULTY_WORLD_PLUGIN, file);
    fs::resize_file(file, size);
    return file;
  }
  /// A copy of the faulty-world plugin with the bytes at `offset` replaced.
  fs::path patched(const std::string& name, std::size_t offset, const std::string& bytes) const {
    std::string image = read_file(FAULTY_WORLD_PLUGIN);
    image.replace(offset, bytes.size(), bytes);
    const fs::path file = path(name);
    write_file(file, image);
    return file;
  }
  static std::uintmax_t plugin_size() { return fs::file_size(FAULTY_WORLD_PLUGIN); }
};

TEST_F(BadPluginFiles, ATruncatedLibraryIsRefusedBeforeTheDynamicLinkerMapsIt) {
  // Cut in the middle: the segments the headers describe run past the end. (dlopen on this file
  // dies of SIGBUS; this test's process surviving is half the point.)
  const std::uintmax_t full = plugin_size();
  const fs::path half = truncated("half.so", full / 2);
  const failure f = load_failure(half);
  EXPECT_EQ(f.id, "loader.truncated");
  // ld puts the section headers last, so the headers describe the whole file.
  EXPECT_EQ(f.message, "[imrl.loader.truncated] cannot load '" + half.string() +
                           "' as a shared library: the file is truncated: it has " + std::to_string(full / 2) +
                           " bytes but its ELF headers describe at least " + std::to_string(full) +
                           " (an interrupted copy or build?); build or copy it again");

  // Only the tail missing: every segment is there, but not the section headers.
  const failure tail = load_failure(truncated("tail.so", full - 10));
  EXPECT_EQ(tail.id, "loader.truncated");
  EXPECT_NE(tail.message.find("it has " + std::to_string(full - 10) + " bytes but its ELF headers describe at least " +
                              std::to_string(full)),
            std::string::npos)
      << tail.message;

  // Shorter than the ELF header itself, but with its magic.
  const failure header = load_failure(truncated("header.so", 40));
  EXPECT_EQ(header.id, "loader.truncated");
  EXPECT_NE(header.message.find("it has 40 bytes but its ELF headers describe at least " +
                                std::to_string(sizeof(Elf64_Ehdr))),
            std::string::npos)
      << header.message;
}

TEST_F(BadPluginFiles, ALibraryForAnotherArchitectureSaysWhichItIs) {
#if defined(__x86_64__)
  const std::string other{static_cast<char>(EM_AARCH64), 0};
  const std::string sentence = "it was built for aarch64 and this host is x86-64: build it for this machine";
#elif defined(__aarch64__)
  const std::string other{static_cast<char>(EM_X86_64), 0};
  const std::string sentence = "it was built for x86-64 and this host is aarch64: build it for this machine";
#else
  GTEST_SKIP() << "the expected names are written for x86-64 and aarch64 hosts";
#endif
  const fs::path arm = patched("other-machine.so", offsetof(Elf64_Ehdr, e_machine), other);
  const failure f = load_failure(arm);
  EXPECT_EQ(f.id, "loader.wrong_architecture");
  EXPECT_EQ(f.message, "[imrl.loader.wrong_architecture] cannot load '" + arm.string() + "' as a shared library: " +
                           sentence);

  const fs::path narrow = patched("32-bit.so", EI_CLASS, std::string(1, static_cast<char>(ELFCLASS32)));
  const failure g = load_failure(narrow);
  EXPECT_EQ(g.id, "loader.wrong_architecture");
  EXPECT_EQ(g.message, "[imrl.loader.wrong_architecture] cannot load '" + narrow.string() +
                           "' as a shared library: it is a 32-bit library and this host is 64-bit: build it for "
                           "this machine");
}

TEST_F(BadPluginFiles, AnObjectFileIsNotALibrary) {
  const fs::path object = patched("object.so", offsetof(Elf64_Ehdr, e_type), std::string{static_cast<char>(ET_REL), 0});
  const failure f = load_failure(object);
  EXPECT_EQ(f.id, "loader.not_a_library");
  EXPECT_EQ(f.message, "[imrl.loader.not_a_library] cannot load '" + object.string() +
                           "' as a shared library: it is an object file (.o), not a shared library: link it as one");
}

TEST_F(BadPluginFiles, AMissingDependencyIsNamed) {
  const failure f = load_failure(NEEDS_DEPENDENCY_PLUGIN);
  EXPECT_EQ(f.id, "loader.missing_dependency");
  EXPECT_EQ(f.message, std::string("[imrl.loader.missing_dependency] cannot load '") + NEEDS_DEPENDENCY_PLUGIN +
                           "': it needs libimrl_robustness_dependency.so, which the dynamic linker cannot find: "
                           "install it, or add its folder to LD_LIBRARY_PATH (`ldd` on the plugin lists what is "
                           "missing)");
}

TEST_F(BadPluginFiles, EachIsListedWithItsReasonAndNoneStopsTheOthers) {
  const fs::path a = folder("a"), b = folder("b");
  const fs::path good = a / "1-good.so";
  fs::copy_file(FAULTY_WORLD_PLUGIN, good);
  const fs::path half = truncated("a/2-half.so", plugin_size() / 2);
  const fs::path other = patched("a/3-other-machine.so", EI_CLASS, std::string(1, static_cast<char>(ELFCLASS32)));
  const fs::path needs = a / "4-needs.so";
  fs::copy_file(NEEDS_DEPENDENCY_PLUGIN, needs);
  write_file(a / "5-text.so", "not a library at all\n");
  const fs::path again = b / "faulty_world.so";
  fs::copy_file(FAULTY_WORLD_PLUGIN, again);

  registry plugins({a, b});
  const auto entries = plugins.scan();
  ASSERT_EQ(entries.size(), 6U);
  EXPECT_EQ(entries[0].status, entry_status::ok);
  EXPECT_EQ(entries[0].id, "test/faulty-world-v1");
  const char* ids[] = {"loader.truncated", "loader.wrong_architecture", "loader.missing_dependency",
                       "loader.not_a_library"};
  for (std::size_t i = 1; i <= 4; ++i) {
    EXPECT_EQ(entries[i].status, entry_status::broken) << entries[i].path;
    EXPECT_EQ(entries[i].id, "") << "no descriptor could be read from " << entries[i].path;
    EXPECT_TRUE(entries[i].error.starts_with(std::string("[imrl.") + ids[i - 1] + "]")) << entries[i].error;
    EXPECT_EQ(entries[i].plugin, nullptr);
  }
  EXPECT_EQ(entries[5].status, entry_status::broken);
  EXPECT_EQ(entries[5].id, "test/faulty-world-v1");
  EXPECT_EQ(entries[5].error, "duplicate id test/faulty-world-v1: already provided by " + good.string());

  // The one good library serves its id; the duplicate never shadows it.
  EXPECT_EQ(plugins.resolve("test/faulty-world-v1")->path(), good);
  const std::string listing = imrl::registry::format_table(entries);
  EXPECT_NE(listing.find("  " + half.string() + ": [imrl.loader.truncated]"), std::string::npos) << listing;
  EXPECT_NE(listing.find("  " + again.string() + ": duplicate id test/faulty-world-v1"), std::string::npos) << listing;

  // An id only an unreadable library could have declared: unknown, with a pointer to the listing.
  try {
    static_cast<void>(plugins.resolve("test/needs-dependency-v1"));
    FAIL() << "resolved";
  } catch (const imrl::runtime::user_error& e) {
    EXPECT_EQ(e.id(), "registry.unknown_id");
    EXPECT_NE(std::string(e.what()).find("(4 libraries there could not be read: `imrl plugins` says why)"),
              std::string::npos)
        << e.what();
  }
}

} // namespace
