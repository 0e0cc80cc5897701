// The conformance suite on its fixture plugins: the good ones pass every check, and each broken
// one fails exactly the checks it breaks, with messages that say what was expected, what happened
// and the probable cause.
#include <imrl/conformance/suite.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace {

using namespace imrl::conformance;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

fs::path fixture(const std::string& name) { return fs::path(FIXTURE_DIR) / (name + ".so"); }

/// Generous limits: the machine running the tests may be busy; the hang test sets its own.
options test_options_with(std::vector<fs::path> environments = {}, std::chrono::milliseconds limit = 60s) {
  options o;
  o.time_limit = limit;
  o.environment_path = std::move(environments);
  return o;
}

std::set<std::string> named(const plugin_report& r, verdict v) {
  std::set<std::string> names;
  for (const check_result& c : r.checks)
    if (c.result == v) names.insert(c.name);
  return names;
}

const check_result& result_of(const plugin_report& r, const std::string& name) {
  const auto it = std::find_if(r.checks.begin(), r.checks.end(), [&](const check_result& c) { return c.name == name; });
  if (it == r.checks.end()) throw std::runtime_error("no result for " + name);
  return *it;
}

struct failure {
  std::string check;
  std::vector<std::string> says; ///< each must appear in what was expected, what happened or the cause
};

/// Runs the whole suite on `name` and expects exactly `failures`, and `skips` among the skipped.
plugin_report expect_failures(const std::string& name, const std::vector<failure>& failures,
                              const std::set<std::string>& skips = {}, const options& opts = test_options_with()) {
  const plugin_report report = check_plugin(fixture(name), opts);
  std::set<std::string> wanted;
  for (const failure& f : failures)
    wanted.insert(f.check);
  EXPECT_EQ(named(report, verdict::fail), wanted) << format_report(report);
  const std::set<std::string> skipped = named(report, verdict::skip);
  for (const std::string& s : skips)
    EXPECT_TRUE(skipped.contains(s)) << s << " should be skipped\n" << format_report(report);
  for (const failure& f : failures) {
    if (!wanted.contains(f.check) || !named(report, verdict::fail).contains(f.check)) continue;
    const check_result& c = result_of(report, f.check);
    EXPECT_FALSE(c.expected.empty() || c.actual.empty() || c.cause.empty()) << format_report(report);
    const std::string text = c.expected + "\n" + c.actual + "\n" + c.cause;
    for (const std::string& part : f.says)
      EXPECT_NE(text.find(part), std::string::npos) << f.check << " should say \"" << part << "\":\n" << text;
  }
  return report;
}

/// Runs the whole suite on `name` and expects no failure, and exactly `skips` skipped.
void expect_all_pass(const std::string& name, imrl::plugin_kind kind, const options& opts = test_options_with(),
                     const std::set<std::string>& skips = {}) {
  const plugin_report report = check_plugin(fixture(name), opts);
  EXPECT_TRUE(report.passed()) << format_report(report);
  EXPECT_EQ(named(report, verdict::skip), skips) << format_report(report);
  EXPECT_EQ(report.kind, kind);
  EXPECT_EQ(report.checks.size(), checks_for(kind).size());
}

TEST(Catalogue, HasTheChecksOfEveryKindAndOfEachKind) {
  std::set<std::string> names;
  for (const check_info& c : catalogue())
    EXPECT_TRUE(names.insert(std::string(c.name)).second) << c.name;
  // 10 checks for every plugin, then 9 of environments, 5 of motivation signals, 5 of learners, 4
  // of representations.
  EXPECT_EQ(catalogue().size(), 33U);
  EXPECT_EQ(checks_for(imrl::plugin_kind::environment).size(), 19U);
  EXPECT_EQ(checks_for(imrl::plugin_kind::motivation).size(), 15U);
  EXPECT_EQ(checks_for(imrl::plugin_kind::learner).size(), 15U);
  EXPECT_EQ(checks_for(imrl::plugin_kind::representation).size(), 14U);
  EXPECT_EQ(catalogue().front().name, "plugin.load");
  EXPECT_THROW(static_cast<void>(run_check(fixture("good_world"), "environment.speed")), std::invalid_argument);
}

