// The real host against libraries in the search path that misbehave when loaded (a static
// constructor that segfaults, aborts, throws, calls exit(0), hangs or prints to stdout) and a
// folder of system libraries on a manifest's plugin_path: each command survives, lists the broken
// libraries with their reasons, loads none of them, and a second command reuses the probes.
#include "scratch.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <dlfcn.h>
#include <map>
#include <sys/wait.h>

#if defined(__SANITIZE_ADDRESS__)
#define IMRL_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IMRL_TEST_SANITIZED 1
#endif
#endif

namespace {

#ifdef IMRL_TEST_SANITIZED
constexpr bool sanitized = true;
#else
constexpr bool sanitized = false;
#endif

namespace fs = std::filesystem;
using imrl::test::read_file;
using imrl::test::write_file;

struct command_result {
  int status; // the exit status, or -signal when a signal ended the host
  std::string out;
  std::string err;
};

class Probe : public imrl::test::scratch_test {
protected:
  void SetUp() override {
    scratch_test::SetUp();
    plugins_ = folder("plugins");
    for (const char* name : {"misbehaving_segfault", "misbehaving_abort", "misbehaving_throw", "misbehaving_exit",
                             "misbehaving_sleep", "misbehaving_print", "misbehaving_entry_segfault", "not_a_plugin_aborts"})
      fs::copy_file(fs::path(MISBEHAVING_PLUGIN_DIR) / (std::string(name) + ".so"), plugins_ / (std::string(name) + ".so"));
    fs::copy_file(FAULTY_WORLD_PLUGIN, plugins_ / "faulty_world.so");
  }

  /// The host with `args`, the probes logged and cached in the test's folder, a hang cut at 1 s.
  command_result host(const std::string& args, const std::string& environment = "") const {
    const fs::path err = root_ / "stderr.txt";
    const std::string command = "IMRL_PLUGIN_PATH='" + plugins_.string() + "' IMRL_PROBE_CACHE='" +
                                (root_ / "probes.json").string() + "' IMRL_PROBE_TIMEOUT=1 IMRL_LOG_PROBES=1 " +
                                environment + " '" + IMRL_HOST + "' " + args + " 2>'" + err.string() + "'";
    FILE* pipe = ::popen(command.c_str(), "r");
    if (pipe == nullptr) return {-1000, "", "popen failed"};
    std::string out;
    std::array<char, 4096> buf{};
    for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;) out.append(buf.data(), n);
    const int raw = ::pclose(pipe);
    return {WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? -WTERMSIG(raw) : -1000, out, read_file(err)};
  }

  /// A manifest over the faulty world, with `plugin_path` as given.
  fs::path manifest(const nlohmann::json& plugin_path) const {
    const nlohmann::json doc = {
        {"name", "probed"},
        {"plugin_path", plugin_path},
        {"environment", {{"plugin", "test/faulty-world-v1"}}},
        {"learner", {{"plugin", "imrl/q-learning-v1"}}},
        {"motivation", {{{"plugin", "imrl/count-novelty-v1"}}}},
        {"steps", 100},
        {"seeds", 1}};
    const fs::path file = path("probed.json");
    write_file(file, doc.dump(2));
    return file;
  }

