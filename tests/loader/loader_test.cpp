#include "line_world.hpp"

#include <imrl/runtime/loader.hpp>

#include <gtest/gtest.h>
#include <link.h>

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace {

using imrl::runtime::load_error;
using imrl::runtime::loaded_plugin;
using imrl::runtime::plugin_error;

const std::string host_abi = std::to_string(IMRL_ABI_MAJOR) + "." + std::to_string(IMRL_ABI_MINOR);

struct failure {
  std::string id;
  std::string message;
  std::string plugin_id;
};

failure load_failure(const std::string& path) {
  try {
    static_cast<void>(loaded_plugin::load(path));
  } catch (const load_error& e) {
    return {e.id(), e.what(), e.plugin_id()};
  }
  ADD_FAILURE() << path << " loaded, but should not have";
  return {};
}

/// Whether the dynamic linker has `path` mapped into this process right now.
bool is_mapped(const std::string& path) {
  struct search {
    std::filesystem::path wanted;
    bool found = false;
  } s{path};
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) -> int {
        auto* state = static_cast<search*>(data);
        std::error_code ec;
        if (info->dlpi_name != nullptr && *info->dlpi_name != '\0' &&
            std::filesystem::equivalent(info->dlpi_name, state->wanted, ec)) {
          state->found = true;
          return 1;
        }
        return 0;
      },
      &s);
  return s.found;
}

nlohmann::json good_params(int size) {
  return {{"size", size}, {"slip", 0.0}, {"loud", false}, {"mode", "plain"}, {"walls", nlohmann::json::array()}};
}

TEST(Loader, LoadsAGoodPluginAndCreatesWorkingObjects) {
  const auto plugin = loaded_plugin::load(FIXTURE_GOOD);
  EXPECT_EQ(plugin->id(), "test/good-v1");
  EXPECT_EQ(plugin->kind(), imrl::plugin_kind::environment);
  EXPECT_EQ(plugin->path(), std::filesystem::path(FIXTURE_GOOD));
  EXPECT_STREQ(plugin->descriptor().version, "1.2.3");
  ASSERT_EQ(plugin->descriptor().params.size(), 5U);
  EXPECT_STREQ(plugin->descriptor().params[0].name, "size");

  const auto world = plugin->make_environment(good_params(3));
  EXPECT_EQ(world->spec().state_count, 3);
  EXPECT_EQ(world->reset(std::nullopt).state, 0);
  EXPECT_FALSE(world->step(1).terminated);
  const auto last = world->step(1);
  EXPECT_EQ(last.obs.state, 2);
  EXPECT_TRUE(last.terminated);
  EXPECT_EQ(last.reward_ext, 1.0);
}

TEST(Loader, RefusesATextFileNamedLikeALibrary) {
  const auto f = load_failure(FIXTURE_NOT_A_LIBRARY);
  EXPECT_EQ(f.id, "loader.not_a_library");
  EXPECT_EQ(f.message, "[imrl.loader.not_a_library] cannot load '" FIXTURE_NOT_A_LIBRARY
                       "' as a shared library: invalid ELF header");
}

TEST(Loader, RefusesAFileThatDoesNotExist) {
  const std::string path = std::string(FIXTURE_GOOD) + ".absent";
  const auto f = load_failure(path);
  EXPECT_EQ(f.id, "loader.not_a_library");
  EXPECT_EQ(f.message, "[imrl.loader.not_a_library] cannot load '" + path +
                           "' as a shared library: cannot open shared object file: No such file or directory");
}

TEST(Loader, RefusesALibraryWithoutTheEntrySymbol) {
  const auto f = load_failure(FIXTURE_NO_ENTRY);
  EXPECT_EQ(f.id, "loader.no_entry");
  EXPECT_EQ(f.message, "[imrl.loader.no_entry] library '" FIXTURE_NO_ENTRY
                       "' exports no imrl_plugin_entry symbol: it was not built with IMRL_PLUGIN");
}

TEST(Loader, ReportsAnEntryThatThrows) {
  const auto f = load_failure(FIXTURE_ENTRY_THROWS);
  EXPECT_EQ(f.id, "loader.entry_threw");
  EXPECT_EQ(f.message, "[imrl.loader.entry_threw] plugin '" FIXTURE_ENTRY_THROWS
                       "' threw from its entry: the descriptor table is corrupt");
}

