// Development in phases (manifest key `phases`), through the real host: one learner carried from
// phase to phase, each phase's world, signals, evaluation and task, and the phase of every row.
#include "e2e_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace imrl::e2e_support;

/// The rows of a CSV file (header first) as fields; no field of these files holds a comma.
std::vector<std::vector<std::string>> csv_rows(const fs::path& file) {
  std::istringstream in(read(file));
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::istringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    if (line.ends_with(',')) fields.emplace_back();
    rows.push_back(std::move(fields));
  }
  return rows;
}

/// The file without its last column, which is `phase`.
std::string without_phase(const fs::path& file) {
  std::string out;
  for (const auto& row : csv_rows(file)) {
    EXPECT_FALSE(row.empty());
    for (std::size_t i = 0; i + 1 < row.size(); ++i) out += row[i] + (i + 2 < row.size() ? "," : "\n");
  }
  return out;
}

/// The values of column `name` of a CSV file.
std::vector<std::string> column(const fs::path& file, const std::string& name) {
  const auto rows = csv_rows(file);
  const auto at = std::find(rows.front().begin(), rows.front().end(), name) - rows.front().begin();
  std::vector<std::string> values;
  for (std::size_t i = 1; i < rows.size(); ++i) values.push_back(rows[i].at(static_cast<std::size_t>(at)));
  return values;
}

TEST_F(e2e, TwoPhasesThatChangeNothingAreOnePhaseOfTheirSummedSteps) {
  const auto one = host("run " + data("playworld-one-phase.json") + " --no-plot --out '" + out("one").string() + "'");
  ASSERT_EQ(one.status, 0) << one.output;
  const auto two =
      host("run " + data("playworld-two-phases.json") + " --no-plot --jobs 2 --out '" + out("two").string() + "'");
  ASSERT_EQ(two.status, 0) << two.output;
  // Each run in a process of its own, its result through the run store: the same files.
  const auto isolated = host("run " + data("playworld-two-phases.json") + " --no-plot --isolate --jobs 1 --out '" +
                             out("isolated").string() + "'");
  ASSERT_EQ(isolated.status, 0) << isolated.output;
  for (const char* file : {"episodes.csv", "intrinsic.csv.gz", "evaluation.csv", "learner.csv", "summary.json"})
    EXPECT_EQ(read(out("isolated") / file), read(out("two") / file)) << file;
  // A sweep resumed after losing a run runs it again, and gives the same files.
  ASSERT_TRUE(fs::remove(out("isolated") / ".imrl" / "runs" / "base" / "1.run"));
  const auto resumed = host("run " + data("playworld-two-phases.json") + " --no-plot --resume --out '" +
                            out("isolated").string() + "'");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  for (const char* file : {"episodes.csv", "intrinsic.csv.gz", "evaluation.csv", "learner.csv", "summary.json"})
    EXPECT_EQ(read(out("isolated") / file), read(out("two") / file)) << file << " after --resume";
  // The learner, the world mid-episode and the kept signal go on across the boundary bit for bit.
  for (const char* file : {"episodes.csv", "intrinsic.csv.gz", "evaluation.csv", "learner.csv", "learner_options.csv"})
    EXPECT_EQ(without_phase(out("two") / file), without_phase(out("one") / file)) << file;
  EXPECT_EQ(column(out("one") / "evaluation.csv", "phase"), std::vector<std::string>(2 * 12 * 5, "main"));
  std::map<std::string, int> phases;
  for (const auto& phase : column(out("two") / "evaluation.csv", "phase")) ++phases[phase];
  EXPECT_EQ(phases, (std::map<std::string, int>{{"first", 2 * 4 * 5}, {"second", 2 * 8 * 5}}));

  const auto summary = nlohmann::json::parse(read(out("two") / "summary.json"));
  const auto& per_phase = summary.at("variants").at("base").at("phases");
  EXPECT_EQ(per_phase.at("first").at("first_step"), 0);
  EXPECT_EQ(per_phase.at("second").at("first_step"), 1000);
  EXPECT_EQ(per_phase.at("second").at("steps"), 2000);
  EXPECT_EQ(summary.at("steps"), 3000);
  // Acquisitions within a phase count from its first step.
  for (const char* phase : {"first", "second"}) {
    const auto& light = per_phase.at(phase).at("events").at("light_on").at("acquisition_step");
    for (const auto& step : light.at("per_seed")) {
      if (step.is_null()) continue;
      EXPECT_LE(step.get<int>(), per_phase.at(phase).at("steps").get<int>()) << phase;
    }
  }
  EXPECT_GT(per_phase.at("first").at("events").at("light_on").at("acquisition_step").at("acquired"), 0);
  const auto resolved = nlohmann::json::parse(read(out("two") / "manifest.resolved.json"));
  EXPECT_EQ(resolved.at("steps"), 3000);
  EXPECT_EQ(resolved.at("phases").at(1).at("keep_motivation"), true);
}

