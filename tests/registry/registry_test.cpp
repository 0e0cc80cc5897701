#include <imrl/registry/registry.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using imrl::registry::entry_status;
using imrl::registry::registry;

/// Sets IMRL_PLUGIN_PATH for one scope and restores what was there before.
class plugin_path_variable {
public:
  explicit plugin_path_variable(const char* value) {
    if (const char* old = std::getenv("IMRL_PLUGIN_PATH")) previous_ = old;
    if (value != nullptr) setenv("IMRL_PLUGIN_PATH", value, 1);
    else unsetenv("IMRL_PLUGIN_PATH");
  }
  ~plugin_path_variable() {
    if (previous_) setenv("IMRL_PLUGIN_PATH", previous_->c_str(), 1);
    else unsetenv("IMRL_PLUGIN_PATH");
  }
  plugin_path_variable(const plugin_path_variable&) = delete;
  plugin_path_variable& operator=(const plugin_path_variable&) = delete;

private:
  std::optional<std::string> previous_;
};

TEST(DefaultSearchPath, IsTheBuiltinFolderThenThePluginPathVariable) {
  const fs::path builtin = "lib/imrl/plugins";
  {
    const plugin_path_variable variable("first/dir::second:");
    EXPECT_EQ(registry::default_search_path(builtin), (std::vector<fs::path>{builtin, "first/dir", "second"}));
  }
  {
    const plugin_path_variable variable(":only::");
    EXPECT_EQ(registry::default_search_path(builtin), (std::vector<fs::path>{builtin, "only"}));
  }
  {
    const plugin_path_variable variable("");
    EXPECT_EQ(registry::default_search_path(builtin), std::vector<fs::path>{builtin});
  }
  {
    const plugin_path_variable variable(nullptr);
    EXPECT_EQ(registry::default_search_path(builtin), std::vector<fs::path>{builtin});
  }
}

TEST(ClosestMatch, SuggestsANearMissOnly) {
  using imrl::registry::closest_match;
  const std::vector<std::string> ids{"imrl/playworld-v1", "imrl/gridworld-v1", "imrl/q-learning-v1"};
  EXPECT_EQ(closest_match("imrl/gridwrld-v1", ids), "imrl/gridworld-v1");
  EXPECT_EQ(closest_match("imrl/q_learning-v1", ids), "imrl/q-learning-v1");
  EXPECT_EQ(closest_match("imrl/gridworld-v2", ids), "imrl/gridworld-v1");
  EXPECT_EQ(closest_match("imrl/options-v1", ids), std::nullopt);
  EXPECT_EQ(closest_match("imrl/gridworld-v1", {}), std::nullopt);
  // Ties go to the earliest candidate.
  EXPECT_EQ(closest_match("test/ab-v1", {"test/ac-v1", "test/ad-v1"}), "test/ac-v1");
  // A one-letter word is never "close" to another one-letter word.
  EXPECT_EQ(closest_match("a", {"b"}), std::nullopt);
}

class Registry : public ::testing::Test {
protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "imrl-registry-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    root_ = pattern;
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path folder(const std::string& name) const {
    fs::create_directories(root_ / name);
    return root_ / name;
  }
  static fs::path install(const char* fixture, const fs::path& dir, const std::string& name) {
    fs::copy_file(fixture, dir / name);
    return dir / name;
  }
  static fs::path write_text(const fs::path& dir, const std::string& name) {
    std::ofstream(dir / name) << "Notes on the experiments, kept in a file whose name only looks like a library.\n";
    return dir / name;
  }
  static std::string not_a_library(const fs::path& file) {
    return "[imrl.loader.not_a_library] cannot load '" + file.string() + "' as a shared library: invalid ELF header";
  }

  fs::path root_;
};

TEST_F(Registry, ScansFoldersInOrderAndFilesByNameWithinEach) {
  const fs::path x = folder("x"), y = folder("y");
  const fs::path zeta = install(FIXTURE_BETA, x, "zeta.so");
  const fs::path eta = install(FIXTURE_ALPHA, x, "eta.so");
  const fs::path a = install(FIXTURE_GAMMA_BROKEN, y, "a.so");
  registry plugins({x, y});
  const auto entries = plugins.scan();
  ASSERT_EQ(entries.size(), 3U);
  EXPECT_EQ(entries[0].path, eta);
  EXPECT_EQ(entries[0].id, "test/alpha-v1");
  EXPECT_EQ(entries[0].status, entry_status::ok);
  EXPECT_EQ(entries[1].path, zeta);
  EXPECT_EQ(entries[1].id, "test/beta-v1");
  EXPECT_EQ(entries[1].status, entry_status::ok);
  EXPECT_EQ(entries[2].path, a);
  EXPECT_EQ(entries[2].status, entry_status::broken);
}