TEST(GoodPlugins, TheCheckWorldPassesEverything) { expect_all_pass("good_world", imrl::plugin_kind::environment); }

TEST(GoodPlugins, AWorldWithUnvisitedStatesPassesEverything) {
  expect_all_pass("wide_world", imrl::plugin_kind::environment);
}

TEST(GoodPlugins, ALayerThatLearnsPassesEverything) {
  expect_all_pass("good_layer", imrl::plugin_kind::representation);
}

TEST(BrokenPlugins, EachBrokenLayerFailsExactlyTheCheckItBreaks) {
  expect_failures("moody_layer", {{"representation.determinism", {"encoded as", "seed"}}},
                  {"representation.frozen", "representation.reset", "lifecycle.independent", "lifecycle.threads"});
  expect_failures("spilling_layer", {{"representation.bounds", {"state 11 is outside [0, 11)", "too narrow"}}});
  expect_failures("thawing_layer", {{"representation.frozen", {"interleaved", "evaluation would change training"}}});
  expect_failures("lazy_reset_layer", {{"representation.reset", {"after reset(), observation", "does not clear"}}});
}

TEST(GoodPlugins, ASignalWithEveryKindOfParameterPassesEverything) {
  expect_all_pass("good_signal", imrl::plugin_kind::motivation);
}

TEST(GoodPlugins, ASignalThatRefusesAWorldWithoutEventsWithAReasonPassesEverything) {
  expect_all_pass("picky_signal", imrl::plugin_kind::motivation);
}

TEST(GoodPlugins, ALearnerWithAPredictorPassesEverythingInEveryWorld) {
  expect_all_pass("good_learner", imrl::plugin_kind::learner, test_options_with({WORLDS_DIR}));
}

TEST(GoodPlugins, ALearnerThatNeedsACapabilityIsCheckedInAWorldThatProvidesIt) {
  expect_all_pass("wide_learner", imrl::plugin_kind::learner, test_options_with({WORLDS_DIR}), {"learner.predictor"});
}

TEST(GoodPlugins, ALearnerWhoseNeedsNoWorldMeetsIsSkippedSayingWhat) {
  const plugin_report report = check_plugin(fixture("wide_learner"), test_options_with());
  EXPECT_TRUE(report.passed()) << format_report(report);
  EXPECT_EQ(result_of(report, "learner.actions").result, verdict::skip);
  EXPECT_NE(result_of(report, "learner.actions").cause.find("the learner needs fixture.wide-states/1"),
            std::string::npos)
      << format_report(report);
}

TEST(Load, AFileThatIsNotALibraryFailsToLoadAndTheRestIsSkipped) {
  const fs::path file = fs::temp_directory_path() / ("imrl-conformance-text-" + std::to_string(::getpid()) + ".so");
  std::ofstream(file) << "not a library\n";
  const plugin_report report = check_plugin(file, test_options_with());
  fs::remove(file);
  EXPECT_FALSE(report.passed());
  EXPECT_FALSE(report.kind.has_value());
  EXPECT_EQ(named(report, verdict::fail), std::set<std::string>{"plugin.load"});
  EXPECT_NE(report.checks.front().actual.find("the dynamic linker refuses it"), std::string::npos)
      << report.checks.front().actual;
  // The checks of every kind are listed as skipped; those of a kind cannot be, the kind is unknown.
  EXPECT_EQ(report.checks.size(), 10U);
  EXPECT_EQ(named(report, verdict::skip).size(), 9U);
}

TEST(Broken, AnIdWithCapitalsFailsTheIdCheckAndTheLoaderRefusesTheRest) {
  const plugin_report report =
      expect_failures("bad_id_world", {{"plugin.id", {"'Fixture/BadId' has the character 'F'", "namespace/name-vN"}}},
                      {"params.rejected", "lifecycle.leak", "environment.rewards"});
  EXPECT_NE(result_of(report, "lifecycle.leak").cause.find("the host's loader refuses the plugin"), std::string::npos);
}

TEST(Broken, ASloppyDescriptorFailsTheDescriptorCheck) {
  expect_failures(
      "sloppy_world",
      {{"plugin.descriptor", {"version '1.0' is not a semantic version", "parameter 'noise' has no description"}}});
}

