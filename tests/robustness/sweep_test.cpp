// Sweeps whose plugins fail: every failing run is marked with its reason, every other run
// completes; isolated runs survive crashes and hangs; stops, time limits and the store.
#include "linked_plugins.hpp"
#include "scratch.hpp"

#include <imrl/runtime/run_store.hpp>
#include <imrl/runtime/runner.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace {

namespace fs = std::filesystem;
using namespace imrl::runtime;
using imrl::test::faulty_manifest;
using imrl::test::resolve_linked;

nlohmann::json failing(const std::string& mode, std::int64_t at = 700) {
  return {{"environment", {{"params", {{"mode", mode}, {"at", at}}}}}};
}

bool same_rows(const run_result& a, const run_result& b) {
  if (a.episodes.size() != b.episodes.size() || a.intrinsic.size() != b.intrinsic.size() ||
      a.evaluation.size() != b.evaluation.size() || a.intrinsic_raw != b.intrinsic_raw)
    return false;
  for (std::size_t i = 0; i < a.episodes.size(); ++i)
    if (a.episodes[i].steps != b.episodes[i].steps || a.episodes[i].return_ext != b.episodes[i].return_ext ||
        a.episodes[i].return_int != b.episodes[i].return_int)
      return false;
  for (std::size_t i = 0; i < a.intrinsic.size(); ++i)
    if (a.intrinsic[i].step != b.intrinsic[i].step || a.intrinsic[i].reward != b.intrinsic[i].reward) return false;
  for (std::size_t i = 0; i < a.evaluation.size(); ++i)
    if (a.evaluation[i].steps != b.evaluation[i].steps || a.evaluation[i].achieved != b.evaluation[i].achieved)
      return false;
  return true;
}

const run_result& of(const std::vector<run_result>& results, const imrl::runtime::manifest& m,
                     const std::string& variant, std::uint64_t seed) {
  for (const run_result& r : results)
    if (m.variants[r.variant_index].variant == variant && r.seed == seed) return r;
  throw std::logic_error("no run " + variant);
}

constexpr const char* threw =
    "[imrl.plugin.exception] plugin test/faulty-world-v1 threw from step() at step 700: the world ended";
constexpr const char* nan_reward =
    "[imrl.plugin.exception] plugin test/faulty-world-v1 threw from step() at step 700: returned a non-finite "
    "reward (nan)";
constexpr const char* nan_observation =
    "[imrl.plugin.exception] plugin test/faulty-world-v1 threw from step() at step 700: returned a non-finite "
    "observation (feature 0 is inf)";

TEST(Sweep, AFailingRunIsMarkedWithItsReasonAndTheOthersComplete) {
  const imrl::runtime::manifest m = resolve_linked(
      faulty_manifest({{"throws", failing("throw")}, {"nan-reward", failing("nan_reward")},
                       {"nan-observation", failing("nan_observation")}}),
      "unused");
  sweep_options o;
  o.jobs = 2;
  std::size_t reported = 0;
  o.on_run_done = [&](const run_result&, std::size_t, std::size_t) { ++reported; };
  const std::vector<run_result> results = run_sweep(m, o);
  ASSERT_EQ(results.size(), 8U);
  EXPECT_EQ(reported, 8U);
  for (std::uint64_t seed : {0U, 1U}) {
    const run_result& base = of(results, m, "base", seed);
    EXPECT_TRUE(base.ok) << base.error;
    EXPECT_EQ(base.steps_done, 2000);
    EXPECT_TRUE(same_rows(base, run_one(m.variants[0], m.root_seed, seed)));
    EXPECT_EQ(of(results, m, "throws", seed).error, threw);
    EXPECT_EQ(of(results, m, "nan-reward", seed).error, nan_reward);
    EXPECT_EQ(of(results, m, "nan-observation", seed).error, nan_observation);
    for (const char* variant : {"throws", "nan-reward", "nan-observation"}) {
      EXPECT_FALSE(of(results, m, variant, seed).ok) << variant;
      EXPECT_FALSE(of(results, m, variant, seed).interrupted) << variant;
    }
  }
}

TEST(Sweep, AnIsolatedRunThatCrashesOrHangsCostsThatRunAlone) {
  const imrl::runtime::manifest m = resolve_linked(
      faulty_manifest({{"throws", failing("throw")},
                       {"nan-observation", failing("nan_observation")},
                       {"segfault", failing("segfault")},
                       {"abort", failing("abort")},
                       {"exit", failing("exit")},
                       {"hang", failing("hang", 5000)}},
                      8000, 1),
      "unused");
  sweep_options o;
  o.jobs = 2;
  o.isolate = true;
  o.run_timeout = 1.0;
  const std::vector<run_result> results = run_sweep(m, o);
  ASSERT_EQ(results.size(), 7U);
  const run_result& base = of(results, m, "base", 0);
  ASSERT_TRUE(base.ok) << base.error;
  EXPECT_TRUE(same_rows(base, run_one(m.variants[0], m.root_seed, 0))) << "a child's result is the run's own";
  EXPECT_EQ(of(results, m, "throws", 0).error, threw);
  EXPECT_EQ(of(results, m, "nan-observation", 0).error, nan_observation);
  EXPECT_EQ(of(results, m, "segfault", 0).error,
            "[imrl.run.crashed] the run's process was killed by signal 11 (Segmentation fault)");
  EXPECT_EQ(of(results, m, "abort", 0).error, "[imrl.run.crashed] the run's process was killed by signal 6 (Aborted)");
  EXPECT_EQ(of(results, m, "exit", 0).error,
            "[imrl.run.crashed] the run's process exited with status 7 before it reported a result");
  // The hang comes after 4096 steps were published, so the reason says how far the run got.
  EXPECT_EQ(of(results, m, "hang", 0).error,
            "[imrl.run.timeout] the run took longer than its time limit of 1 s (--run-timeout) and its process was "
            "killed (after at least 4096 of 8000 steps)");
  EXPECT_EQ(of(results, m, "hang", 0).steps_done, 4096);
  EXPECT_GE(of(results, m, "hang", 0).seconds, 1.0);
}

