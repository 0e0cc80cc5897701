// Runs the real `imrl` host on small manifests and checks what it writes.
#include "e2e_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace imrl::e2e_support;

// Everything but provenance.json (timestamps) and runs.csv (wall times), which must not depend on
// the number of threads or on the run; manifest.resolved.json also records the run directory.
const std::array<const char*, 6> deterministic_files{"episodes.csv", "intrinsic.csv.gz", "intrinsic_bins.json",
                                                     "evaluation.csv", "summary.json",     "learner.csv"};

nlohmann::json resolved_without_output(const fs::path& dir) {
  auto j = nlohmann::json::parse(read(dir / "manifest.resolved.json"));
  j.erase("output");
  return j;
}

TEST_F(e2e, RunWritesEveryFileWithTheContractColumns) {
  const auto r = host("run " + data("gridworld-small.json") + " --no-plot --jobs 2 --out '" + out("a").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : deterministic_files) EXPECT_TRUE(fs::exists(out("a") / f)) << f;
  EXPECT_TRUE(fs::exists(out("a") / "manifest.resolved.json"));
  EXPECT_TRUE(fs::exists(out("a") / "provenance.json"));
  EXPECT_TRUE(fs::exists(out("a") / "runs.csv"));

  auto first_line = [&](const char* f) {
    std::istringstream in(read(out("a") / f));
    std::string line;
    std::getline(in, line);
    return line;
  };
  EXPECT_EQ(first_line("evaluation.csv"), "variant,seed,step,event,steps,achieved,phase");
  EXPECT_EQ(first_line("intrinsic.csv.gz"), "variant,seed,step,event,reward,raw_0,phase");
  EXPECT_EQ(first_line("episodes.csv"), "variant,seed,episode,start_step,steps,return_ext,return_int,phase");
  EXPECT_EQ(first_line("runs.csv"), "variant,seed,status,reason,seconds");

  // 2 variants x 3 seeds x 12 evaluations x 2 events (goal, switch).
  const std::string eval = read(out("a") / "evaluation.csv");
  EXPECT_EQ(std::count(eval.begin(), eval.end(), '\n'), 1 + 2 * 3 * 12 * 2);
  EXPECT_NE(eval.find("\nbase,0,250,goal,"), std::string::npos);
  EXPECT_NE(eval.find("\nextrinsic-only,2,3000,switch,"), std::string::npos);

  const auto resolved = nlohmann::json::parse(read(out("a") / "manifest.resolved.json"));
  EXPECT_EQ(resolved.at("learner").at("params").at("alpha"), 0.1);
  EXPECT_TRUE(resolved.at("environment").at("params").contains("max_steps")) << "defaults are filled in";

  const auto summary = nlohmann::json::parse(read(out("a") / "summary.json"));
  EXPECT_EQ(summary.at("variants").at("base").at("runs"), 3);
  EXPECT_TRUE(summary.at("variants").at("extrinsic-only").at("events").contains("goal"));

  const auto provenance = nlohmann::json::parse(read(out("a") / "provenance.json"));
  EXPECT_EQ(provenance.at("root_seed"), 7);
  ASSERT_EQ(provenance.at("plugins").size(), 3U);
  EXPECT_EQ(provenance.at("plugins")[0].at("sha256").get<std::string>().size(), 64U);
}