TEST_F(Registry, SkipsMissingFoldersAndWhatIsNotALibraryFile) {
  const fs::path x = folder("x");
  const fs::path alpha = install(FIXTURE_ALPHA, x, "alpha.so");
  write_text(x, "readme.txt");
  install(FIXTURE_BETA, folder("x/nested"), "beta.so");
  folder("x/folder.so");
  registry plugins({root_ / "missing", x});
  const auto entries = plugins.scan();
  ASSERT_EQ(entries.size(), 1U);
  EXPECT_EQ(entries[0].path, alpha);
  EXPECT_EQ(entries[0].status, entry_status::ok);
}

TEST_F(Registry, ListsBrokenFilesWithTheirReasonsBesideTheGoodOnes) {
  const fs::path x = folder("x");
  const fs::path alpha = install(FIXTURE_ALPHA, x, "alpha.so");
  const fs::path gamma = install(FIXTURE_GAMMA_BROKEN, x, "gamma.so");
  const fs::path notes = write_text(x, "notes.so");
  registry plugins({x});
  const auto entries = plugins.scan();
  ASSERT_EQ(entries.size(), 3U);
  EXPECT_EQ(entries[0].status, entry_status::ok);
  EXPECT_EQ(entries[0].error, "");
  ASSERT_NE(entries[0].plugin, nullptr);
  EXPECT_EQ(entries[0].plugin->path(), alpha);

  EXPECT_EQ(entries[1].path, gamma);
  EXPECT_EQ(entries[1].status, entry_status::broken);
  EXPECT_EQ(entries[1].id, "test/gamma-v1");
  EXPECT_EQ(entries[1].error, "[imrl.loader.bad_descriptor] plugin '" + gamma.string() +
                                  "' has a bad descriptor: summary is empty");
  EXPECT_EQ(entries[1].plugin, nullptr);

  EXPECT_EQ(entries[2].path, notes);
  EXPECT_EQ(entries[2].status, entry_status::broken);
  EXPECT_EQ(entries[2].id, "");
  EXPECT_EQ(entries[2].error, not_a_library(notes));

  EXPECT_EQ(plugins.resolve("test/alpha-v1"), entries[0].plugin);
}

TEST_F(Registry, ALaterLibraryWithAnEarlierId) {
  const fs::path x = folder("x"), y = folder("y");
  const fs::path first = install(FIXTURE_ALPHA, x, "alpha.so");
  const fs::path again = install(FIXTURE_ALPHA_AGAIN, y, "alpha.so");
  const fs::path same_folder = install(FIXTURE_ALPHA_AGAIN, x, "other.so");
  registry plugins({x, y});
  const auto entries = plugins.scan();
  ASSERT_EQ(entries.size(), 3U);
  EXPECT_EQ(entries[0].status, entry_status::ok);
  for (std::size_t i : {1U, 2U}) {
    EXPECT_EQ(entries[i].status, entry_status::broken);
    EXPECT_EQ(entries[i].id, "test/alpha-v1");
    EXPECT_EQ(entries[i].error, "duplicate id test/alpha-v1: already provided by " + first.string());
    EXPECT_EQ(entries[i].plugin, nullptr);
  }
  EXPECT_EQ(entries[1].path, same_folder);
  EXPECT_EQ(entries[2].path, again);
  const auto resolved = plugins.resolve("test/alpha-v1");
  EXPECT_EQ(resolved->path(), first);
  EXPECT_STREQ(resolved->descriptor().version, "1.0.0");
}

TEST_F(Registry, ResolvesAnIdDeclaredOnlyByABrokenLibraryToItsReason) {
  const fs::path x = folder("x");
  const fs::path gamma = install(FIXTURE_GAMMA_BROKEN, x, "gamma.so");
  registry plugins({x});
  try {
    static_cast<void>(plugins.resolve("test/gamma-v1"));
    FAIL() << "a broken plugin resolved";
  } catch (const imrl::runtime::user_error& e) {
    EXPECT_EQ(e.id(), "registry.broken");
    EXPECT_EQ(std::string(e.what()), "[imrl.registry.broken] plugin test/gamma-v1 is broken: "
                                     "[imrl.loader.bad_descriptor] plugin '" +
                                         gamma.string() + "' has a bad descriptor: summary is empty");
  }
}

std::string unknown_id_message(imrl::registry::registry& plugins, std::string_view id) {
  try {
    static_cast<void>(plugins.resolve(id));
  } catch (const imrl::runtime::user_error& e) {
    EXPECT_EQ(e.id(), "registry.unknown_id");
    return e.what();
  }
  ADD_FAILURE() << id << " resolved";
  return {};
}

