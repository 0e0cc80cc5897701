// The real host against failing plugins, kills and resumes, and bad plugin files.
#include "scratch.hpp"

#include <imrl/runtime/results.hpp>

#include "run_record.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using imrl::test::read_file;
using imrl::test::write_file;

struct command_result {
  int status; // the exit status, or -signal when a signal ended the host
  std::string output; // stdout and stderr together
};

int status_of(int raw) { return WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? -WTERMSIG(raw) : -1000; }

command_result host(const std::string& args, const std::string& environment = "") {
  const std::string command = environment + " '" + IMRL_HOST + "' " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1000, "popen failed"};
  std::string out;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;) out.append(buf.data(), n);
  return {status_of(::pclose(pipe)), out};
}

/// The host started in the background with `args`, its output going to `log`.
pid_t start_host(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* out = std::fopen(log.c_str(), "w");
    if (out != nullptr) {
      ::dup2(::fileno(out), STDOUT_FILENO);
      ::dup2(::fileno(out), STDERR_FILENO);
    }
    std::vector<char*> argv{const_cast<char*>(IMRL_HOST)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(IMRL_HOST, argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_for(pid_t pid) {
  int raw = 0;
  ::waitpid(pid, &raw, 0);
  return status_of(raw);
}

/// The run records in `dir`'s store, by path relative to the store, with their bytes.
std::map<std::string, std::string> records(const fs::path& dir) {
  std::map<std::string, std::string> found;
  const fs::path runs = dir / ".imrl" / "runs";
  std::error_code ec;
  for (fs::recursive_directory_iterator it(runs, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".run") found[fs::relative(it->path(), runs).string()] = read_file(it->path());
  return found;
}

/// The run that a record of `dir`'s store holds, whatever the fingerprint it was saved with.
imrl::runtime::run_result decode_saved(const std::string& bytes, const std::string& variant, std::uint64_t seed) {
  try {
    return imrl::runtime::decode_run(bytes, variant, seed, "");
  } catch (const imrl::runtime::record_of_another_run& e) {
    return imrl::runtime::decode_run(bytes, variant, seed, e.found);
  }
}

/// Every file below `dir`, relative to it.
std::vector<std::string> files_below(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& item : fs::recursive_directory_iterator(dir))
    if (item.is_regular_file()) found.push_back(fs::relative(item.path(), dir).string());
  std::sort(found.begin(), found.end());
  return found;
}

/// runs.csv without its last column (wall times, which differ from one run of a run to another).
std::string without_seconds(const std::string& runs_csv) {
  std::istringstream in(runs_csv);
  std::string out;
  for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

std::map<std::string, std::string> seconds_by_run(const std::string& runs_csv) {
  std::istringstream in(runs_csv);
  std::map<std::string, std::string> out;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const std::size_t first = line.find(','), second = line.find(',', first + 1);
    out[line.substr(0, first) + "/" + line.substr(first + 1, second - first - 1) + ".run"] =
        line.substr(line.rfind(',') + 1);
  }
  return out;
}

std::string last_line(const std::string& text) {
  const std::size_t end = text.find_last_not_of('\n');
  const std::size_t start = text.rfind('\n', end);
  return text.substr(start == std::string::npos ? 0 : start + 1, end - (start == std::string::npos ? 0 : start + 1) + 1);
}

class Host : public imrl::test::scratch_test {
protected:
  /// Writes a manifest over the faulty world (found through plugin_path) and returns its path.
  fs::path manifest(const std::string& name, const nlohmann::json& world, const nlohmann::json& variants,
                    std::int64_t steps, int seeds) const {
    const nlohmann::json doc = {
        {"name", name},
        {"plugin_path", {fs::path(FAULTY_WORLD_PLUGIN).parent_path().string()}},
        {"environment", {{"plugin", "test/faulty-world-v1"}, {"params", world}}},
        {"learner", {{"plugin", "imrl/q-learning-v1"}, {"params", {{"alpha", 0.2}, {"epsilon", 0.2}}}}},
        {"motivation", {{{"plugin", "imrl/count-novelty-v1"}, {"params", {{"beta", 0.1}}}, {"weight", 0.5}}}},
        {"steps", steps},
        {"seeds", {{"count", seeds}, {"root", 5}}},
        {"evaluation", {{"every", 250}, {"horizon", 20}}},
        {"variants", variants}};
    const fs::path file = path(name + ".json");
    write_file(file, doc.dump(2));
    return file;
  }

  /// A sweep of 8 runs that takes a few seconds: each step sleeps, which changes no result.
  fs::path slow_manifest() const {
    return manifest("slow", {{"delay_us", 200}}, {{"quiet", {{"motivation", nlohmann::json::array()}}}}, 2000, 4);
  }

  /// Kills the host with `signal` once `at_least` runs are saved in `dir`; returns its status.
  static int interrupt(const std::vector<std::string>& args, const fs::path& dir, int signal, const fs::path& log,
                       std::size_t at_least = 2) {
    const pid_t pid = start_host(args, log);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (records(dir).size() < at_least && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ::kill(pid, signal);
    return wait_for(pid);
  }

  /// Checks that `dir`, interrupted by `signal` and then resumed, ends byte-identical to an
  /// uninterrupted run into the same folder, and that the runs saved before the interruption were
  /// not run again.
  void expect_resume_matches_an_uninterrupted_run(int signal, const std::string& extra_option) {
    const fs::path m = slow_manifest();
    const fs::path dir = root_ / "run", reference = root_ / "reference";
    std::vector<std::string> args{"run", m.string(), "--no-plot", "--jobs", "2", "--out", dir.string()};
    if (!extra_option.empty()) args.push_back(extra_option);
    ASSERT_EQ(wait_for(start_host(args, root_ / "reference.log")), 0) << read_file(root_ / "reference.log");
    fs::rename(dir, reference);

    const int status = interrupt(args, dir, signal, root_ / "interrupted.log");
    const std::string log = read_file(root_ / "interrupted.log");
    const std::map<std::string, std::string> saved = records(dir);
    ASSERT_GE(saved.size(), 2U);
    ASSERT_LT(saved.size(), 8U) << "the sweep ended before it was interrupted";
    if (signal == SIGKILL) {
      EXPECT_EQ(status, -SIGKILL) << log;
    } else {
      EXPECT_EQ(status, 128 + signal) << log;
      const std::string resume = "imrl run " + m.string() + " --jobs 2" + (extra_option.empty() ? "" : " " + extra_option) +
                                 " --no-plot --out " + dir.string() + " --resume";
      EXPECT_EQ(last_line(log), fmt::format("imrl: stopped by SIGINT: {} of 8 runs are saved in {}; finish the other {} "
                                            "with `{}`",
                                            saved.size(), dir.string(), 8 - saved.size(), resume));
    }
    // Nothing half-written anywhere: the store, its whole records and the mark of the sweep that
    // did not finish, no result files yet.
    std::size_t marks = 0;
    for (const std::string& file : files_below(dir)) {
      EXPECT_EQ(file.find(".tmp"), std::string::npos) << file;
      marks += file.starts_with(".imrl/running/") ? 1 : 0;
      EXPECT_TRUE(file == ".imrl/sweep.json" || file == ".imrl/lock" || file.starts_with(".imrl/runs/") ||
                  file.starts_with(".imrl/running/"))
          << file;
    }
    EXPECT_EQ(marks, 1U);
    for (const auto& [file, bytes] : saved) {
      const std::string variant = file.substr(0, file.find('/'));
      const std::uint64_t seed = std::stoull(file.substr(file.find('/') + 1));
      EXPECT_NO_THROW(static_cast<void>(decode_saved(bytes, variant, seed))) << file;
    }

    args.push_back("--resume");
    const command_result resumed = host([&] {
      std::string line;
      for (std::size_t i = 0; i < args.size(); ++i) line += (i ? " '" : "'") + args[i] + "'";
      return line;
    }());
    ASSERT_EQ(resumed.status, 0) << resumed.output;
    EXPECT_NE(resumed.output.find(fmt::format("imrl: resuming: {} of 8 runs are saved already", saved.size())),
              std::string::npos)
        << resumed.output;

    // The runs saved before the interruption were not run again.
    const std::map<std::string, std::string> after = records(dir);
    EXPECT_EQ(after.size(), 8U);
    for (const auto& [file, bytes] : saved) EXPECT_EQ(after.at(file), bytes) << file << " was run again";

    EXPECT_EQ(files_below(dir), files_below(reference));
    for (const char* file : {"manifest.resolved.json", "episodes.csv", "intrinsic.csv.gz", "intrinsic_bins.json", "evaluation.csv",
                             "summary.json"})
      EXPECT_EQ(read_file(dir / file), read_file(reference / file)) << file << " differs from the uninterrupted run";
    EXPECT_EQ(without_seconds(read_file(dir / "runs.csv")), without_seconds(read_file(reference / "runs.csv")));
    // Each run's wall time is the one it took when it ran: for the runs saved before the
    // interruption, the time in their records.
    const auto seconds = seconds_by_run(read_file(dir / "runs.csv"));
    for (const auto& [file, bytes] : saved) {
      const std::string variant = file.substr(0, file.find('/'));
      const std::uint64_t seed = std::stoull(file.substr(file.find('/') + 1));
      EXPECT_EQ(seconds.at(file), fmt::format("{:.3f}", decode_saved(bytes, variant, seed).seconds)) << file;
    }
    auto provenance = nlohmann::json::parse(read_file(dir / "provenance.json"));
    auto reference_provenance = nlohmann::json::parse(read_file(reference / "provenance.json"));
    EXPECT_EQ(provenance.at("resumed_at").size(), 1U);
    EXPECT_EQ(reference_provenance.at("resumed_at"), nlohmann::json::array());
    for (auto* p : {&provenance, &reference_provenance})
      for (const char* timestamp : {"started_at", "finished_at", "resumed_at"}) p->erase(timestamp);
    EXPECT_EQ(provenance, reference_provenance) << "provenance differs in more than its timestamps";
  }
};

TEST_F(Host, FailingPluginsFailTheirRunsOnlyAndTheHostTalliesThem) {
  auto failing = [](const std::string& mode, int at) {
    return nlohmann::json{{"environment", {{"params", {{"mode", mode}, {"at", at}}}}}};
  };
  const fs::path m = manifest("failing", nlohmann::json::object(),
                              {{"throws", failing("throw", 700)},
                               {"nan-reward", failing("nan_reward", 700)},
                               {"nan-observation", failing("nan_observation", 700)},
                               {"segfault", failing("segfault", 700)},
                               {"abort", failing("abort", 700)},
                               {"hang", failing("hang", 5000)}},
                              8000, 1);
  const fs::path dir = root_ / "run";
  const command_result r =
      host("run '" + m.string() + "' --isolate --run-timeout 2 --jobs 2 --no-plot --out '" + dir.string() + "'");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_EQ(last_line(r.output), "imrl: 6 of 7 runs failed, 1 ok; every finished run is written to " + dir.string() +
                                     " (reasons in runs.csv)");
  const std::string runs = without_seconds(read_file(dir / "runs.csv"));
  EXPECT_EQ(runs,
            "variant,seed,status,reason\n"
            "base,0,ok,\n"
            "abort,0,failed,[imrl.run.crashed] the run's process was killed by signal 6 (Aborted)\n"
            "hang,0,failed,[imrl.run.timeout] the run took longer than its time limit of 2 s (--run-timeout) and its "
            "process was killed (after at least 4096 of 8000 steps)\n"
            "nan-observation,0,failed,[imrl.plugin.exception] plugin test/faulty-world-v1 threw from step() at step "
            "700: returned a non-finite observation (feature 0 is inf)\n"
            "nan-reward,0,failed,[imrl.plugin.exception] plugin test/faulty-world-v1 threw from step() at step 700: "
            "returned a non-finite reward (nan)\n"
            "segfault,0,failed,[imrl.run.crashed] the run's process was killed by signal 11 (Segmentation fault)\n"
            "throws,0,failed,[imrl.plugin.exception] plugin test/faulty-world-v1 threw from step() at step 700: the "
            "world ended\n")
      << "base first, then the variants by name";

  const auto summary = nlohmann::json::parse(read_file(dir / "summary.json"));
  ASSERT_EQ(summary.at("failed_runs").size(), 6U);
  EXPECT_EQ(summary.at("failed_runs")[4],
            (nlohmann::json{{"variant", "segfault"},
                            {"seed", 0},
                            {"reason", "[imrl.run.crashed] the run's process was killed by signal 11 (Segmentation fault)"}}));
  EXPECT_EQ(summary.at("variants").at("base").at("runs"), 1);
  EXPECT_EQ(summary.at("variants").at("hang").at("runs"), 0);
  // Only the run that completed has rows.
  const std::string episodes = read_file(dir / "episodes.csv");
  EXPECT_NE(episodes.find("\nbase,0,0,"), std::string::npos);
  EXPECT_EQ(episodes.find("\nthrows,"), std::string::npos);
}

TEST_F(Host, WithoutIsolationACrashEndsTheHostButLosesNoFinishedRun) {
  const fs::path m = manifest("crash", nlohmann::json::object(),
                              {{"segfault", {{"environment", {{"params", {{"mode", "segfault"}, {"at", 700}}}}}}}}, 2000, 2);
  const fs::path dir = root_ / "run";
  const std::string args = "run '" + m.string() + "' --jobs 1 --no-plot --out '" + dir.string() + "'";
  const command_result crashed = host(args);
  // The shell between may report the signal as its own exit status 128 + 11.
  EXPECT_TRUE(crashed.status == -SIGSEGV || crashed.status == 128 + SIGSEGV) << crashed.status << crashed.output;
  const std::map<std::string, std::string> saved = records(dir);
  EXPECT_EQ(saved.size(), 2U) << "the base runs, which finished before the crash";
  EXPECT_FALSE(fs::exists(dir / "runs.csv"));

  const command_result resumed = host(args + " --isolate --resume");
  EXPECT_EQ(resumed.status, 1) << resumed.output;
  EXPECT_EQ(records(dir).at("base/0.run"), saved.at("base/0.run"));
  EXPECT_EQ(without_seconds(read_file(dir / "runs.csv")),
            "variant,seed,status,reason\nbase,0,ok,\nbase,1,ok,\n"
            "segfault,0,failed,[imrl.run.crashed] the run's process was killed by signal 11 (Segmentation fault)\n"
            "segfault,1,failed,[imrl.run.crashed] the run's process was killed by signal 11 (Segmentation fault)\n");
}

TEST_F(Host, APluginThatCallsExitEndsTheHostWithAnErrorNamingItAndTheCall) {
  const fs::path m = manifest("exits", nlohmann::json::object(),
                              {{"exits", {{"environment", {{"params", {{"mode", "exit_zero"}, {"at", 700}}}}}}}}, 2000, 1);
  const fs::path dir = root_ / "run";
  const command_result r = host("run '" + m.string() + "' --jobs 1 --no-plot --out '" + dir.string() + "'");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("imrl: [imrl.plugin.ended_process] plugin test/faulty-world-v1 ended the process (exit) "
                          "from step() at step 700; "),
            std::string::npos)
      << r.output;
  EXPECT_EQ(records(dir).size(), 1U) << "the base run, which finished before the exit";
  EXPECT_FALSE(fs::exists(dir / "runs.csv"));

  const std::string ended = "ended before it finished: its process was stopped, killed or crashed, or a plugin ended it";
  const command_result status = host("status '" + dir.string() + "'");
  EXPECT_NE(status.output.find("  interrupted: the sweep started at "), std::string::npos) << status.output;
  EXPECT_NE(status.output.find(ended), std::string::npos) << status.output;
  const command_result resumed =
      host("run '" + m.string() + "' --isolate --resume --jobs 1 --no-plot --out '" + dir.string() + "'");
  EXPECT_EQ(resumed.status, 1) << resumed.output;
  EXPECT_NE(resumed.output.find(ended), std::string::npos) << "--resume says so too: " << resumed.output;
  EXPECT_EQ(host("status '" + dir.string() + "'").output.find("interrupted"), std::string::npos)
      << "the resumed sweep finished it";
}

TEST_F(Host, AnIsolatedRunWhosePluginCallsExitFailsAlone) {
  const fs::path m = manifest("exits", nlohmann::json::object(),
                              {{"exits", {{"environment", {{"params", {{"mode", "exit_zero"}, {"at", 700}}}}}}}}, 2000, 1);
  const fs::path dir = root_ / "run";
  const command_result r = host("run '" + m.string() + "' --isolate --jobs 2 --no-plot --out '" + dir.string() + "'");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("[imrl.plugin.ended_process] plugin test/faulty-world-v1 ended the process (exit) from "
                          "step() at step 700"),
            std::string::npos)
      << "the child's report, on the host's stderr: " << r.output;
  EXPECT_EQ(without_seconds(read_file(dir / "runs.csv")),
            "variant,seed,status,reason\nbase,0,ok,\n"
            "exits,0,failed,[imrl.run.crashed] the run's process exited with status 3 before it reported a result\n");
}

TEST_F(Host, AKilledSweepResumesToTheFilesOfAnUninterruptedOne) {
  expect_resume_matches_an_uninterrupted_run(SIGKILL, "");
}

TEST_F(Host, AKilledIsolatedSweepLeavesNoRunBehindAndResumesToTheSameFiles) {
  expect_resume_matches_an_uninterrupted_run(SIGKILL, "--isolate");
}

TEST_F(Host, AnInterruptedIsolatedSweepStopsCleanlyAndResumesToTheSameFiles) {
  expect_resume_matches_an_uninterrupted_run(SIGINT, "--isolate");
}

TEST_F(Host, RefusesToResumeWithAnotherManifestAndSaysWhatDiffers) {
  const fs::path m = manifest("small", nlohmann::json::object(), nlohmann::json::object(), 500, 1);
  const fs::path dir = root_ / "run";
  const std::string run = "run '" + m.string() + "' --no-plot --out '" + dir.string() + "'";
  ASSERT_EQ(host(run).status, 0);
  const command_result r = host(run + " --resume --set /steps=600 --set /learner/params/epsilon=0.3");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(last_line(r.output),
            "imrl: [imrl.run.resume_mismatch] cannot resume " + dir.string() +
                ": its sweep was started with other values (/learner/params/epsilon: 0.2 in the run directory, 0.3 in "
                "this manifest; /steps: 500 in the run directory, 600 in this manifest); resume it with the manifest "
                "and --set/--seeds options it was started with, or start it over with --force");

  // Resuming a finished sweep is allowed and changes nothing but provenance's resume times.
  const std::string summary = read_file(dir / "summary.json");
  const command_result again = host(run + " --resume");
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(read_file(dir / "summary.json"), summary);

  const command_result nothing = host("run '" + m.string() + "' --resume --out '" + (root_ / "empty").string() + "'");
  EXPECT_EQ(nothing.status, 2);
  EXPECT_EQ(last_line(nothing.output), "imrl: [imrl.run.not_resumable] nothing to resume in " +
                                           (root_ / "empty").string() +
                                           ": it holds no sweep state (.imrl/sweep.json); run without --resume to "
                                           "start the sweep there");
  const command_result both = host(run + " --resume --force");
  EXPECT_NE(both.status, 0) << both.output;
  EXPECT_NE(both.output.find("--force excludes --resume"), std::string::npos) << both.output;
}

TEST_F(Host, ARecordThatIsAFifoIsReportedAsDamagedByStatusGatherAndResumeWithoutHanging) {
  const fs::path m = manifest("small", nlohmann::json::object(), nlohmann::json::object(), 500, 2);
  const fs::path dir = root_ / "run";
  const std::string run = "run '" + m.string() + "' --no-plot --out '" + dir.string() + "'";
  ASSERT_EQ(host(run).status, 0);
  const fs::path record = dir / ".imrl" / "runs" / "base" / "0.run";
  fs::remove(record);
  ASSERT_EQ(::mkfifo(record.c_str(), 0600), 0);
  const std::string damaged = "imrl: [imrl.run.damaged_record] the record of variant base seed 0 (" +
                              record.string() +
                              ") cannot be read back: it is a FIFO, not a file; delete it, and --resume runs that "
                              "run again";
  // A FIFO without a writer blocked each of them forever: `timeout` ends a host that hangs (124).
  for (const std::string& command :
       {"status '" + dir.string() + "'", "gather '" + dir.string() + "' --no-plot", run + " --resume"}) {
    const command_result r = host(command, "timeout 60");
    EXPECT_EQ(r.status, 2) << command << "\n" << r.output;
    EXPECT_EQ(last_line(r.output), damaged) << command;
  }
}

// imrl status lists a damaged record among the runs, with its reason, and goes on to the others,
// where it stopped at the first; it still exits 2, since the sweep cannot be gathered so.
// `m`: a manifest of one variant, base, with 3 seeds.
void expect_status_lists_a_damaged_record(const fs::path& m, const fs::path& dir,
                                          const std::function<void(const fs::path&)>& damage,
                                          const std::string& reason) {
  ASSERT_EQ(host("run '" + m.string() + "' --no-plot --out '" + dir.string() + "'").status, 0);
  const fs::path record = dir / ".imrl" / "runs" / "base" / "1.run";
  damage(record);
  const command_result r = host("status '" + dir.string() + "'");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("  variant    done  failed  damaged  missing\n"
                          "  base          2       0        1        0\n"
                          "  damaged: base seed 1 (shard 0)\n"
                          "incomplete shards: 0\n"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(last_line(r.output), "imrl: [imrl.run.damaged_record] the record of variant base seed 1 (" +
                                     record.string() + ") cannot be read back: " + reason +
                                     "; delete it, and --resume runs that run again");

  const command_result json = host("status '" + dir.string() + "' --json 2>/dev/null");
  EXPECT_EQ(json.status, 2) << json.output;
  const nlohmann::json report = nlohmann::json::parse(json.output);
  EXPECT_EQ(report["variants"]["base"], (nlohmann::json{{"ok", 2}, {"failed", 0}, {"damaged", 1}, {"missing", 0}}));
  ASSERT_EQ(report["damaged"].size(), 1U);
  EXPECT_EQ(report["damaged"][0]["seed"], 1);
  EXPECT_NE(report["damaged"][0]["error"].get<std::string>().find(reason), std::string::npos) << json.output;
  EXPECT_FALSE(report["complete"]);
}

TEST_F(Host, StatusListsATruncatedRecordAmongTheRuns) {
  expect_status_lists_a_damaged_record(
      manifest("small", nlohmann::json::object(), nlohmann::json::object(), 500, 3), root_ / "run",
      [](const fs::path& record) { fs::resize_file(record, 20); }, "its packed contents are damaged");
}

TEST_F(Host, StatusListsAGarbageRecordAmongTheRuns) {
  expect_status_lists_a_damaged_record(
      manifest("small", nlohmann::json::object(), nlohmann::json::object(), 500, 3), root_ / "run",
      [](const fs::path& record) {
        std::ofstream(record, std::ios::binary | std::ios::trunc) << std::string(300, '\x9c');
      },
      "its checksum does not match its contents");
}

TEST_F(Host, StatusListsARecordThatIsAFolderAmongTheRuns) {
  expect_status_lists_a_damaged_record(
      manifest("small", nlohmann::json::object(), nlohmann::json::object(), 500, 3), root_ / "run",
      [](const fs::path& record) {
        fs::remove(record);
        fs::create_directory(record);
      },
      "it is a folder, not a file");
}

// imrl plot on a figures folder that takes no new file says which figure could not be written and
// why, where it guessed at a missing matplotlib. The tests run as root, whom neither a mode nor a
// read-only folder stops; the immutable attribute (chattr +i) does.
TEST_F(Host, PlotIntoAFolderThatTakesNoFileNamesTheFigureAndTheReason) {
  const fs::path m = manifest("small", nlohmann::json::object(), nlohmann::json::object(), 500, 1);
  const fs::path dir = root_ / "run";
  ASSERT_EQ(host("run '" + m.string() + "' --no-plot --out '" + dir.string() + "'").status, 0);
  const fs::path figures = dir / "figures";
  fs::create_directory(figures);
  if (std::system(("chattr +i '" + figures.string() + "' 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "chattr +i is not available on " << figures.string();
  const command_result r = host("plot '" + dir.string() + "'");
  // The folder takes changes again before anything can fail, so that it can be removed.
  ASSERT_EQ(std::system(("chattr -i '" + figures.string() + "'").c_str()), 0);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output.rfind("imrl_plot: cannot write " + (figures / "fig").string(), 0), 0) << r.output;
  EXPECT_NE(r.output.find(".png: Operation not permitted\n"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("matplotlib"), std::string::npos) << r.output;
}

TEST_F(Host, AnUnfinishedSweepIsNeitherOverwrittenNorMistakenForAFinishedOne) {
  const fs::path m = slow_manifest();
  const fs::path dir = root_ / "run";
  const std::vector<std::string> args{"run", m.string(), "--no-plot", "--out", dir.string()};
  ASSERT_EQ(interrupt(args, dir, SIGINT, root_ / "log", 1), 128 + SIGINT) << read_file(root_ / "log");
  const std::size_t saved = records(dir).size();
  const command_result r = host("run '" + m.string() + "' --no-plot --out '" + dir.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(last_line(r.output),
            fmt::format("imrl: [imrl.run.output_exists] the run directory {} holds an unfinished sweep ({} of 8 runs "
                        "saved); finish it with `imrl run {} --no-plot --out {} --resume`, or pass --force to start it "
                        "over",
                        dir.string(), saved, m.string(), dir.string()));
  EXPECT_EQ(records(dir).size(), saved) << "nothing was touched";

  // --force starts over: the earlier records are gone, the new sweep completes.
  const command_result forced = host("run '" + m.string() + "' --no-plot --force --out '" + dir.string() + "'");
  EXPECT_EQ(forced.status, 0) << forced.output;
  EXPECT_EQ(records(dir).size(), 8U);
}

/// This machine's host name, as a lock's holder gives it.
std::string host_name() {
  std::array<char, 256> name{};
  ::gethostname(name.data(), name.size() - 1);
  return name.data();
}

TEST_F(Host, ASweepWritingARunDirectoryKeepsOutEveryOtherWriterNamingItsProcess) {
  const fs::path m = slow_manifest();
  const fs::path dir = root_ / "run";
  const pid_t first = start_host({"run", m.string(), "--no-plot", "--out", dir.string()}, root_ / "first.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (records(dir).empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  // Started over with other steps into the directory being written: until now both ran, and the
  // directory ended with one's sweep.json and the other's records.
  const std::string holder = fmt::format("process {} on {} (imrl run)", first, host_name());
  const command_result forced =
      host("run '" + m.string() + "' --no-plot --force --set /steps=3000 --out '" + dir.string() + "'");
  EXPECT_EQ(forced.status, 2) << forced.output;
  EXPECT_EQ(last_line(forced.output),
            "imrl: [imrl.run.locked] the run directory " + dir.string() + " is being written by " + holder +
                ": one sweep writes into a run directory at a time (the shards of one sweep together); wait until "
                "it ends, or give this sweep another --out");
  const command_result resumed = host("run '" + m.string() + "' --no-plot --resume --out '" + dir.string() + "'");
  EXPECT_EQ(resumed.status, 2) << resumed.output;
  EXPECT_NE(resumed.output.find("[imrl.run.locked] the run directory " + dir.string() + " is being written by " + holder),
            std::string::npos)
      << resumed.output;
  const command_result shard = host("run '" + m.string() + "' --no-plot --shard 0/2 --out '" + dir.string() + "'");
  EXPECT_EQ(shard.status, 2) << shard.output;
  EXPECT_NE(shard.output.find("is being written by " + holder + ": only the shards of one sweep write into a run "
                              "directory together"),
            std::string::npos)
      << shard.output;
  const command_result gathered = host("gather '" + dir.string() + "' --no-plot");
  EXPECT_EQ(gathered.status, 2) << gathered.output;
  EXPECT_NE(gathered.output.find("[imrl.run.locked]"), std::string::npos) << gathered.output;

  ASSERT_EQ(wait_for(first), 0) << read_file(root_ / "first.log");
  const auto summary = nlohmann::json::parse(read_file(dir / "summary.json"));
  EXPECT_EQ(summary["steps"], 2000);
  // Released when its sweep ends: the directory gathers again to the same summary.
  const command_result again = host("gather '" + dir.string() + "' --no-plot");
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "summary.json")), summary);
}

TEST_F(Host, OfTwoSweepsStartedIntoOneDirectoryAtOnceOneRunsAndTheOtherIsRefused) {
  const fs::path m = slow_manifest();
  const fs::path dir = root_ / "run";
  // --force, as a script that starts its sweep over passes: neither stops at the check for a used
  // directory, and until now both ran, each saving its runs into the other's store.
  const pid_t short_sweep = start_host(
      {"run", m.string(), "--no-plot", "--force", "--set", "/steps=2000", "--out", dir.string()}, root_ / "a.log");
  const pid_t long_sweep = start_host(
      {"run", m.string(), "--no-plot", "--force", "--set", "/steps=3000", "--out", dir.string()}, root_ / "b.log");
  const int short_status = wait_for(short_sweep), long_status = wait_for(long_sweep);
  const std::string logs = read_file(root_ / "a.log") + "\n---\n" + read_file(root_ / "b.log");
  ASSERT_EQ((short_status == 0 ? 1 : 0) + (long_status == 0 ? 1 : 0), 1) << logs;
  EXPECT_EQ(short_status == 0 ? long_status : short_status, 2) << logs;
  EXPECT_NE(logs.find("[imrl.run.locked] the run directory " + dir.string() + " is being written by process "),
            std::string::npos)
      << logs;
  const std::int64_t steps = short_status == 0 ? 2000 : 3000;
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "summary.json"))["steps"], steps);
  // Every record is the winner's: gathered, they give its summary.
  const command_result gathered = host("gather '" + dir.string() + "' --no-plot");
  EXPECT_EQ(gathered.status, 0) << gathered.output;
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "summary.json"))["steps"], steps);
}