TEST_F(e2e, TheOptionsLearnersReportGoesToTidyFilesAfterEveryEvaluationAndAtTheEnd) {
  const std::string manifest = std::string(IMRL_E2E_DATA) + "/../../../manifests/hierarchy.json";
  const auto r = host("run '" + manifest + "' --seeds 1 --set /steps=1100 --no-plot --out '" + out("h").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto lines = [&](const char* f) {
    std::istringstream in(read(out("h") / f));
    std::vector<std::string> all;
    for (std::string line; std::getline(in, line);)
      all.push_back(line);
    return all;
  };
  // 4 variants x 1 seed x (4 evaluations, at 250 .. 1,000, and the end, 1,100).
  const auto learner = lines("learner.csv");
  ASSERT_EQ(learner.size(), 1U + 4 * 5);
  EXPECT_EQ(learner[0], "variant,seed,step,decisions,episodes,option_count,steps,phase");
  EXPECT_EQ(learner[5].substr(0, 17), "intrinsic-reward-");
  EXPECT_NE(learner[5].find(",0,1100,"), std::string::npos) << learner[5];
  const auto options = lines("learner_options.csv");
  EXPECT_EQ(options.at(0), "variant,seed,step,calls,created_at_step,event,event_id,initiation_set_size,invocations,"
                           "model_updates,steps_executed,termination_states,phase");
  EXPECT_GT(options.size(), 1U);
  const auto calls = lines("learner_option_calls.csv");
  EXPECT_EQ(calls.at(0), "variant,seed,step,callee,caller,calls,phase");
  // Without options in the behaviour, the behaviour invokes none.
  for (const std::string& line : calls) {
    if (line.starts_with("no-behavior-options,") && line.find(",behavior,") != std::string::npos) {
      EXPECT_TRUE(line.ends_with(",behavior,0,main")) << line;
    }
  }
}

TEST_F(e2e, SameManifestTwiceAndAnyJobCountGiveIdenticalFiles) {
  ASSERT_EQ(host("run " + data("gridworld-small.json") + " --no-plot --jobs 1 --out '" + out("j1").string() + "'").status, 0);
  ASSERT_EQ(host("run " + data("gridworld-small.json") + " --no-plot --jobs 2 --out '" + out("j2").string() + "'").status, 0);
  ASSERT_EQ(host("run " + data("gridworld-small.json") + " --no-plot --jobs 2 --out '" + out("again").string() + "'").status, 0);
  for (const char* f : deterministic_files) {
    const std::string reference = read(out("j1") / f);
    EXPECT_FALSE(reference.empty()) << f;
    EXPECT_EQ(reference, read(out("j2") / f)) << f << " differs between --jobs 1 and --jobs 2";
    EXPECT_EQ(reference, read(out("again") / f)) << f << " differs between two identical runs";
  }
  EXPECT_EQ(resolved_without_output(out("j1")), resolved_without_output(out("j2")));
}

TEST_F(e2e, ASweepIsTheSameWhateverTheJobCountAndSharesEachSeedsRandomStreams) {
  const std::string sweep = data("gridworld-sweep.json");
  const auto validated = host("validate " + sweep);
  EXPECT_EQ(validated.status, 0) << validated.output;
  EXPECT_NE(validated.output.find("valid: 4 point(s) x 2 variant(s) swept = 8 variant(s) x 3 seed(s) = 24 run(s)"),
            std::string::npos)
      << validated.output;
  ASSERT_EQ(host("run " + sweep + " --no-plot --jobs 1 --out '" + out("j1").string() + "'").status, 0);
  ASSERT_EQ(host("run " + sweep + " --no-plot --jobs 2 --out '" + out("j2").string() + "'").status, 0);
  for (const char* f : deterministic_files)
    EXPECT_EQ(read(out("j1") / f), read(out("j2") / f)) << f << " differs between --jobs 1 and --jobs 2";
  const auto summary = nlohmann::json::parse(read(out("j1") / "summary.json"));
  const auto& point = summary.at("variants").at("fast,gamma=0.9,beta=0.5");
  EXPECT_EQ(point.at("over"), "fast");
  EXPECT_EQ(point.at("point").dump(), R"({"/learner/params/gamma":0.9,"/motivation/0/params/beta":0.5})");

  // The point with the base's own values runs exactly as the base of the same manifest without
  // a sweep: the same seeds' streams, whatever else the sweep holds.
  ASSERT_EQ(host("run " + data("gridworld-small.json") + " --no-plot --out '" + out("plain").string() + "'").status, 0);
  const auto rows_of = [](const std::string& csv, const std::string& prefix) {
    std::string rows;
    std::istringstream lines(csv);
    for (std::string line; std::getline(lines, line);)
      if (line.starts_with(prefix)) rows += line.substr(prefix.size()) + "\n";
    return rows;
  };
  const std::string same_point = rows_of(read(out("j1") / "episodes.csv"), "\"gamma=0.99,beta=0.1\",");
  EXPECT_FALSE(same_point.empty());
  EXPECT_EQ(same_point, rows_of(read(out("plain") / "episodes.csv"), "base,"));
}

TEST_F(e2e, DifferentRootSeedsGiveDifferentTrajectories) {
  ASSERT_EQ(host("run " + data("gridworld-small.json") + " --no-plot --out '" + out("s7").string() + "'").status, 0);
  ASSERT_EQ(host("run " + data("gridworld-small.json") + " --no-plot --set /seeds/root=8 --out '" + out("s8").string() + "'").status, 0);
  EXPECT_NE(read(out("s7") / "episodes.csv"), read(out("s8") / "episodes.csv"));
}

TEST_F(e2e, SetOverridesAValueAndSeedsOverridesTheCount) {
  const auto r = host("run " + data("gridworld-small.json") +
                      " --no-plot --set /learner/params/alpha=0.05 --seeds 2 --out '" + out("o").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto resolved = nlohmann::json::parse(read(out("o") / "manifest.resolved.json"));
  EXPECT_EQ(resolved.at("learner").at("params").at("alpha"), 0.05);
  const auto summary = nlohmann::json::parse(read(out("o") / "summary.json"));
  EXPECT_EQ(summary.at("variants").at("base").at("runs"), 2);
}

TEST_F(e2e, RefusesToOverwriteANonEmptyRunDirectoryWithoutForce) {
  ASSERT_EQ(host("run " + data("gridworld-small.json") + " --no-plot --seeds 1 --out '" + out("x").string() + "'").status, 0);
  const auto again = host("run " + data("gridworld-small.json") + " --no-plot --seeds 1 --out '" + out("x").string() + "'");
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.output.find("[imrl.run.output_exists]"), std::string::npos) << again.output;
  EXPECT_EQ(host("run " + data("gridworld-small.json") + " --no-plot --seeds 1 --force --out '" + out("x").string() + "'").status, 0);
}

TEST_F(e2e, ForceRemovesTheEarlierResultsAndNoFileOfTheUsers) {
  const std::string run =
      "run " + data("gridworld-small.json") + " --no-plot --seeds 1 --out '" + out("f").string() + "'";
  ASSERT_EQ(host(run).status, 0);
  const auto provenance = nlohmann::json::parse(read(out("f") / "provenance.json"));
  EXPECT_EQ(provenance.at("learner_reports"), nlohmann::json::array({"learner.csv"}));
  // Files of the user's whose names are like imrl's, in and under the run directory.
  const fs::path drawings = out("drawings");
  fs::create_directories(drawings);
  fs::create_directories(out("f") / ".git");
  std::ofstream(out("f") / "learner_budget.csv") << "mine\n";
  std::ofstream(out("f") / ".git" / ".index.tmp-9") << "mine\n";
  std::ofstream(drawings / "fig3-steps-to-event.png") << "mine\n";
  fs::create_directory_symlink(drawings, out("f") / "figures");
  const auto again = host(run + " --force");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_TRUE(fs::exists(out("f") / "learner.csv"));
  EXPECT_EQ(read(out("f") / "learner_budget.csv"), "mine\n");
  EXPECT_EQ(read(out("f") / ".git" / ".index.tmp-9"), "mine\n");
  EXPECT_EQ(read(drawings / "fig3-steps-to-event.png"), "mine\n");
}

TEST_F(e2e, ValidateReportsABadParameterWithPointerLineAndSuggestion) {
  const auto r = host("validate " + data("bad-param.json"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad-param.json:5: /learner/params/alpah: unknown parameter of imrl/q-learning-v1; did you mean 'alpha'?"),
            std::string::npos)
      << r.output;
  const auto ok = host("validate " + data("gridworld-small.json"));
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("valid: 2 variant(s) x 3 seed(s)"), std::string::npos) << ok.output;
}

TEST_F(e2e, ValidateAndRunReportEveryErrorInOnePass) {
  for (const std::string command : {"validate ", "run "}) {
    const auto r = host(command + data("bad-twice.json") + " --out '" + out("never").string() + "'");
    EXPECT_EQ(r.status, 2) << r.output;
    const std::string file = data("bad-twice.json");
    const std::string expected =
        "imrl: [imrl.manifest.name] " + file + ":2: /name: \"../bad-twice\" contains a path separator" + "";
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("imrl: [imrl.manifest.range] " + file + ":3: /environment/params/size: 400 is outside"),
              std::string::npos)
        << r.output;
    EXPECT_NE(
        r.output.find("imrl: [imrl.manifest.unknown_key] " + file +
                      ":5: /learner/params/alpah: unknown parameter of imrl/q-learning-v1; did you mean 'alpha'?"),
        std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("imrl: " + file + ": 3 errors"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out("never")));
  }
}