// The ABI and fingerprint fixtures leave kind and id unset, so a loader that looked at those
// before the ABI would report a bad descriptor instead.
TEST(Loader, RefusesAnotherAbiMajorBeforeReadingTheRest) {
  const auto f = load_failure(FIXTURE_ABI_MAJOR);
  EXPECT_EQ(f.id, "loader.abi_mismatch");
  EXPECT_EQ(f.message, "[imrl.loader.abi_mismatch] plugin '" FIXTURE_ABI_MAJOR "' was built for plugin ABI 99." +
                           std::to_string(IMRL_ABI_MINOR) + " but this host speaks ABI " + host_abi +
                           ": rebuild it against this SDK");
  EXPECT_EQ(f.plugin_id, "");
}

TEST(Loader, RefusesANewerAbiMinor) {
  const auto f = load_failure(FIXTURE_ABI_MINOR);
  EXPECT_EQ(f.id, "loader.abi_mismatch");
  EXPECT_EQ(f.message, "[imrl.loader.abi_mismatch] plugin '" FIXTURE_ABI_MINOR "' was built for plugin ABI " +
                           std::to_string(IMRL_ABI_MAJOR) + "." + std::to_string(IMRL_ABI_MINOR + 1) +
                           " but this host speaks ABI " + host_abi + ": rebuild it against this SDK");
}

TEST(Loader, RefusesEachFingerprintFieldThatDiffers) {
  struct fixture {
    std::string path, field, value, host;
  };
  const imrl::build_fingerprint& host = imrl::this_build_fingerprint;
  const std::array fixtures{fixture{FIXTURE_FINGERPRINT_COMPILER, "compiler", "gcc-3", host.compiler},
                            fixture{FIXTURE_FINGERPRINT_STDLIB, "stdlib", "libstdc++-5-cxx11abi0", host.stdlib},
                            fixture{FIXTURE_FINGERPRINT_CXX_STANDARD, "cxx_standard", "201103", host.cxx_standard},
                            fixture{FIXTURE_FINGERPRINT_JSON_ABI, "json_abi", "2.1.1", host.json_abi}};
  for (const fixture& x : fixtures) {
    const auto f = load_failure(x.path);
    EXPECT_EQ(f.id, "loader.fingerprint_mismatch");
    EXPECT_EQ(f.message, "[imrl.loader.fingerprint_mismatch] plugin '" + x.path + "' was built with " + x.field +
                             " " + x.value + " but this host uses " + x.host +
                             ": rebuild it with the host's toolchain");
  }
}

TEST(Loader, RefusesABadIdAndDoesNotTrustIt) {
  const auto f = load_failure(FIXTURE_BAD_ID);
  EXPECT_EQ(f.id, "loader.bad_descriptor");
  EXPECT_EQ(f.message, "[imrl.loader.bad_descriptor] plugin '" FIXTURE_BAD_ID "' has a bad descriptor: id "
                       "'Test/Bad-Id-v1' is not of the form namespace/name-vN (lowercase letters, digits, '-' and '_')");
  EXPECT_EQ(f.plugin_id, "");
}

TEST(Loader, RefusesABadSchemaDefaultAndNamesThePlugin) {
  const auto f = load_failure(FIXTURE_BAD_DEFAULT);
  EXPECT_EQ(f.id, "loader.bad_descriptor");
  EXPECT_EQ(f.message, "[imrl.loader.bad_descriptor] plugin '" FIXTURE_BAD_DEFAULT
                       "' has a bad descriptor: parameter 'size': default 2.5 is not an integer");
  EXPECT_EQ(f.plugin_id, "test/bad-default-v1");
}