TEST_F(Host, GatherAndResumeRefuseARecordCopiedFromAnotherSweep) {
  const fs::path m = manifest("small", nlohmann::json::object(), nlohmann::json::object(), 500, 3);
  const fs::path dir = root_ / "run", other = root_ / "other";
  ASSERT_EQ(host("run '" + m.string() + "' --no-plot --out '" + dir.string() + "'").status, 0);
  ASSERT_EQ(host("run '" + m.string() + "' --no-plot --set /steps=600 --out '" + other.string() + "'").status, 0);
  const fs::path record = dir / ".imrl" / "runs" / "base" / "1.run";
  fs::copy_file(other / ".imrl" / "runs" / "base" / "1.run", record, fs::copy_options::overwrite_existing);
  const std::string refusal = "imrl: [imrl.run.foreign_record] the record of variant base seed 1 (" + record.string() +
                              ") is not this sweep's: it was saved for a run with fingerprint ";
  const command_result gathered = host("gather '" + dir.string() + "' --no-plot");
  EXPECT_EQ(gathered.status, 2) << gathered.output;
  EXPECT_TRUE(last_line(gathered.output).starts_with(refusal)) << gathered.output;
  fs::remove(dir / "runs.csv");
  const command_result resumed = host("run '" + m.string() + "' --no-plot --resume --out '" + dir.string() + "'");
  EXPECT_EQ(resumed.status, 2) << resumed.output;
  EXPECT_TRUE(last_line(resumed.output).starts_with(refusal)) << resumed.output;
  // imrl status lists it among the runs, with the reason.
  const command_result status = host("status '" + dir.string() + "'");
  EXPECT_EQ(status.status, 2) << status.output;
  EXPECT_NE(status.output.find("  damaged: base seed 1 (shard 0)\n"), std::string::npos) << status.output;
  EXPECT_TRUE(last_line(status.output).starts_with(refusal)) << status.output;
  // Deleted, the record is run again, and the directory gathers.
  fs::remove(record);
  EXPECT_EQ(host("run '" + m.string() + "' --no-plot --resume --out '" + dir.string() + "'").status, 0);
  EXPECT_EQ(host("gather '" + dir.string() + "' --no-plot").status, 0);
}