TEST_F(e2e, ATaskPhaseAfterPlayHasItsOwnWorldSignalsEvaluationAndRows) {
  const auto r = host("run " + data("playworld-play-then-bell.json") + " --no-plot --out '" + out("p").string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  // In the bell phase the task replaces the world's reward: each episode earns 1 per bell.
  const auto rows = csv_rows(out("p") / "episodes.csv");
  ASSERT_EQ(rows.front().back(), "phase");
  bool rewarded = false;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto& row = rows[i];
    const double return_ext = std::stod(row.at(5));
    const std::int64_t start = std::stoll(row.at(3));
    EXPECT_EQ(row.back(), start < 1500 ? "play" : "bell") << i;
    if (row.back() != "bell") continue;
    EXPECT_EQ(return_ext, std::floor(return_ext)) << i;
    EXPECT_GE(return_ext, 0.0) << i;
    rewarded |= return_ext > 0.0;
  }
  EXPECT_TRUE(rewarded) << "no bell phase episode earned the task's reward";
  // The bell phase has no signals: its intrinsic rows carry reward 0 and no raw value.
  for (const auto& row : csv_rows(out("p") / "intrinsic.csv.gz")) {
    if (row.back() != "bell") continue;
    EXPECT_EQ(row.at(4), "0");
    EXPECT_EQ(row.at(5), "");
  }
  // Evaluated every 250 steps in play, every 500 in the task, for each of the 5 events.
  std::map<std::string, std::set<std::string>> steps;
  const auto eval = csv_rows(out("p") / "evaluation.csv");
  for (std::size_t i = 1; i < eval.size(); ++i) steps[eval[i].back()].insert(eval[i].at(2));
  EXPECT_EQ(steps["play"], (std::set<std::string>{"250", "500", "750", "1000", "1250", "1500"}));
  EXPECT_EQ(steps["bell"], (std::set<std::string>{"2000", "2500"}));
  // Occupancy counts the late half of each phase: 750 play steps, 500 bell steps per seed.
  std::map<std::string, long> late;
  const auto occupancy = csv_rows(out("p") / "occupancy.csv");
  for (std::size_t i = 1; i < occupancy.size(); ++i) late[occupancy[i].back()] += std::stol(occupancy[i].at(4));
  EXPECT_EQ(late, (std::map<std::string, long>{{"bell", 2 * 500}, {"play", 2 * 750}}));
  const auto summary = nlohmann::json::parse(read(out("p") / "summary.json"));
  const auto& bell = summary.at("variants").at("base").at("phases").at("bell");
  EXPECT_EQ(bell.at("first_step"), 1500);
  // The task pays 1 per bell and nothing else, so its reward is told by intrinsic.csv.gz's bell rows:
  // the first in the phase, and how many ring in its last tenth (steps 2401 to 2500).
  std::map<std::string, std::vector<long>> bells; // seed -> steps of its bells in the bell phase
  for (const auto& row : csv_rows(out("p") / "intrinsic.csv.gz"))
    if (row.back() == "bell" && row.at(3) == "bell") {
      bells[row.at(1)].push_back(std::stol(row.at(2)));
    }
  const auto& first = bell.at("extrinsic").at("first_reward_step").at("per_seed");
  const auto& late_rewards = bell.at("extrinsic").at("late_reward_per_1000_steps").at("per_seed");
  ASSERT_EQ(first.size(), 2U);
  for (int seed = 0; seed < 2; ++seed) {
    const std::vector<long>& rung = bells[std::to_string(seed)];
    if (rung.empty()) {
      EXPECT_TRUE(first.at(seed).is_null()) << seed;
    } else {
      EXPECT_EQ(first.at(seed), rung.front() - 1500) << seed;
    }
    const auto in_last_tenth = std::count_if(rung.begin(), rung.end(), [](long step) { return step > 2400; });
    EXPECT_DOUBLE_EQ(late_rewards.at(seed).get<double>(), 1000.0 * static_cast<double>(in_last_tenth) / 100.0) << seed;
  }
}