  /// The reason each misbehaving library is broken for, by file name (the start of its sentence).
  /// Under AddressSanitizer the probe's child inherits the sanitizer's handlers: a segfault and an
  /// exception that ends the child are its report and exit status 1, not a signal.
  std::map<std::string, std::string> expected_reasons() const {
    const auto library = [&](const std::string& name) { return "library '" + (plugins_ / name).string() + "' "; };
    const auto crashed = [&](const std::string& name, const std::string& signal, const std::string& where) {
      return sanitized ? "[imrl.loader.exited] " + library(name) + "ended the process with exit status 1 " + where
                       : "[imrl.loader.crashed] " + library(name) + "crashed with signal " + signal + " " + where;
    };
    return {
        {"misbehaving_segfault.so",
         crashed("misbehaving_segfault.so", "11 (Segmentation fault)", "in a static constructor")},
        {"misbehaving_abort.so",
         "[imrl.loader.crashed] " + library("misbehaving_abort.so") + "crashed with signal 6 (Aborted) in a static constructor"},
        {"misbehaving_throw.so", crashed("misbehaving_throw.so", "6 (Aborted)", "in a static constructor")},
        {"misbehaving_entry_segfault.so",
         crashed("misbehaving_entry_segfault.so", "11 (Segmentation fault)", "in its entry (imrl_plugin_entry)")},
        {"misbehaving_exit.so", "[imrl.loader.exited] " + library("misbehaving_exit.so") +
                                    "ended the process with exit status 0 in a static constructor"},
        {"misbehaving_sleep.so",
         "[imrl.loader.timed_out] " + library("misbehaving_sleep.so") + "did not finish loading within 1 s (it hangs in a static constructor?)"},
        {"misbehaving_print.so", "[imrl.loader.printed] " + library("misbehaving_print.so") +
                                     "writes to standard output when loaded (34 bytes, first line \"hello from a "
                                     "plugin's constructor\")"},
        {"not_a_plugin_aborts.so",
         "[imrl.loader.no_entry] library '" + (plugins_ / "not_a_plugin_aborts.so").string() +
             "' exports no imrl_plugin_entry symbol: it was not built with IMRL_PLUGIN"},
    };
  }

  static std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  }

  fs::path plugins_;
};

TEST_F(Probe, PluginsListsEachMisbehavingLibraryWithItsReasonAndTheGoodOnes) {
  const command_result listing = host("plugins");
  ASSERT_EQ(listing.status, 0) << listing.out << listing.err;
  EXPECT_NE(listing.out.find("\ntest/faulty-world-v1 "), std::string::npos) << listing.out;
  EXPECT_NE(listing.out.find("\nimrl/q-learning-v1 "), std::string::npos) << listing.out;
  for (const auto& [file, reason] : expected_reasons())
    EXPECT_NE(listing.out.find("  " + (plugins_ / file).string() + ": " + reason), std::string::npos)
        << reason << "\n" << listing.out;
  // What the library wrote on stderr as it died says why (under a sanitizer, its report's last line).
  if (!sanitized) {
    EXPECT_NE(listing.out.find("what():  static initialisation failed"), std::string::npos) << listing.out;
  }
  // The printing library's words appear in its reason only: it never printed in the host.
  EXPECT_EQ(count(listing.out, "hello from"), 1U) << listing.out;

  const command_result json = host("plugins --json");
  ASSERT_EQ(json.status, 0) << json.out << json.err;
  const auto entries = nlohmann::json::parse(json.out, nullptr, false);
  ASSERT_TRUE(entries.is_array()) << json.out;
  std::map<std::string, std::string> errors;
  for (const auto& e : entries)
    if (e.at("status") == "broken") errors[fs::path(e.at("path").get<std::string>()).filename().string()] = e.at("error");
  EXPECT_EQ(errors.size(), 8U) << json.out;
  for (const auto& [file, reason] : expected_reasons())
    EXPECT_TRUE(errors[file].starts_with(reason)) << file << ": " << errors[file];
  // The printing library declared its id before it was refused.
  bool print_named = false;
  for (const auto& e : entries) print_named = print_named || e.at("id") == "test/misbehaving-print-v1";
  EXPECT_TRUE(print_named) << json.out;
}

TEST_F(Probe, ValidateAndCheckGoOnBesideMisbehavingLibraries) {
  const fs::path m = manifest(nlohmann::json::array({plugins_.string()}));
  const command_result validate = host("validate '" + m.string() + "'", "IMRL_PLUGIN_PATH=");
  EXPECT_EQ(validate.status, 0) << validate.out << validate.err;
  EXPECT_NE(validate.out.find("1 run"), std::string::npos) << validate.out;

  const command_result check = host("check --only plugin.load test/faulty-world-v1");
  EXPECT_EQ(check.status, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("plugin.load"), std::string::npos) << check.out;

  // A misbehaving library asked for by its id is refused with its reason.
  const command_result refused = host("check test/misbehaving-print-v1");
  EXPECT_EQ(refused.status, 2) << refused.out << refused.err;
  EXPECT_NE(refused.err.find("[imrl.registry.broken] plugin test/misbehaving-print-v1 is broken: "
                             "[imrl.loader.printed]"),
            std::string::npos)
      << refused.err;
}