TEST(Broken, ARefusalThatDoesNotNameTheActionFailsTheInvalidActionCheck) {
  expect_failures("terse_world",
                  {{"environment.invalid_action",
                    {R"(step(-1) threw std::invalid_argument saying "bad action", which does not name the value -1)",
                     "naming the action"}}});
}

TEST(Broken, ALibraryBuiltWithDefaultVisibilityFailsTheExportsCheck) {
  expect_failures("visible_world",
                  {{"plugin.exports", {"visible_world_scale(double)", "exports only imrl_plugin_entry"}}});
}

TEST(Broken, ABoundTheCodeCannotHandleFailsTheBoundsCheck) {
  expect_failures("table_world",
                  {{"params.bounds", {R"(with {"cells":1000000000000} the factory threw std::out_of_range)"}}});
}

TEST(Broken, AnArrayReadWithoutChecksFailsTheRejectionCheck) {
  expect_failures("array_signal", {{"params.rejected",
                                    {R"(with {"weights":[null]} the factory threw nlohmann::)", "detail::type_error",
                                     "std::invalid_argument"}}});
}

TEST(Broken, ALeakOfAKilobyteAnObjectFailsTheLeakCheck) {
  const plugin_report report =
      expect_failures("leaky_signal", {{"lifecycle.leak", {"memory in use grew by", "over 100 cycles", "destructor"}}});
  // 128 doubles a cycle: 1024 bytes, and glibc's 16-byte chunk header (none in AddressSanitizer's count).
  const std::string& actual = result_of(report, "lifecycle.leak").actual;
  EXPECT_TRUE(actual.find("about 1040 bytes a cycle") != std::string::npos ||
              actual.find("about 1024 bytes a cycle") != std::string::npos)
      << actual;
}

TEST(Broken, AStreamSharedBetweenObjectsFailsIndependenceAndThreads) {
  expect_failures("shared_stream_world",
                  {{"lifecycle.independent", {"a second object (seed 2) is used in turns", "share mutable state"}},
                   {"lifecycle.threads", {"but the same run alone gives", "race"}}});
}

TEST(Broken, AResetThatIgnoresItsSeedFailsDeterminism) {
  expect_failures(
      "random_start_world",
      {{"environment.determinism", {"seed 7", "randomness that does not come from the seed given to reset()"}}},
      {"lifecycle.independent", "lifecycle.threads"});
}

TEST(Broken, AnObservationOutsideItsBoundsFailsTheObservationCheck) {
  expect_failures("edge_world",
                  {{"environment.observations", {"feature 'position' = 1.1, outside its declared [0, 1] (state 11)"}}});
}

TEST(Broken, AnEventOutsideTheCatalogueFailsTheEventCheck) {
  expect_failures("stray_event_world",
                  {{"environment.events", {"reports events #5, but the catalogue has 2 (ids 0 to 1)"}}});
}

TEST(Broken, ANonFiniteRewardFailsTheRewardCheck) {
  expect_failures("nan_reward_world", {{"environment.rewards", {"step 49 gives reward nan", "finite"}}});
}

TEST(Broken, SeedsThatAllStartAlikeFailTheSeedingCheck) {
  expect_failures("fixed_seed_world", {{"environment.seeding", {"16 different seeds all give the same start"}}});
}

TEST(Broken, ACrashOnAnInvalidActionFailsThatCheckNamingTheSignal) {
  const plugin_report report = expect_failures("crash_world", {{"environment.invalid_action", {"in step(-1)"}}});
  // A sanitizer build ends the process itself, with its report, before the signal can.
  const std::string& actual = result_of(report, "environment.invalid_action").actual;
  EXPECT_TRUE(actual.find("killed by SIGSEGV (Segmentation fault) in step(-1)") != std::string::npos ||
              actual.find("stopped by") != std::string::npos)
      << actual;
}

TEST(Broken, AHangBeforeResetFailsThatCheckNamingTheTimeLimit) {
  options opts = test_options_with();
  opts.time_limit = 1500ms;
  opts.only = {"environment.step_before_reset", "environment.rewards"};
  const plugin_report report = expect_failures(
      "hang_world",
      {{"environment.step_before_reset",
        {"step() before reset() throws std::logic_error, within the check's 1.5 s",
         "still running after 1.5 s, in step(0) before any reset(); it was killed", "an endless loop"}}},
      {}, opts);
  EXPECT_EQ(result_of(report, "environment.rewards").result, verdict::pass);
}