TEST(Loader, ReportsAFactoryThatThrowsAsAPluginError) {
  const auto plugin = loaded_plugin::load(FIXTURE_FACTORY_THROWS);
  const imrl::environment_spec spec;
  try {
    static_cast<void>(plugin->make_learner(nlohmann::json::object(), imrl::learner_context{spec, 1}));
    FAIL() << "the factory's exception was swallowed";
  } catch (const plugin_error& e) {
    EXPECT_EQ(e.id(), "plugin.exception");
    EXPECT_EQ(e.plugin_id(), "test/factory-throws-v1");
    EXPECT_EQ(e.call(), "create");
    EXPECT_STREQ(e.what(),
                 "[imrl.plugin.exception] plugin test/factory-throws-v1 threw from create(): alpha must be positive");
  }
}

TEST(Loader, ReportsAFactoryThatReturnsNothing) {
  const auto plugin = loaded_plugin::load(FIXTURE_FACTORY_NULL);
  const imrl::environment_spec spec;
  try {
    static_cast<void>(plugin->make_motivation(nlohmann::json::object(), imrl::motivation_context{spec, nullptr, 1}));
    FAIL() << "a null object was handed out";
  } catch (const plugin_error& e) {
    EXPECT_EQ(e.plugin_id(), "test/factory-null-v1");
    EXPECT_STREQ(e.what(), "[imrl.plugin.exception] plugin test/factory-null-v1 threw from create(): the factory "
                           "returned no object");
  }
}

TEST(Loader, RefusesToCreateAnotherKind) {
  const auto plugin = loaded_plugin::load(FIXTURE_GOOD);
  const imrl::environment_spec spec;
  try {
    static_cast<void>(plugin->make_learner(nlohmann::json::object(), imrl::learner_context{spec, 1}));
    FAIL() << "an environment plugin made a learner";
  } catch (const imrl::runtime::user_error& e) {
    EXPECT_EQ(e.id(), "loader.wrong_kind");
    EXPECT_STREQ(e.what(),
                 "[imrl.loader.wrong_kind] plugin test/good-v1 is an environment plugin, not a learner plugin");
  }
}

TEST(Loader, AnObjectKeepsItsLibraryLoadedUntilItIsDestroyed) {
  ASSERT_FALSE(is_mapped(FIXTURE_GOOD)) << "an earlier test left the library loaded";
  auto plugin = loaded_plugin::load(FIXTURE_GOOD);
  ASSERT_TRUE(is_mapped(FIXTURE_GOOD));
  auto world = plugin->make_environment(good_params(4));
  plugin.reset();

  EXPECT_TRUE(is_mapped(FIXTURE_GOOD));
  // Virtual calls run code in the library: they work because the object holds it.
  EXPECT_EQ(world->spec().state_count, 4);
  world->reset(std::nullopt);
  EXPECT_EQ(world->step(1).obs.state, 1);

  world.reset();
  EXPECT_FALSE(is_mapped(FIXTURE_GOOD));
}

TEST(Loader, DroppingTheLastHandleUnloadsTheLibrary) {
  ASSERT_FALSE(is_mapped(FIXTURE_GOOD));
  auto first = loaded_plugin::load(FIXTURE_GOOD);
  auto second = loaded_plugin::load(FIXTURE_GOOD);
  first.reset();
  EXPECT_TRUE(is_mapped(FIXTURE_GOOD));
  second.reset();
  EXPECT_FALSE(is_mapped(FIXTURE_GOOD));
}

TEST(Guarded, PassesTheResultThrough) {
  EXPECT_EQ(imrl::runtime::guarded("test/x-v1", "act", 3, [] { return 7; }), 7);
}

TEST(Guarded, TurnsAnExceptionIntoAPluginErrorWithIdCallAndStep) {
  try {
    imrl::runtime::guarded("test/x-v1", "step", 42, []() -> int { throw std::out_of_range("cell 9 is off the grid"); });
    FAIL() << "nothing was thrown";
  } catch (const plugin_error& e) {
    EXPECT_EQ(e.id(), "plugin.exception");
    EXPECT_EQ(e.plugin_id(), "test/x-v1");
    EXPECT_EQ(e.call(), "step");
    EXPECT_STREQ(e.what(), "[imrl.plugin.exception] plugin test/x-v1 threw from step() at step 42: cell 9 is off the grid");
  }
}