TEST_F(e2e, APhaseInAnotherWorldOrChangingTheLearnerIsRefusedNamingWhy) {
  const std::string manifest = data("playworld-two-phases.json");
  const auto wider = host("validate " + manifest + " --set '/phases/1/environment={\"params\": {\"room_width\": 6}}'");
  EXPECT_EQ(wider.status, 2) << wider.output;
  EXPECT_NE(wider.output.find("[imrl.manifest.phase]"), std::string::npos) << wider.output;
  EXPECT_NE(wider.output.find("/phases/1/environment: the world of phase 'second' is not the world of phase 'first'"),
            std::string::npos)
      << wider.output;
  EXPECT_NE(wider.output.find("states, not"), std::string::npos) << wider.output;

  // Parameters that keep the world's spec are a new world instance of the same kind: accepted.
  const auto slower = host("validate " + manifest + " --set '/phases/1/environment={\"params\": {\"kidnap_period\": 500}}'");
  EXPECT_EQ(slower.status, 0) << slower.output;

  const auto learner = host("validate " + manifest + " --set '/phases/1/learner={\"plugin\": \"imrl/q-learning-v1\"}'");
  EXPECT_EQ(learner.status, 2) << learner.output;
  EXPECT_NE(learner.output.find("/phases/1/learner: the learner carries over from phase to phase"), std::string::npos)
      << learner.output;
}

TEST_F(e2e, PhaseListsWithSlipsAreRefusedEachWithItsPlace) {
  const std::string manifest = data("playworld-two-phases.json");
  const auto r = host("validate " + manifest + " --set /phases/0/keep_motivation=true --set /phases/1/name=first" +
                      " --set /phases/1/stpes=3");
  EXPECT_EQ(r.status, 2) << r.output;
  for (const char* expected :
       {"/phases/0/keep_motivation: the first phase has no phase before it", "/phases/1/name: two phases are named 'first'",
        "/phases/1/stpes: unknown key of a phase; did you mean 'steps'?", "3 errors"})
    EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
  // A value a phase's patch sets is reported where the phase has it.
  const auto every = host("validate " + manifest + " --set /phases/0/evaluation/every=0");
  EXPECT_NE(every.output.find(":9: /phases/0/evaluation/every (in phase 'first'): 0 is below the minimum 1"),
            std::string::npos)
      << every.output;
  const auto sum = host("validate " + manifest + " --set /steps=10");
  EXPECT_EQ(sum.status, 2) << sum.output;
  EXPECT_NE(sum.output.find("/steps: steps is 10, but the phases take 3000 steps in all"), std::string::npos)
      << sum.output;
  const auto kept = host("validate " + manifest + " --set '/phases/1/motivation=[]'");
  EXPECT_NE(kept.output.find("/phases/1/motivation: a phase that keeps the previous phase's signals"),
            std::string::npos)
      << kept.output;
}

} // namespace
