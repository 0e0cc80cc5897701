// `imrl check` as a user runs it: files and ids, text and JSON, and its exit status.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace {

struct command_result {
  int status;
  std::string out;
};

/// Runs the host with `args` (and `environment` assignments before it); stdout only, unless
/// `with_stderr`.
command_result host(const std::string& args, const std::string& environment = "", bool with_stderr = false) {
  const std::string command = environment + " '" + IMRL_HOST + "' " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;)
    out.append(buf.data(), n);
  const int raw = ::pclose(pipe);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, out};
}

std::string fixture(const std::string& name) { return std::string("'") + FIXTURE_DIR + "/" + name + ".so'"; }

TEST(CheckCommand, AGoodPluginPassesWithStatusZero) {
  const auto r = host("check " + fixture("good_signal"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("fixture/good-signal-v1 (motivation, "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  pass  motivation.finite"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("15 passed, 0 failed, 0 skipped"), std::string::npos) << r.out;
}

TEST(CheckCommand, ABrokenPluginFailsWithStatusOneAndJsonSaysWhichCheck) {
  const auto r = host("check --json " + fixture("infinite_signal") + " " + fixture("good_world"));
  EXPECT_EQ(r.status, 1) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 2U);
  EXPECT_EQ(j[0]["id"], "fixture/infinite-signal-v1");
  EXPECT_EQ(j[0]["passed"], false);
  EXPECT_EQ(j[1]["passed"], true);
  int failed = 0;
  for (const auto& c : j[0]["checks"]) {
    if (c["result"] != "fail") continue;
    ++failed;
    EXPECT_EQ(c["name"], "motivation.finite");
    EXPECT_NE(c["actual"].get<std::string>().find("returned inf"), std::string::npos) << c.dump();
  }
  EXPECT_EQ(failed, 1);
}

TEST(CheckCommand, AKindOtherThanTheDescriptorsFailsTheLoadCheckSayingBoth) {
  const auto r = host("check --json --kind learner --only plugin.load " + fixture("good_signal"));
  EXPECT_EQ(r.status, 1) << r.out;
  const auto load = nlohmann::json::parse(r.out)[0]["checks"][0];
  EXPECT_EQ(load["name"], "plugin.load");
  EXPECT_EQ(load["result"], "fail");
  EXPECT_EQ(load["expected"], "a plugin of kind learner");
  EXPECT_EQ(load["actual"], "fixture/good-signal-v1 declares kind motivation");
  EXPECT_EQ(host("check --kind motivation --only plugin.load " + fixture("good_signal")).status, 0);
  EXPECT_EQ(host("check --kind widget " + fixture("good_signal")).status, 2) << "a bad command line is bad input";
}

TEST(CheckCommand, AnIdIsResolvedInTheSearchPath) {
  const auto r = host("check --only environment.rewards fixture/wide-world-v1", "IMRL_PLUGIN_PATH='" WORLDS_DIR "'");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("fixture/wide-world-v1 (environment, "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 passed, 0 failed, 0 skipped"), std::string::npos) << r.out;
}

TEST(CheckCommand, BadInputIsRefusedWithStatusTwo) {
  auto r = host("check no/such-plugin-v1", "", true);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("registry.unknown_id"), std::string::npos) << r.out;
  r = host("check ./not-here.so", "", true);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("is neither a plugin library file nor a plugin id"), std::string::npos) << r.out;
  r = host("check --only environment.determinsm " + fixture("good_world"), "", true);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("did you mean environment.determinism?"), std::string::npos) << r.out;
  r = host("check --params '[1]' " + fixture("good_world"), "", true);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--params must be a JSON object"), std::string::npos) << r.out;
}

TEST(CheckCommand, ParamsAreValidatedAsTheHostDoes) {
  const auto r = host("check --only params.bounds --params '{\"bonus\": -1}' " + fixture("good_signal"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("/motivation/0/params/bonus"), std::string::npos) << r.out;
}

/// The processes named forked-sleeper (the forking world's children) that are alive, not zombies.
std::vector<pid_t> forked_sleepers() {
  std::vector<pid_t> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    std::getline(stat, line);
    // pid (comm) state ...
    const std::size_t open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos || close + 2 >= line.size()) continue;
    if (line.substr(open + 1, close - open - 1) == "forked-sleeper" && line[close + 2] != 'Z')
      found.push_back(std::stoi(name));
  }
  return found;
}

TEST(CheckCommand, AProcessThePluginForksNeitherMakesACheckHangNorOutlivesIt) {
  const auto started = std::chrono::steady_clock::now();
  const auto r = host("check --timeout 5 --only environment.spec --only environment.rewards " + fixture("forking_world"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("endless loop"), std::string::npos) << r.out;
  EXPECT_LT(seconds, 5.0) << "no check waited for its time limit";
  // SIGKILL is delivered at once, but a killed process may take a moment to be gone.
  std::vector<pid_t> left = forked_sleepers();
  for (int tries = 0; !left.empty() && tries < 50; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    left = forked_sleepers();
  }
  EXPECT_TRUE(left.empty()) << left.size() << " forked processes outlived imrl check";
  for (const pid_t pid : left) ::kill(pid, SIGKILL);
}

} // namespace