TEST(Guarded, NamesAnExceptionThatIsNotAStdException) {
  try {
    imrl::runtime::guarded("test/x-v1", "reset", -1, [] { throw 3; });
    FAIL() << "nothing was thrown";
  } catch (const plugin_error& e) {
    EXPECT_STREQ(e.what(),
                 "[imrl.plugin.exception] plugin test/x-v1 threw from reset(): an exception that is not a std::exception");
  }
}

TEST(Guarded, LeavesAPluginErrorAsItWas) {
  try {
    imrl::runtime::guarded("test/outer-v1", "observe", 5, [] { throw plugin_error("test/inner-v1", "reward", "nan", 4); });
    FAIL() << "nothing was thrown";
  } catch (const plugin_error& e) {
    EXPECT_EQ(e.plugin_id(), "test/inner-v1");
    EXPECT_STREQ(e.what(), "[imrl.plugin.exception] plugin test/inner-v1 threw from reward() at step 4: nan");
  }
}

TEST(Compatibility, AcceptsTheHostsOwnBuild) {
  EXPECT_EQ(imrl::runtime::compatibility_problem(IMRL_ABI_MAJOR, IMRL_ABI_MINOR, imrl::this_build_fingerprint, "p.so"),
            std::nullopt);
}

TEST(Compatibility, ShowsAMissingFingerprintField) {
  imrl::build_fingerprint fingerprint = imrl::this_build_fingerprint;
  fingerprint.compiler = nullptr;
  EXPECT_EQ(imrl::runtime::compatibility_problem(IMRL_ABI_MAJOR, IMRL_ABI_MINOR, fingerprint, "p.so"),
            std::string("plugin 'p.so' was built with compiler (none) but this host uses ") +
                imrl::this_build_fingerprint.compiler + ": rebuild it with the host's toolchain");
}

TEST(Compatibility, ChecksTheAbiBeforeTheFingerprint) {
  imrl::build_fingerprint fingerprint = imrl::this_build_fingerprint;
  fingerprint.stdlib = "libc++-1";
  EXPECT_EQ(imrl::runtime::compatibility_problem(IMRL_ABI_MAJOR + 1, 0, fingerprint, "p.so"),
            "plugin 'p.so' was built for plugin ABI " + std::to_string(IMRL_ABI_MAJOR + 1) +
                ".0 but this host speaks ABI " + host_abi + ": rebuild it against this SDK");
}

TEST(PluginId, AcceptsNamespaceNameVersion) {
  for (const char* id : {"imrl/playworld-v1", "my_lab/q-lambda-v12", "a/b-v0", "x1/salient_novelty-v3"})
    EXPECT_TRUE(imrl::runtime::valid_plugin_id(id)) << id;
}

TEST(PluginId, RefusesEverythingElse) {
  for (const char* id : {"", "imrl", "imrl/playworld", "/playworld-v1", "imrl/-v1", "imrl/playworld-v",
                         "imrl/playworld-vx", "Imrl/playworld-v1", "imrl/play world-v1", "imrl/a/playworld-v1",
                         "imrl/playworld-v1 "})
    EXPECT_FALSE(imrl::runtime::valid_plugin_id(id)) << '"' << id << '"';
}

// Descriptors linked into the test, checked by from_descriptor exactly as a loaded one.
imrl::plugin_descriptor valid_descriptor() {
  imrl::plugin_descriptor d;
  d.kind = imrl::plugin_kind::environment;
  d.id = "test/linked-v1";
  d.version = "0.1.0";
  d.summary = "A row of cells linked into the test";
  d.make_environment = [](const nlohmann::json&) -> std::unique_ptr<imrl::environment> {
    return std::make_unique<imrl::fixture::line_world>(2);
  };
  return d;
}

std::optional<std::string> problem_with_param(const imrl::param_spec& p) {
  const std::array params{p};
  imrl::plugin_descriptor d = valid_descriptor();
  d.params = params;
  return imrl::runtime::descriptor_problem(d);
}

TEST(Descriptor, AcceptsAValidOneAndCreatesFromIt) {
  const imrl::plugin_descriptor d = valid_descriptor();
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), std::nullopt);
  const auto plugin = loaded_plugin::from_descriptor(d, "linked/test");
  EXPECT_EQ(plugin->id(), "test/linked-v1");
  EXPECT_EQ(plugin->path(), std::filesystem::path("linked/test"));
  EXPECT_EQ(plugin->make_environment(nlohmann::json::object())->spec().state_count, 2);
}