TEST(Broken, AnEpisodeThatGoesOnAfterItsEndFailsTheEpisodeEndCheck) {
  expect_failures("sticky_world", {{"environment.episode_end", {"returned normally", "not enforced"}}});
}

TEST(Broken, AnInfiniteSurprisalFailsTheFiniteCheck) {
  expect_failures("infinite_signal", {{"motivation.finite", {"reward() returned inf at transition", "log(0)"}}});
}

TEST(Broken, NoiseFromEntropyFailsSignalDeterminism) {
  expect_failures("noisy_signal", {{"motivation.determinism", {"one gives", "motivation_context::seed"}}},
                  {"motivation.reset", "lifecycle.independent", "lifecycle.threads"});
}

TEST(Broken, AResetThatForgetsNothingFailsTheResetCheck) {
  expect_failures("lazy_reset_signal", {{"motivation.reset", {"after reset(), transition", "does not clear"}}});
}

TEST(Broken, ADivisionByTheCatalogueFailsInAWorldWithoutEvents) {
  expect_failures("share_signal", {{"motivation.no_event",
                                    {"created for a world with no events, reward() returned", "nan at transition 0"}}});
}

TEST(Broken, ANeedForAPredictorNeverAskedFailsThePredictorCheck) {
  expect_failures("deaf_signal",
                  {{"motivation.predictor", {"it asked nothing over 5000 transitions", "drop the need"}}});
}

TEST(Broken, AnActionPastTheLastFailsTheActionCheck) {
  expect_failures("stray_action_learner", {{"learner.actions", {"act() returned action 3, outside [0, 3)"}}});
}

TEST(Broken, APolicyDrawingFromTheLearnersStreamFailsTheEvaluationCheck) {
  expect_failures("peeking_learner",
                  {{"learner.evaluation", {"after an evaluation, training step", "the learner's random stream"}}});
}

TEST(Broken, ExplorationFromEntropyFailsLearnerDeterminism) {
  expect_failures("restless_learner", {{"learner.determinism", {"one chooses action", "learner_context::seed"}}},
                  {"learner.evaluation", "lifecycle.independent", "lifecycle.threads"});
}

TEST(Broken, AProbabilityAboveOneFailsTheLearnerPredictorCheck) {
  expect_failures("overconfident_learner", {{"learner.predictor", {"returned 1.5", "[0, 1]"}}});
}

TEST(Broken, ALearnerThatRefusesAWorldItClaimsFailsTheEnvironmentsCheck) {
  expect_failures("narrow_learner",
                  {{"learner.environments",
                    {"fixture/good-world-v1 and fixture/wide-world-v1", "with fixture/wide-world-v1",
                     "works in worlds of 12 states only, not 24"}}},
                  {}, test_options_with({WORLDS_DIR}));
}

TEST(Report, JsonHasEachCheckWithItsVerdictAndAFailuresTexts) {
  const plugin_report report = check_plugin(fixture("nan_reward_world"), test_options_with());
  const nlohmann::json j = to_json(report);
  EXPECT_EQ(j["id"], "fixture/nan-reward-world-v1");
  EXPECT_EQ(j["kind"], "environment");
  EXPECT_EQ(j["passed"], false);
  ASSERT_EQ(j["checks"].size(), 19U);
  for (const auto& c : j["checks"]) {
    EXPECT_FALSE(c["description"].get<std::string>().empty());
    if (c["name"] == "environment.rewards") {
      EXPECT_EQ(c["result"], "fail");
      EXPECT_TRUE(c.contains("expected") && c.contains("actual") && c.contains("cause")) << c.dump();
    } else {
      EXPECT_EQ(c["result"], "pass") << c.dump();
      EXPECT_FALSE(c.contains("expected")) << c.dump();
    }
  }
  const std::string text = format_report(report);
  EXPECT_NE(text.find("FAIL  environment.rewards"), std::string::npos) << text;
  EXPECT_NE(text.find("18 passed, 1 failed, 0 skipped"), std::string::npos) << text;
}

} // namespace