TEST_F(Probe, ASecondCommandReusesTheProbesOfUnchangedLibraries) {
  const command_result first = host("plugins");
  ASSERT_EQ(first.status, 0) << first.err;
  // Every library with the entry symbol is probed, the one without it is not.
  EXPECT_EQ(count(first.err, ": probed in "), 8U + count(first.err, "/lib/imrl/plugins/")) << first.err;
  EXPECT_EQ(count(first.err, "not_a_plugin_aborts"), 0U) << first.err;

  const command_result second = host("plugins");
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_EQ(second.out, first.out);
  EXPECT_EQ(count(second.err, ": probed in "), 0U) << second.err;
  EXPECT_EQ(count(second.err, (plugins_ / "misbehaving_sleep.so").string() + ": cached: broken"), 1U) << second.err;

  // A changed library is probed again; a copy of the same bytes (a new modification time) is not.
  fs::copy_file(plugins_ / "misbehaving_print.so", plugins_ / "faulty_world.so", fs::copy_options::overwrite_existing);
  fs::copy_file(MISBEHAVING_PLUGIN_DIR "/misbehaving_abort.so", plugins_ / "misbehaving_abort.so",
                fs::copy_options::overwrite_existing);
  const command_result third = host("plugins");
  ASSERT_EQ(third.status, 0) << third.err;
  EXPECT_EQ(count(third.err, ": probed in "), 1U) << third.err;
  EXPECT_EQ(count(third.err, (plugins_ / "faulty_world.so").string() + ": probed in "), 1U) << third.err;

  // The record of a library that is gone is dropped when the cache is next written.
  const std::string sleeping = (plugins_ / "misbehaving_sleep.so").string();
  EXPECT_TRUE(nlohmann::json::parse(read_file(root_ / "probes.json")).contains(sleeping));
  fs::remove(sleeping);
  fs::copy_file(MISBEHAVING_PLUGIN_DIR "/misbehaving_exit.so", plugins_ / "misbehaving_exit_again.so");
  ASSERT_EQ(host("plugins").status, 0);
  EXPECT_FALSE(nlohmann::json::parse(read_file(root_ / "probes.json")).contains(sleeping));

  // Without a cache every command probes.
  const command_result uncached = host("plugins", "IMRL_PROBE_CACHE=");
  EXPECT_EQ(count(uncached.err, ": probed in "), count(first.err, ": probed in ")) << uncached.err;
  EXPECT_EQ(count(uncached.err, ": cached: "), 0U) << uncached.err;
}

TEST_F(Probe, ASystemLibraryFolderOnPluginPathLoadsNoneOfItsLibraries) {
  Dl_info libc{};
  ASSERT_NE(::dladdr(reinterpret_cast<void*>(&std::fopen), &libc), 0);
  const fs::path system = fs::canonical(libc.dli_fname).parent_path();
  const fs::path m = manifest(nlohmann::json::array({system.string(), fs::path(FAULTY_WORLD_PLUGIN).parent_path().string()}));
  // The dynamic linker names on stderr each library a process maps with dlopen.
  const command_result validate = host("validate '" + m.string() + "'", "IMRL_PLUGIN_PATH= LD_DEBUG=files");
  EXPECT_EQ(validate.status, 0) << validate.out;
  EXPECT_NE(validate.err.find("dynamically loaded by"), std::string::npos) << "LD_DEBUG had no effect";
  EXPECT_EQ(count(validate.err, "file=" + system.string() + "/"), 0U) << validate.err.substr(0, 4000);
  // Only files that are not ELF at all (linker scripts such as libc.so) have no symbols to read,
  // and go to a child, which finds them no library.
  std::size_t not_elf = 0;
  for (const auto& item : fs::directory_iterator(system))
    if (item.path().extension() == ".so" && item.is_regular_file() && read_file(item.path()).substr(0, 4) != "\x7f" "ELF")
      ++not_elf;
  EXPECT_EQ(count(validate.err, "imrl: probe: " + system.string() + "/"), not_elf) << validate.err.substr(0, 4000);
}

} // namespace