TEST(Sweep, ARunPastItsTimeLimitFailsAtTheNextCheckWithoutIsolation) {
  // 200 microseconds a step: the first check, after 4096 steps, comes after more than 0.8 s.
  nlohmann::json doc = faulty_manifest(nlohmann::json::object(), 20000, 1);
  doc["environment"]["params"]["delay_us"] = 200;
  doc["evaluation"]["enabled"] = false;
  const imrl::runtime::manifest m = resolve_linked(doc, "unused");
  sweep_options o;
  o.run_timeout = 0.3;
  const std::vector<run_result> results = run_sweep(m, o);
  ASSERT_EQ(results.size(), 1U);
  EXPECT_FALSE(results[0].ok);
  EXPECT_EQ(results[0].error, "[imrl.run.timeout] the run took longer than its time limit of 0.3 s (--run-timeout) "
                              "and was stopped after 4096 of 20000 steps");
  EXPECT_EQ(results[0].steps_done, 4096);
}

/// Sets `flag` once `delay` has passed.
std::jthread set_after(std::atomic<bool>& flag, std::chrono::milliseconds delay) {
  return std::jthread([&flag, delay] {
    std::this_thread::sleep_for(delay);
    flag = true;
  });
}

TEST(Sweep, AStopEndsTheRunsInProgressAsInterruptedAndStartsNoOther) {
  for (const bool isolate : {false, true}) {
    // Each run sleeps 0.5 ms a step for 5000 steps: at least 2.5 s, so the stop comes mid-run, and
    // before the first check (step 4096) of a run in this process.
    nlohmann::json doc = faulty_manifest(nlohmann::json::object(), 5000, 3);
    doc["environment"]["params"]["delay_us"] = 500;
    const imrl::runtime::manifest m = resolve_linked(doc, "unused");
    std::atomic<bool> stop{false};
    sweep_options o;
    o.jobs = 2;
    o.isolate = isolate;
    o.stop = &stop;
    std::size_t reported = 0;
    o.on_run_done = [&](const run_result&, std::size_t, std::size_t) { ++reported; };
    std::vector<run_result> results;
    {
      const std::jthread stopper = set_after(stop, std::chrono::milliseconds(300));
      results = run_sweep(m, o);
    }
    EXPECT_EQ(reported, 0U) << "an interrupted run is not reported as done";
    ASSERT_EQ(results.size(), 3U);
    for (const run_result& r : results) {
      EXPECT_TRUE(r.interrupted) << "isolate " << isolate;
      EXPECT_FALSE(r.ok);
      EXPECT_EQ(r.error, "");
    }
  }
}

class SweepStore : public imrl::test::scratch_test {};

TEST_F(SweepStore, SavesEveryFinishedRunAndRunsOnlyWhatItDoesNotHold) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest({{"throws", failing("throw")}}), dir);
  const run_store store = run_store::create(dir, m, "c", "t");
  sweep_options o;
  o.store = &store;
  std::vector<std::string> ran;
  o.on_run_done = [&](const run_result& r, std::size_t, std::size_t) {
    EXPECT_TRUE(store.holds(m, r.variant_index, r.seed)) << "saved before it is reported";
    ran.push_back(m.variants[r.variant_index].variant + "/" + std::to_string(r.seed));
  };
  const std::vector<run_result> first = run_sweep(m, o);
  EXPECT_EQ(ran.size(), 4U);
  EXPECT_EQ(run_store::saved_runs(dir), 4U) << "failed runs are finished runs, saved as well";

  ran.clear();
  fs::remove(dir / ".imrl" / "runs" / "base" / "1.run");
  const std::vector<run_result> second = run_sweep(m, o);
  EXPECT_EQ(ran, std::vector<std::string>{"base/1"});
  ASSERT_EQ(second.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_TRUE(same_rows(first[i], second[i])) << i;
    EXPECT_EQ(first[i].error, second[i].error) << i;
    EXPECT_EQ(first[i].variant_index, second[i].variant_index);
    EXPECT_EQ(first[i].seed, second[i].seed);
  }
  EXPECT_EQ(first[0].seconds, second[0].seconds) << "a saved run keeps the wall time it took";
}

TEST_F(SweepStore, ARunThatCannotBeSavedStopsTheSweepWithTheReason) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object(), 500, 4), dir);
  const run_store store = run_store::create(dir, m, "c", "t");
  // The variant's record folder replaced by a file: no record can be written there.
  fs::remove_all(dir / ".imrl" / "runs" / "base");
  imrl::test::write_file(dir / ".imrl" / "runs" / "base", "in the way\n");
  sweep_options o;
  o.jobs = 1;
  o.store = &store;
  std::size_t reported = 0;
  o.on_run_done = [&](const run_result&, std::size_t, std::size_t) { ++reported; };
  try {
    static_cast<void>(run_sweep(m, o));
    FAIL() << "the sweep went on without saving";
  } catch (const user_error& e) {
    EXPECT_EQ(e.id(), "io.write");
    EXPECT_EQ(std::string(e.what()), "[imrl.io.write] cannot write " + (dir / ".imrl" / "runs" / "base" / "0.run").string() +
                                         ": Not a directory");
  }
  EXPECT_EQ(reported, 0U) << "no other run started after the first could not be saved";
}

} // namespace