TEST(Descriptor, FromDescriptorRefusesABadOneLikeTheLoader) {
  imrl::plugin_descriptor d = valid_descriptor();
  d.version = "";
  try {
    static_cast<void>(loaded_plugin::from_descriptor(d));
    FAIL() << "a descriptor without a version was accepted";
  } catch (const load_error& e) {
    EXPECT_EQ(e.id(), "loader.bad_descriptor");
    EXPECT_STREQ(e.what(), "[imrl.loader.bad_descriptor] plugin '<linked in>' has a bad descriptor: version is empty");
    EXPECT_EQ(e.plugin_id(), "test/linked-v1");
  }
}

TEST(Descriptor, FromDescriptorChecksTheAbiToo) {
  imrl::plugin_descriptor d = valid_descriptor();
  d.abi_major = IMRL_ABI_MAJOR + 1;
  try {
    static_cast<void>(loaded_plugin::from_descriptor(d, "linked/test"));
    FAIL() << "a descriptor of another ABI was accepted";
  } catch (const load_error& e) {
    EXPECT_EQ(e.id(), "loader.abi_mismatch");
  }
}

TEST(Descriptor, NamesTheFirstBadTopLevelField) {
  imrl::plugin_descriptor d = valid_descriptor();
  d.kind = static_cast<imrl::plugin_kind>(0);
  EXPECT_EQ(imrl::runtime::descriptor_problem(d),
            "kind 0 is not environment (1), learner (2), motivation (3) or representation (4)");
  d = valid_descriptor();
  d.id = "test/linked";
  EXPECT_EQ(imrl::runtime::descriptor_problem(d),
            "id 'test/linked' is not of the form namespace/name-vN (lowercase letters, digits, '-' and '_')");
  d = valid_descriptor();
  d.id = nullptr;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d),
            "id '' is not of the form namespace/name-vN (lowercase letters, digits, '-' and '_')");
  d = valid_descriptor();
  d.version = nullptr;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "version is empty");
  d = valid_descriptor();
  d.summary = "";
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "summary is empty");
  d.summary = "first line\nsecond line";
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "summary is more than one line");
}

TEST(Descriptor, RequiresExactlyTheFactoryOfItsKind) {
  imrl::plugin_descriptor d = valid_descriptor();
  d.make_environment = nullptr;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "kind is environment but make_environment is not set");
  d = valid_descriptor();
  d.make_motivation = [](const nlohmann::json&, const imrl::motivation_context&) -> std::unique_ptr<imrl::motivation> {
    return nullptr;
  };
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "kind is environment but make_motivation is also set");
}

TEST(Descriptor, ChecksWhatItReadsAndYieldsAndTheRepresentationKind) {
  imrl::plugin_descriptor d = valid_descriptor();
  d.reads = 8;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "reads has bits 0x8, which name no observation part (state_ids 1, "
                                                  "dense_features 2, sparse_features 4)");
  d = valid_descriptor();
  d.yields = imrl::observation_parts::state_ids | 16U;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "yields has bits 0x10, which name no observation part (state_ids "
                                                  "1, dense_features 2, sparse_features 4)");
  d = valid_descriptor();
  d.yields = imrl::observation_parts::none;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "kind is environment but yields is empty: it must yield state ids, "
                                                  "dense features or sparse features");

  d = valid_descriptor();
  d.kind = imrl::plugin_kind::representation;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "kind is representation but make_environment is also set");
  d.make_environment = nullptr;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "kind is representation but make_representation is not set");
  d.make_representation = [](const nlohmann::json&,
                             const imrl::representation_context&) -> std::unique_ptr<imrl::representation> {
    return nullptr;
  };
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), std::nullopt);
  d.abi_minor = 0;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d),
            "kind is representation, which ABI 1.0 does not have (representations came with ABI 1.1)");
}