TEST_F(Registry, NamesTheSearchPathAndTheNearestIdForAnUnknownOne) {
  const fs::path x = folder("x"), y = folder("y");
  install(FIXTURE_ALPHA, x, "alpha.so");
  install(FIXTURE_BETA, y, "beta.so");
  registry plugins({x, y});
  const std::string dirs = x.string() + ", " + y.string();
  EXPECT_EQ(unknown_id_message(plugins, "test/alpah-v1"),
            "[imrl.registry.unknown_id] no plugin with id 'test/alpah-v1' in the search path (" + dirs +
                "); did you mean 'test/alpha-v1'?");
  EXPECT_EQ(unknown_id_message(plugins, "imrl/playworld-v1"),
            "[imrl.registry.unknown_id] no plugin with id 'imrl/playworld-v1' in the search path (" + dirs + ")");
}

TEST_F(Registry, AnUnknownIdMentionsLibrariesThatCouldNotBeRead) {
  const fs::path x = folder("x");
  install(FIXTURE_ALPHA, x, "alpha.so");
  write_text(x, "notes.so");
  registry plugins({x});
  EXPECT_EQ(unknown_id_message(plugins, "test/alpha-v2"),
            "[imrl.registry.unknown_id] no plugin with id 'test/alpha-v2' in the search path (" + x.string() +
                "); did you mean 'test/alpha-v1'? (1 library there could not be read: `imrl plugins` says why)");
  registry nothing({});
  EXPECT_EQ(unknown_id_message(nothing, "test/alpha-v1"),
            "[imrl.registry.unknown_id] no plugin with id 'test/alpha-v1' in the search path (empty)");
}

TEST_F(Registry, ScansOnceAndKeepsTheEntries) {
  const fs::path x = folder("x");
  install(FIXTURE_ALPHA, x, "alpha.so");
  registry plugins({x});
  const auto first = plugins.scan();
  install(FIXTURE_BETA, x, "beta.so");
  const auto second = plugins.scan();
  ASSERT_EQ(second.size(), 1U);
  EXPECT_EQ(second[0].plugin, first[0].plugin);
}

TEST_F(Registry, AppendedFoldersComeAfterAndAreScannedWhenTheCacheExists) {
  const fs::path x = folder("x"), y = folder("y");
  install(FIXTURE_ALPHA, x, "alpha.so");
  const fs::path beta = install(FIXTURE_BETA, y, "beta.so");
  registry plugins({x});
  ASSERT_EQ(plugins.scan().size(), 1U);
  plugins.append_search_path({y, x / "."});
  EXPECT_EQ(plugins.search_path(), (std::vector<fs::path>{x, y}));
  const auto entries = plugins.scan();
  ASSERT_EQ(entries.size(), 2U);
  EXPECT_EQ(entries[1].path, beta);
  EXPECT_EQ(plugins.resolve("test/beta-v1"), entries[1].plugin);
}

TEST_F(Registry, AppendedFoldersBeforeTheFirstScanAreSearchedToo) {
  const fs::path x = folder("x"), y = folder("y");
  install(FIXTURE_BETA, y, "beta.so");
  registry plugins({x});
  plugins.append_search_path({y});
  EXPECT_EQ(plugins.resolve("test/beta-v1")->id(), "test/beta-v1");
}

TEST_F(Registry, WritesEntriesAsJson) {
  const fs::path x = folder("x");
  const fs::path alpha = install(FIXTURE_ALPHA, x, "alpha.so");
  const fs::path beta = install(FIXTURE_BETA, x, "beta.so");
  const fs::path gamma = install(FIXTURE_GAMMA_BROKEN, x, "gamma.so");
  const fs::path notes = write_text(x, "notes.so");
  registry plugins({x});
  const auto expected = nlohmann::json::array({
      {{"id", "test/alpha-v1"}, {"kind", "environment"}, {"version", "1.0.0"},
       {"summary", "A world where nothing moves"}, {"path", alpha.string()}, {"status", "ok"},
       {"provides", {"test.still/1"}}, {"needs", nlohmann::json::array()},
       {"yields", {"state_ids", "dense_features"}}},
      {{"id", "test/beta-v1"}, {"kind", "motivation"}, {"version", "0.3.0"}, {"summary", "Pays the same every step"},
       {"path", beta.string()}, {"status", "ok"}, {"provides", nlohmann::json::array()}, {"needs", {"test.still/1"}},
       {"reads", {"state_ids"}}},
      {{"id", "test/gamma-v1"}, {"path", gamma.string()}, {"status", "broken"},
       {"error", "[imrl.loader.bad_descriptor] plugin '" + gamma.string() + "' has a bad descriptor: summary is empty"}},
      {{"id", nullptr}, {"path", notes.string()}, {"status", "broken"}, {"error", not_a_library(notes)}},
  });
  EXPECT_EQ(imrl::registry::to_json(plugins.scan()), expected);
}