TEST_F(Host, GatherRefusesASweepJsonEditedByHand) {
  const fs::path m = manifest("small", nlohmann::json::object(), nlohmann::json::object(), 500, 3);
  const fs::path dir = root_ / "run";
  ASSERT_EQ(host("run '" + m.string() + "' --no-plot --out '" + dir.string() + "'").status, 0);
  const fs::path file = dir / ".imrl" / "sweep.json";
  auto sweep = nlohmann::json::parse(read_file(file));
  sweep["manifest"]["steps"] = 60000;
  write_file(file, sweep.dump(2));
  fs::remove(dir / "summary.json");
  const command_result gathered = host("gather '" + dir.string() + "' --no-plot");
  EXPECT_EQ(gathered.status, 2) << gathered.output;
  EXPECT_TRUE(last_line(gathered.output)
                  .starts_with("imrl: [imrl.run.edited_sweep] " + file.string() +
                               " was changed after imrl wrote it: its manifest and plugins have fingerprint "))
      << gathered.output;
  EXPECT_FALSE(fs::exists(dir / "summary.json")) << "a summary claiming 60,000 steps";
}

TEST_F(Host, PluginsListsBadFilesWithTheirReasonsAndTheGoodOnesStillWork) {
  const fs::path plugins = folder("plugins");
  fs::copy_file(FAULTY_WORLD_PLUGIN, plugins / "faulty_world.so");
  const std::string image = read_file(FAULTY_WORLD_PLUGIN);
  write_file(plugins / "half.so", image.substr(0, image.size() / 2));
  fs::copy_file(NEEDS_DEPENDENCY_PLUGIN, plugins / "needs.so");
  write_file(plugins / "readme.so", "not a library\n");
  const fs::path copies = folder("copies");
  fs::copy_file(FAULTY_WORLD_PLUGIN, copies / "faulty_world.so");
  const std::string environment = "IMRL_PLUGIN_PATH='" + plugins.string() + ":" + copies.string() + "'";

  const command_result listing = host("plugins", environment);
  EXPECT_EQ(listing.status, 0) << listing.output;
  const std::size_t row = listing.output.find("\ntest/faulty-world-v1 ");
  ASSERT_NE(row, std::string::npos) << listing.output;
  const std::string good = listing.output.substr(row + 1, listing.output.find('\n', row + 1) - row - 1);
  EXPECT_NE(good.find(" environment "), std::string::npos) << good;
  EXPECT_NE(good.find((plugins / "faulty_world.so").string()), std::string::npos) << good;
  for (const std::string& line :
       {"  " + (plugins / "half.so").string() + ": [imrl.loader.truncated] cannot load",
        "  " + (plugins / "needs.so").string() + ": [imrl.loader.missing_dependency] cannot load",
        "  " + (plugins / "readme.so").string() + ": [imrl.loader.not_a_library] cannot load",
        "  " + (copies / "faulty_world.so").string() + ": duplicate id test/faulty-world-v1: already provided by " +
            (plugins / "faulty_world.so").string()})
    EXPECT_NE(listing.output.find(line), std::string::npos) << line << "\n" << listing.output;

  const command_result json = host("plugins --json", environment);
  ASSERT_EQ(json.status, 0) << json.output;
  std::size_t broken = 0;
  for (const auto& entry : nlohmann::json::parse(json.output)) broken += entry.at("status") == "broken" ? 1 : 0;
  EXPECT_EQ(broken, 4U);

  // A manifest using the good plugin runs, whatever lies beside it.
  nlohmann::json doc = nlohmann::json::parse(read_file(manifest("beside", nlohmann::json::object(),
                                                                nlohmann::json::object(), 300, 1)));
  doc.erase("plugin_path");
  write_file(path("beside.json"), doc.dump());
  const command_result run =
      host("run '" + path("beside.json").string() + "' --no-plot --out '" + (root_ / "run").string() + "'", environment);
  EXPECT_EQ(run.status, 0) << run.output;
}

