// Runs the real `imrl` host on small manifests and checks what it writes.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct command_result {
  int status;
  std::string output; // stdout and stderr together
};

command_result host(const std::string& args) {
  const std::string command = std::string("'") + IMRL_HOST + "' " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;) out.append(buf.data(), n);
  const int raw = ::pclose(pipe);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, out};
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string data(const std::string& name) { return std::string(IMRL_E2E_DATA) + "/" + name; }

class e2e : public ::testing::Test {
protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("imrl-e2e-") + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path out(const std::string& name) const { return dir_ / name; }
  fs::path dir_;
};

// Everything but provenance.json (timestamps) and runs.csv (wall times), which must not depend on
// the number of threads or on the run; manifest.resolved.json also records the run directory.
const std::array<const char*, 5> deterministic_files{"episodes.csv", "intrinsic.csv", "evaluation.csv", "summary.json",
                                                     "learner.csv"};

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
  EXPECT_EQ(first_line("evaluation.csv"), "variant,seed,step,event,steps,achieved");
  EXPECT_EQ(first_line("intrinsic.csv"), "variant,seed,step,event,reward,raw_0");
  EXPECT_EQ(first_line("episodes.csv"), "variant,seed,episode,start_step,steps,return_ext,return_int");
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
  EXPECT_EQ(learner[0], "variant,seed,step,decisions,episodes,option_count,steps");
  EXPECT_EQ(learner[5].substr(0, 17), "intrinsic-reward-");
  EXPECT_NE(learner[5].find(",0,1100,"), std::string::npos) << learner[5];
  const auto options = lines("learner_options.csv");
  EXPECT_EQ(options.at(0), "variant,seed,step,calls,created_at_step,event,event_id,initiation_set_size,invocations,"
                           "model_updates,steps_executed,termination_states");
  EXPECT_GT(options.size(), 1U);
  const auto calls = lines("learner_option_calls.csv");
  EXPECT_EQ(calls.at(0), "variant,seed,step,callee,caller,calls");
  // Without options in the behaviour, the behaviour invokes none.
  for (const std::string& line : calls) {
    if (line.starts_with("no-behavior-options,") && line.find(",behavior,") != std::string::npos) {
      EXPECT_TRUE(line.ends_with(",behavior,0")) << line;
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

} // namespace