TEST_F(Registry, FormatsAnAlignedTableWithTheBrokenFilesAfter) {
  const fs::path x = folder("x");
  const fs::path alpha = install(FIXTURE_ALPHA, x, "alpha.so");
  const fs::path beta = install(FIXTURE_BETA, x, "beta.so");
  const fs::path notes = write_text(x, "notes.so");
  registry plugins({x});
  EXPECT_EQ(imrl::registry::format_table(plugins.scan()),
            "ID             KIND         VERSION  SUMMARY                      PATH\n"
            "test/alpha-v1  environment  1.0.0    A world where nothing moves  " + alpha.string() + "\n"
            "test/beta-v1   motivation   0.3.0    Pays the same every step     " + beta.string() + "\n"
            "\n"
            "broken:\n"
            "  " + notes.string() + ": " + not_a_library(notes) + "\n");
}

TEST_F(Registry, FormatsTheParametersOfAPlugin) {
  const fs::path x = folder("x");
  install(FIXTURE_ALPHA, x, "alpha.so");
  install(FIXTURE_BETA, x, "beta.so");
  registry plugins({x});
  EXPECT_EQ(imrl::registry::format_parameters(plugins.resolve("test/alpha-v1")->descriptor()),
            "test/alpha-v1  environment  1.0.0  A world where nothing moves\n"
            "provides: test.still/1\n"
            "needs: nothing\n"
            "yields: state_ids, dense_features\n"
            "\n"
            "NAME    TYPE     DEFAULT   RANGE          UNIT   DESCRIPTION\n"
            "size    integer  4         [1, 64]        cells  side of the square\n"
            "goal    string   \"corner\"  corner|centre         where the goal is\n"
            "reward  real     1.5       >= 0                  reward at the goal\n");
  EXPECT_EQ(imrl::registry::format_parameters(plugins.resolve("test/beta-v1")->descriptor()),
            "test/beta-v1  motivation  0.3.0  Pays the same every step\n"
            "provides: nothing\n"
            "needs: test.still/1\n"
            "reads: state_ids\n"
            "\n"
            "NAME   TYPE  DEFAULT  RANGE  UNIT  DESCRIPTION\n"
            "bonus  real  0.5                   the reward of every step\n");
}

TEST(FormatParameters, SaysWhenThereAreNone) {
  imrl::plugin_descriptor d;
  d.kind = imrl::plugin_kind::learner;
  d.id = "test/plain-v1";
  d.version = "1.0.0";
  d.summary = "Nothing to set";
  EXPECT_EQ(imrl::registry::format_parameters(d),
            "test/plain-v1  learner  1.0.0  Nothing to set\nprovides: nothing\nneeds: nothing\nreads: state_ids\n\nno "
            "parameters\n");
  d.kind = imrl::plugin_kind::representation;
  d.reads = imrl::observation_parts::dense_features;
  d.yields = imrl::observation_parts::state_ids | imrl::observation_parts::sparse_features;
  EXPECT_EQ(imrl::registry::format_parameters(d), "test/plain-v1  representation  1.0.0  Nothing to set\nprovides: "
                                                  "nothing\nneeds: nothing\nreads: dense_features\nyields: "
                                                  "state_ids, sparse_features\n\nno parameters\n");
}

TEST(FormatParameters, ListsALongChoiceBelowTheTableWrapped) {
  static constexpr imrl::param_spec params[] = {
      {.name = "world",
       .type = imrl::param_type::string,
       .default_json = "\"first-choice\"",
       .choices = "first-choice|second-choice|third-choice|fourth-choice|fifth-choice|sixth-choice|seventh-choice|"
                  "eighth-choice",
       .description = "which world"},
  };
  imrl::plugin_descriptor d;
  d.kind = imrl::plugin_kind::learner;
  d.id = "test/many-v1";
  d.version = "1.0.0";
  d.summary = "Many worlds";
  d.params = params;
  EXPECT_EQ(imrl::registry::format_parameters(d),
            "test/many-v1  learner  1.0.0  Many worlds\nprovides: nothing\nneeds: nothing\nreads: state_ids\n\n"
            "NAME   TYPE    DEFAULT         RANGE            UNIT  DESCRIPTION\n"
            "world  string  \"first-choice\"  one of 8, below        which world\n"
            "\nworld is one of:\n"
            "  first-choice, second-choice, third-choice, fourth-choice, fifth-choice, sixth-choice,\n"
            "  seventh-choice, eighth-choice\n");
}

TEST(EntryStatus, ReadsAsOkOrBroken) {
  EXPECT_EQ(imrl::registry::to_string(entry_status::ok), "ok");
  EXPECT_EQ(imrl::registry::to_string(entry_status::broken), "broken");
}

} // namespace