TEST_F(Host, CheckingABrokenFileFailsItsLoadCheckWithTheLoadersReason) {
  const std::string image = read_file(FAULTY_WORLD_PLUGIN);
  const fs::path half = path("half.so");
  write_file(half, image.substr(0, image.size() / 2));
  const command_result check = host("check --json '" + half.string() + "'");
  EXPECT_EQ(check.status, 1) << check.output;
  const auto report = nlohmann::json::parse(check.output.substr(check.output.find('[')));
  const auto& load = report.at(0).at("checks").at(0);
  EXPECT_EQ(load.at("name"), "plugin.load");
  EXPECT_EQ(load.at("result"), "fail");
  EXPECT_EQ(load.at("actual"), "[imrl.loader.truncated] the file is truncated: it has " +
                                   std::to_string(image.size() / 2) + " bytes but its ELF headers describe at least " +
                                   std::to_string(image.size()) + " (an interrupted copy or build?); build or copy it again");
}

TEST_F(Host, AnEmptyOutAndAnOutThroughASymlinkLoopAreInputErrors) {
  const fs::path m = manifest("out", nlohmann::json::object(), nlohmann::json::object(), 100, 1);
  const command_result empty = host("run '" + m.string() + "' --no-plot --out ''");
  EXPECT_EQ(empty.status, 2) << empty.output;
  EXPECT_EQ(last_line(empty.output),
            "imrl: [imrl.run.output_path] --out \"\": an empty path names no run directory; give the run directory's "
            "path");
  EXPECT_FALSE(fs::exists(fs::current_path() / "runs" / "out")) << "--out '' ran into runs/<name>";

  const fs::path loop = root_ / "loop";
  fs::create_symlink(loop, loop);
  for (const fs::path& out : {loop, loop / "below"}) {
    for (const std::string command : {"run --no-plot", "validate"}) {
      const command_result refused = host(command + " '" + m.string() + "' --out '" + out.string() + "'");
      EXPECT_EQ(refused.status, 2) << refused.output;
      EXPECT_EQ(last_line(refused.output),
                "imrl: [imrl.run.output_path] the run directory " + out.string() +
                    " cannot be made: its path leads through a loop of symbolic links; give another --out, or "
                    "remove the loop");
    }
  }
}

TEST_F(Host, NewRefusesANameThatIsNotAnIdentifierSayingWhatItMayBe) {
  const command_result made = host("new motivation 'Bell Bonus' '" + path("skeleton").string() + "'");
  EXPECT_EQ(made.status, 2) << made.output;
  EXPECT_EQ(made.output, "imrl: [imrl.new.name] 'Bell Bonus' is not a plugin name: give NAME or NAMESPACE/NAME in "
                         "lowercase letters, digits, '-' and '_', starting with a letter, e.g. mylab/event-bonus\n");
  EXPECT_FALSE(fs::exists(path("skeleton")));
}

} // namespace
