// Every reference trace recorded from Farama's MiniGrid replays from its layout to the same
// observations, rewards, terminated and truncated flags at every step.

#include "families.hpp"
#include "layout.hpp"
#include "minigrid.hpp"
#include "traces.hpp"
#include "world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace imrl::minigrid {
namespace {

using nlohmann::json;

std::vector<std::filesystem::path> trace_files() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(testing::trace_folder()))
    if (entry.path().string().ends_with(".jsonl.gz")) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<int> image_of(const world& w) {
  image view{};
  w.observe(view);
  return {view.begin(), view.end()};
}

TEST(Traces, TheRepositoryHoldsEveryRecordedEnvironment) {
  // 18 random-walk files and 8 planned ones, as recorded.
  EXPECT_EQ(trace_files().size(), 26U);
}

TEST(Traces, EveryStepOfEveryTraceReplaysExactly) {
  std::size_t steps = 0;
  std::size_t rewarded = 0;
  for (const auto& file : trace_files()) {
    for (const json& episode : testing::read_trace_file(file)) {
      const std::string name = testing::family_name_of(episode.at("env").get<std::string>());
      const family* f = find_family(name);
      ASSERT_NE(f, nullptr) << name;
      const std::string where = file.filename().string() + " seed " + std::to_string(episode.at("seed").get<int>());
      world w = world_from_layout(episode.at("layout"), f->see_through_walls);
      ASSERT_EQ(image_of(w), episode.at("first").at("image").get<std::vector<int>>()) << where << " at reset";
      ASSERT_EQ(w.direction(), episode.at("first").at("direction").get<int>()) << where;
      int t = 0;
      for (const json& step : episode.at("steps")) {
        const step_outcome out = w.step(step.at("action").get<int>());
        ++t;
        ASSERT_EQ(image_of(w), step.at("image").get<std::vector<int>>()) << where << " step " << t;
        ASSERT_EQ(w.direction(), step.at("direction").get<int>()) << where << " step " << t;
        ASSERT_EQ(out.reward, step.at("reward").get<double>()) << where << " step " << t;
        ASSERT_EQ(out.terminated, step.at("terminated").get<bool>()) << where << " step " << t;
        ASSERT_EQ(out.truncated, step.at("truncated").get<bool>()) << where << " step " << t;
        rewarded += out.reward > 0 ? 1 : 0;
        ++steps;
      }
    }
  }
  EXPECT_GT(steps, 60000U);
  // Every planned episode ends in success, and some random walks do.
  EXPECT_GT(rewarded, 40U);
}

TEST(Traces, ALayoutReadAndWrittenAgainIsTheSame) {
  for (const auto& file : trace_files())
    for (const json& episode : testing::read_trace_file(file)) {
      const json& layout = episode.at("layout");
      const world w = world_from_layout(layout, false);
      EXPECT_EQ(layout_of(w), layout) << file.filename() << " seed " << episode.at("seed");
    }
}

TEST(Traces, ThePluginGivesEveryTraceAsFeaturesWithTheDirectionLast) {
  // Through the environment interface, which leaves the features alone on a step that changes
  // nothing the agent sees: every step of every trace, so each kind of step is covered.
  const auto features_of = [](const observation& o) { return std::vector<double>(o.features.begin(), o.features.end()); };
  const auto expected = [](const json& record) {
    std::vector<double> f;
    for (const int v : record.at("image").get<std::vector<int>>()) f.push_back(v);
    f.push_back(record.at("direction").get<int>());
    return f;
  };
  for (const auto& file : trace_files())
    for (const json& episode : testing::read_trace_file(file)) {
      const std::string name = testing::family_name_of(episode.at("env").get<std::string>());
      minigrid_environment env(config_from_json({{"env", name},
                                                 {"layout", episode.at("layout")},
                                                 {"layout_seeds", json::array()},
                                                 {"max_steps", 0},
                                                 {"max_states", 1000000000000}}));
      const std::string where = file.filename().string() + " seed " + std::to_string(episode.at("seed").get<int>());
      ASSERT_EQ(features_of(env.reset(7)), expected(episode.at("first"))) << where;
      int t = 0;
      for (const json& step : episode.at("steps")) {
        const step_result r = env.step(step.at("action").get<int>());
        ++t;
        ASSERT_EQ(features_of(r.obs), expected(step)) << where << " step " << t;
        ASSERT_EQ(r.reward_ext, step.at("reward").get<double>()) << where << " step " << t;
        ASSERT_EQ(r.terminated, step.at("terminated").get<bool>()) << where << " step " << t;
        ASSERT_EQ(r.truncated, step.at("truncated").get<bool>()) << where << " step " << t;
      }
    }
}

} // namespace
} // namespace imrl::minigrid