TEST(Descriptor, RefusesEmptyCapabilities) {
  const std::array<const char*, 2> provides{"test.walls/1", ""};
  const std::array<const char*, 1> needs{nullptr};
  imrl::plugin_descriptor d = valid_descriptor();
  d.provides = provides;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "provides entry #2 is empty");
  d = valid_descriptor();
  d.needs = needs;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "needs entry #1 is empty");
}

TEST(Descriptor, RefusesUnnamedAndRepeatedParameters) {
  const std::array unnamed{imrl::param_spec{"size", imrl::param_type::integer, "3"},
                           imrl::param_spec{"", imrl::param_type::real, "0"}};
  const std::array repeated{imrl::param_spec{"size", imrl::param_type::integer, "3"},
                            imrl::param_spec{"size", imrl::param_type::real, "0"}};
  imrl::plugin_descriptor d = valid_descriptor();
  d.params = unnamed;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "parameter #2 has no name");
  d.params = repeated;
  EXPECT_EQ(imrl::runtime::descriptor_problem(d), "parameter 'size' is declared twice");
}

TEST(Descriptor, ChecksEachDefaultAgainstItsOwnSchema) {
  using imrl::param_spec;
  using imrl::param_type;
  using imrl::unbounded;
  EXPECT_EQ(problem_with_param({"a", static_cast<param_type>(9), "0"}), "parameter 'a': unknown type 9");
  EXPECT_EQ(problem_with_param({"a", param_type::real, "0.5", 1, 0}), "parameter 'a': empty range [1, 0]");
  EXPECT_EQ(problem_with_param({"a", param_type::real, nullptr}), "parameter 'a': no default");
  EXPECT_EQ(problem_with_param({"a", param_type::real, ""}), "parameter 'a': no default");
  EXPECT_EQ(problem_with_param({"a", param_type::real, "0.1.2"}), "parameter 'a': default '0.1.2' is not valid JSON");
  EXPECT_EQ(problem_with_param({"a", param_type::real, "\"x\""}), "parameter 'a': default \"x\" is not a number");
  EXPECT_EQ(problem_with_param({"a", param_type::integer, "true"}), "parameter 'a': default true is not an integer");
  EXPECT_EQ(problem_with_param({"a", param_type::real, "1.5", 0, 1}), "parameter 'a': default 1.5 is outside [0, 1]");
  EXPECT_EQ(problem_with_param({"a", param_type::integer, "-1", 0, unbounded}),
            "parameter 'a': default -1 is outside [0, inf]");
  EXPECT_EQ(problem_with_param({"a", param_type::boolean, "1"}), "parameter 'a': default 1 is not true or false");
  EXPECT_EQ(problem_with_param({"a", param_type::string, "3"}), "parameter 'a': default 3 is not a string");
  EXPECT_EQ(problem_with_param({"a", param_type::string, "\"fancy\"", -unbounded, unbounded, "plain|noisy"}),
            "parameter 'a': default \"fancy\" is not one of plain|noisy");
  EXPECT_EQ(problem_with_param({"a", param_type::array, "{}"}), "parameter 'a': default {} is not an array");
}

TEST(Descriptor, AcceptsDefaultsOnTheEdgeOfTheirSchema) {
  using imrl::param_type;
  using imrl::unbounded;
  EXPECT_EQ(problem_with_param({"a", param_type::real, "0", 0, 1}), std::nullopt);
  EXPECT_EQ(problem_with_param({"a", param_type::real, "1", 0, 1}), std::nullopt);
  EXPECT_EQ(problem_with_param({"a", param_type::integer, "7", 7, 7}), std::nullopt);
  EXPECT_EQ(problem_with_param({"a", param_type::string, "\"plain\"", -unbounded, unbounded, "plain|noisy"}),
            std::nullopt);
  EXPECT_EQ(problem_with_param({"a", param_type::string, "\"noisy\"", -unbounded, unbounded, "plain|noisy"}),
            std::nullopt);
  EXPECT_EQ(problem_with_param({"a", param_type::string, "\"anything\""}), std::nullopt);
  EXPECT_EQ(problem_with_param({"a", param_type::array, "[1, 2]"}), std::nullopt);
  EXPECT_EQ(problem_with_param({"a", param_type::boolean, "false"}), std::nullopt);
}

} // namespace