/// The lines of `text` from the first that starts with `first` on.
std::string from_line(const std::string& text, const std::string& first) {
  const auto at = text.starts_with(first) ? 0 : text.find("\n" + first);
  return at == std::string::npos ? "" : text.substr(at == 0 ? 0 : at + 1);
}

TEST_F(e2e, RunEndsWithTheResultTableAndSummaryPrintsItAgain) {
  const fs::path dir = out("table");
  const auto r = host("run " + data("gridworld-small.json") + " --no-plot --out '" + dir.string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto summary = nlohmann::json::parse(read(dir / "summary.json"));
  const std::string table = from_line(r.output, "gridworld-small: 2 variant(s) x 3 seed(s), 3,000 steps each");
  ASSERT_FALSE(table.empty()) << r.output;
  EXPECT_NE(table.find("variant         event"), std::string::npos) << table;
  // One row per variant and event, with summary.json's numbers.
  std::size_t rows = 0;
  for (const auto& [variant, entry] : summary["variants"].items()) {
    for (const auto& [event, e] : entry["events"].items()) {
      ++rows;
      const auto& acquisition = e["acquisition_step"];
      const auto number = [](const nlohmann::json& v) {
        if (v.is_null()) return std::string("-");
        const std::string digits = std::to_string(v.get<long long>());
        std::string grouped;
        for (std::size_t i = 0; i < digits.size(); ++i) {
          if (i > 0 && (digits.size() - i) % 3 == 0) grouped.push_back(',');
          grouped.push_back(digits[i]);
        }
        return grouped;
      };
      std::string acquired = number(acquisition["median"]);
      if (!acquisition["q1"].is_null() && !acquisition["q3"].is_null())
        acquired += " [" + number(acquisition["q1"]) + ", " + number(acquisition["q3"]) + "]";
      const std::size_t never = 3 - acquisition["acquired"].get<std::size_t>();
      char rate[32];
      std::snprintf(rate, sizeof rate, "%.2f", e["final"]["achievement_rate"].get<double>());
      std::string label = event;
      std::replace(label.begin(), label.end(), '_', ' ');
      const auto line_at = table.find("  " + variant + " ");
      ASSERT_NE(line_at, std::string::npos) << variant << "\n" << table;
      bool found = false;
      for (std::size_t at = line_at; at != std::string::npos; at = table.find("\n  " + variant + " ", at + 1)) {
        const std::string line = table.substr(at, table.find('\n', at + 1) - at);
        if (line.find(" " + label + " ") == std::string::npos) continue;
        found = true;
        EXPECT_NE(line.find(acquired), std::string::npos) << acquired << " in " << line;
        EXPECT_NE(line.find(std::to_string(never) + "/3"), std::string::npos) << line;
        EXPECT_NE(line.find(rate), std::string::npos) << rate << " in " << line;
      }
      EXPECT_TRUE(found) << variant << " " << label << "\n" << table;
    }
  }
  EXPECT_GT(rows, 0U);
  EXPECT_NE(r.output.find("run directory: " + dir.string()), std::string::npos) << r.output;

  const auto again = host("summary '" + dir.string() + "'");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(again.output, table.substr(0, table.find("run directory: ")));
  const auto as_json = host("summary '" + dir.string() + "' --json");
  ASSERT_EQ(as_json.status, 0) << as_json.output;
  const auto digest = nlohmann::json::parse(as_json.output);
  EXPECT_EQ(digest["events"].size(), rows);
  EXPECT_EQ(digest["seeds"], 3);
  for (const auto& row : digest["events"]) {
    const auto& e = summary["variants"][row["variant"].get<std::string>()]["events"][row["event"].get<std::string>()];
    EXPECT_EQ(row["median"], e["acquisition_step"]["median"]);
    EXPECT_EQ(row["final_rate"], e["final"]["achievement_rate"]);
  }
  EXPECT_EQ(host("summary '" + out("nothing").string() + "'").status, 2);
}

TEST_F(e2e, TheResultTableOfRunsWithoutEvaluationsListsNoEvents) {
  const fs::path dir = out("unevaluated");
  const auto r = host("run " + data("gridworld-small.json") + " --no-plot --set /evaluation/enabled=false --out '" +
                      dir.string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string table = from_line(r.output, "gridworld-small: 2 variant(s) x 3 seed(s), 3,000 steps each");
  EXPECT_NE(table.find("  no events: the runs recorded no evaluation\n"), std::string::npos) << r.output;
  EXPECT_EQ(table.find("/3"), std::string::npos) << table;
}

TEST_F(e2e, PluginsListsTheInTreePluginsAsJson) {
  const auto r = host("plugins --json");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto list = nlohmann::json::parse(r.output);
  std::vector<std::string> ids;
  for (const auto& p : list) {
    ids.push_back(p.at("id"));
    EXPECT_EQ(p.at("status"), "ok") << p.dump();
    for (const char* key : {"kind", "version", "summary", "path"}) EXPECT_TRUE(p.contains(key)) << key;
  }
  for (const char* id : {"imrl/gridworld-v1", "imrl/q-learning-v1", "imrl/none-v1", "imrl/count-novelty-v1"}) {
    EXPECT_NE(std::find(ids.begin(), ids.end(), id), ids.end()) << id;
  }
}

TEST_F(e2e, DescribeUnknownIdSuggestsTheNearestOne) {
  const auto r = host("describe imrl/gridwrld-v1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("did you mean 'imrl/gridworld-v1'?"), std::string::npos) << r.output;
  const auto ok = host("describe imrl/gridworld-v1");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("max_steps"), std::string::npos) << ok.output;
}

/// The return_ext column of each row of episodes.csv in `dir`.
std::vector<double> episode_returns(const fs::path& dir) {
  std::istringstream in(read(dir / "episodes.csv"));
  std::string line;
  std::getline(in, line); // the header
  std::vector<double> returns;
  while (std::getline(in, line)) {
    // variant,seed,episode,start_step,steps,return_ext,return_int
    std::istringstream row(line);
    std::string field;
    for (int column = 0; column <= 5; ++column) std::getline(row, field, ',');
    returns.push_back(std::stod(field));
  }
  return returns;
}

TEST_F(e2e, ATaskTurnsAnEventIntoTheExtrinsicRewardOfEpisodesCsv) {
  const std::string common = " --seeds 1 --set '/variants={}' --set /steps=1500 --no-plot --out ";
  const auto plain = host("run " + data("gridworld-small.json") + common + "'" + out("plain").string() + "'");
  ASSERT_EQ(plain.status, 0) << plain.output;
  // The goal pays 1 in the world itself, and ends the episode; nothing else pays.
  const std::vector<double> world = episode_returns(out("plain"));
  EXPECT_TRUE(std::all_of(world.begin(), world.end(), [](double r) { return r == 0.0 || r == 1.0; }));
  EXPECT_GT(std::count(world.begin(), world.end(), 1.0), 2);

  // The task adds 2.5 for the goal.
  const auto tasked = host("run " + data("gridworld-small.json") + common + "'" + out("task").string() +
                           "' --set '/task={\"reward_events\": {\"goal\": 2.5}}'");
  ASSERT_EQ(tasked.status, 0) << tasked.output;
  const std::vector<double> returns = episode_returns(out("task"));
  EXPECT_TRUE(std::all_of(returns.begin(), returns.end(), [](double r) { return r == 0.0 || r == 3.5; }));
  EXPECT_GT(std::count(returns.begin(), returns.end(), 3.5), 2);

  // Two seeds on one thread and on two give the same bits, as without a task.
  const std::string task = " --set '/task={\"reward_events\": {\"goal\": 2.5, \"switch\": 0.25}, "
                           "\"end_episode_on_reward\": true}' --set '/variants={}' --seeds 2 --no-plot --out ";
  const auto one = host("run " + data("gridworld-small.json") + task + "'" + out("one").string() + "' --jobs 1");
  const auto two = host("run " + data("gridworld-small.json") + task + "'" + out("two").string() + "' --jobs 2");
  ASSERT_EQ(one.status, 0) << one.output;
  ASSERT_EQ(two.status, 0) << two.output;
  for (const char* f : deterministic_files)
    EXPECT_EQ(read(out("one") / f), read(out("two") / f)) << f;

  const auto resolved = nlohmann::json::parse(read(out("task") / "manifest.resolved.json"));
  EXPECT_EQ(resolved.at("task").dump(),
            R"({"end_episode_on_reward":false,"replace_world_reward":false,"reward_events":{"goal":2.5}})");

  const auto refused = host("validate " + data("gridworld-small.json") +
                            " --set '/task={\"reward_events\": {\"swich\": 1}}'");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("[imrl.manifest.unknown_key] "), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("/task/reward_events/swich: environment imrl/gridworld-v1 has no salient event "
                                "'swich'; did you mean 'switch'?"),
            std::string::npos)
      << refused.output;
}

} // namespace
