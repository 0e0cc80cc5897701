#include "continuous.hpp"

#include <imrl/random.hpp>
#include <imrl/registry/registry.hpp>
#include <imrl/runtime/manifest.hpp>
#include <imrl/runtime/runner.hpp>

#include <continuous_playworld.hpp>
#include <grid.hpp>

#include <fmt/format.h>

#include <ctime>
#include <memory>
#include <stdexcept>
#include <vector>

namespace imrl::bench {

namespace {

using json = nlohmann::json;

/// `steps` uniformly random actions, reset after a truncated step, as the `environment` group does.
std::function<void()> random_walk(environment& env, std::int64_t steps) {
  return [&env, steps] {
    rng random(1);
    (void)env.reset(1);
    bool ended = false;
    for (std::int64_t i = 0; i < steps; ++i) {
      if (ended) (void)env.reset();
      ended = env.step(static_cast<action_id>(random.below(continuous_playworld::continuous_playworld::action_count)))
                  .truncated;
    }
  };
}

void report_pair(const reporter& report, const std::string& name, const timings& t, double work,
                 const std::string& unit, const std::string& note) {
  report({"continuous", name + ", wall time", rate(t.wall, work, 1e6), unit, note});
  report({"continuous", name + ", CPU time", rate(t.cpu, work, 1e6), unit, "the same repetitions"});
}

} // namespace

void continuous_rates(const context& ctx, const reporter& report) {
  const std::int64_t steps = ctx.smoke ? 10'000 : 5'000'000;
  const double work = static_cast<double>(steps);
  const plugin_descriptor& world = continuous_playworld::descriptor();

  const std::unique_ptr<environment> linked = world.make_environment(defaults_of(world));
  report_pair(report, "continuous-playworld-v1 alone, random actions, linked in",
              time_wall_and_cpu(ctx.timing, random_walk(*linked, steps)), work, "M steps/s", "target >= 10");

  registry::registry reg({ctx.plugin_dir});
  const std::shared_ptr<const runtime::loaded_plugin> plugin = reg.resolve(world.id);
  const std::shared_ptr<environment> loaded = plugin->make_environment(defaults_of(world));
  report_pair(report, "continuous-playworld-v1 alone, random actions, through its plugin library",
              time_wall_and_cpu(ctx.timing, random_walk(*loaded, steps)), work, "M steps/s", "target >= 10");

  json with_tv = defaults_of(world);
  with_tv["tv"] = true;
  const std::unique_ptr<environment> tv = world.make_environment(with_tv);
  report_pair(report, "the same with the screen (tv, 4 numbers)",
              time_wall_and_cpu(ctx.timing, random_walk(*tv, steps)), work, "M steps/s", "");

  // The grid of manifests/continuous-playworld.json over observations of a random walk.
  const std::int64_t observations = ctx.smoke ? 1'000 : 100'000;
  std::vector<std::vector<double>> recorded;
  {
    rng random(2);
    observation obs = linked->reset(2);
    for (std::int64_t i = 0; i < observations; ++i) {
      recorded.emplace_back(obs.features.begin(), obs.features.end());
      const step_result r = linked->step(static_cast<action_id>(random.below(9)));
      obs = r.truncated ? linked->reset() : r.obs;
    }
  }
  const json grid_params = {{"features", json::array({{{"name", "x"}, {"bins", 10}},
                                                      {{"name", "y"}, {"bins", 5}},
                                                      {{"name", "heading_cos"}, {"bins", 3}},
                                                      {{"name", "heading_sin"}, {"bins", 3}},
                                                      {{"name", "light"}, {"bins", 2}},
                                                      {{"name", "door"}, {"bins", 2}}})},
                            {"bins", 2}};
  const std::unique_ptr<representation> layer =
      grid::descriptor().make_representation(grid_params, representation_context{linked->spec(), 1});
  const int passes = ctx.smoke ? 1 : 50;
  state_id sum = 0;
  const timings encodings = time_wall_and_cpu(ctx.timing, [&] {
    for (int p = 0; p < passes; ++p)
      for (const std::vector<double>& f : recorded)
        sum += layer->encode(observation{0, f, {}}).state;
  });
  if (sum < 0) throw std::logic_error("grid-v1 gave a negative state id");
  report_pair(report, "grid-v1 encodings, 6 features, 1,800 states", encodings,
              static_cast<double>(observations) * passes, "M encodings/s", "");

  // The paper's agent over the grid, as manifests/continuous-playworld.json has it, evaluation off.
  const std::filesystem::path manifest_path = ctx.manifest.parent_path() / "continuous-playworld.json";
  const runtime::manifest_source source = runtime::read_manifest_file(manifest_path);
  json doc = runtime::parse_manifest(source);
  const std::int64_t agent_steps = ctx.smoke ? 500 : 50'000;
  const int runs = ctx.smoke ? 1 : 4;
  doc.merge_patch({{"steps", agent_steps}, {"evaluation", {{"enabled", false}}}, {"variants", nullptr}});
  const runtime::manifest m = runtime::resolve_manifest(doc, source, reg);
  const timings agent = time_wall_and_cpu(ctx.timing, [&] {
    for (int s = 0; s < runs; ++s) {
      const runtime::run_result r = runtime::run_one(m.variants.front(), m.root_seed, static_cast<std::uint64_t>(s));
      if (!r.ok) throw std::runtime_error(fmt::format("{} seed {} failed: {}", m.name, s, r.error));
    }
  });
  report_pair(report,
              fmt::format("the paper's agent over grid-v1 through plugins, {} runs of {} steps", runs, agent_steps),
              agent, static_cast<double>(agent_steps) * runs, "M steps/s", "target >= 2");
}

} // namespace imrl::bench
