#pragma once
/// The conformance suite as GoogleTest tests, for a plugin's own test program (link
/// imrl::conformance). imrl_add_plugin(... CONFORMANCE <file>) builds such a program with
/// IMRL_PLUGIN_FILE defined as the path of the plugin's library:
///
///   #include <imrl/conformance/gtest.hpp>
///
///   int main(int argc, char** argv) {
///     testing::InitGoogleTest(&argc, argv);
///     imrl::conformance::register_tests(IMRL_PLUGIN_FILE);
///     return RUN_ALL_TESTS();
///   }

#include <imrl/conformance/suite.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

// The plugin folder of the installation (or build tree) this program is built against; the
// imrl::conformance target defines it.
#ifndef IMRL_BUILTIN_PLUGIN_DIR
#define IMRL_BUILTIN_PLUGIN_DIR ""
#endif

namespace imrl::conformance {

/// The options of `imrl check`: environments for the learner checks are searched in `builtin_dir`
/// (by default the plugin folder of the imrl this program is built against), then in the folders
/// of IMRL_PLUGIN_PATH.
[[nodiscard]] options test_options(const std::filesystem::path& builtin_dir = IMRL_BUILTIN_PLUGIN_DIR);

/// Registers one GoogleTest test per check that applies to the plugin library at `path`, in the
/// test suite `suite`, each named after its check with '.' as '_' (e.g. environment_determinism).
/// Runs plugin.load at once, in a child process, to learn the plugin's kind. A failing check fails
/// its test with what was expected, what happened and the probable cause; a check that does not
/// apply is skipped with the reason. Call before RUN_ALL_TESTS(), while the program is
/// single-threaded (each check forks).
void register_tests(const std::filesystem::path& path, const options& opts = test_options(),
                    const std::string& suite = "conformance");

} // namespace imrl::conformance
