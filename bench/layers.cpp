#include "layers.hpp"

#include <imrl/random.hpp>

#include <continuous_playworld.hpp>
#include <growing_map.hpp>
#include <linear_q_lambda.hpp>
#include <tile_coding.hpp>

#include <fmt/format.h>

#include <ctime>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace imrl::bench {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

/// The tile coder of the linear variants of manifests/continuous-playworld.json: 8 tilings of the
/// position, the heading, the light and the door, hashed into 32,768 tiles.
const json tile_params = {{"features", {"x", "y", "heading_cos", "heading_sin", "light", "door"}},
                          {"tilings", 8},
                          {"tiles", 8},
                          {"size", 32768}};

/// Feature vectors of a random walk in the continuous playworld.
std::vector<std::vector<double>> random_walk(environment& world, std::int64_t count) {
  std::vector<std::vector<double>> recorded;
  rng random(2);
  observation obs = world.reset(2);
  for (std::int64_t i = 0; i < count; ++i) {
    recorded.emplace_back(obs.features.begin(), obs.features.end());
    const step_result r =
        world.step(static_cast<action_id>(random.below(static_cast<std::uint64_t>(world.spec().action_count))));
    obs = r.truncated ? world.reset() : r.obs;
  }
  return recorded;
}

/// `steps` steps of the linear learner over the tile coder on the world, the loop the runner runs
/// (encode, act, step, encode, observe), without signals or evaluation.
std::function<void()> linear_agent(environment& world, representation& layer, const environment_spec& layer_spec,
                                   std::int64_t steps) {
  return [&world, &layer, &layer_spec, steps] {
    const plugin_descriptor& d = linear_q_lambda::descriptor();
    json params = defaults_of(d);
    params["gamma"] = 0.9;
    params["lambda"] = 0.9;
    const std::unique_ptr<learner> agent = d.make_learner(params, learner_context{layer_spec, 3});
    std::vector<feature_index> current;
    const auto start = [&](const observation& world_obs) {
      const observation encoded = layer.encode(world_obs);
      current.assign(encoded.active.begin(), encoded.active.end());
      agent->begin_episode(observation{0, {}, current});
    };
    start(world.reset(4));
    for (std::int64_t i = 0; i < steps; ++i) {
      const observation obs{0, {}, current};
      const action_id a = agent->act(obs);
      const step_result r = world.step(a);
      transition t;
      t.obs = obs;
      t.action = a;
      t.next_obs = layer.encode(r.obs);
      t.reward_ext = r.reward_ext;
      t.events = r.events;
      t.truncated = r.truncated;
      t.terminated = r.terminated;
      t.step = i;
      agent->observe(t);
      if (r.truncated || r.terminated)
        start(world.reset());
      else
        current.assign(t.next_obs.active.begin(), t.next_obs.active.end());
    }
  };
}

} // namespace

void layer_rates(const context& ctx, const reporter& report) {
  const plugin_descriptor& world_plugin = continuous_playworld::descriptor();
  const std::unique_ptr<environment> world = world_plugin.make_environment(defaults_of(world_plugin));

  // The tile coder alone over a recorded random walk.
  const std::vector<std::vector<double>> recorded = random_walk(*world, ctx.smoke ? 1'000 : 100'000);
  const plugin_descriptor& tiles = tile_coding::descriptor();
  const std::unique_ptr<representation> coder =
      tiles.make_representation(tile_params, representation_context{world->spec(), 1});
  const int passes = ctx.smoke ? 1 : 50;
  std::uint64_t sum = 0;
  const std::vector<double> encodings = cpu_repetitions(ctx.timing, [&] {
    for (int p = 0; p < passes; ++p)
      for (const std::vector<double>& f : recorded)
        sum += coder->encode(observation{0, f}).active[7];
  });
  if (sum == 0) throw std::logic_error("tile-coding-v1 gave no tiles");
  report({"layers", "tile-coding-v1 encodings, 6 features, 8 tilings, 32,768 tiles (hashed)",
          rate(encodings, static_cast<double>(recorded.size()) * passes, 1e6), "M encodings/s",
          "target >= 5; CPU time"});

  // The linear learner over the tile coder on the world, linked in.
  environment_spec layer_spec = world->spec();
  layer_spec.state_count = 0;
  layer_spec.features.clear();
  layer_spec.sparse_features = coder->spec().sparse_features;
  const std::int64_t steps = ctx.smoke ? 2'000 : 2'000'000;
  const std::vector<double> agent = cpu_repetitions(ctx.timing, linear_agent(*world, *coder, layer_spec, steps));
  report({"layers", "linear-q-lambda-v1 over tile-coding-v1 (8 tilings) on continuous-playworld-v1, linked in",
          rate(agent, static_cast<double>(steps), 1e6), "M steps/s",
          "target >= 1; world, coder and learner; CPU time"});

  // The whole layered agent with RND as `imrl run` runs it (runner, world, tile coder, linear
  // learner, signal, records): explore-features.json's rnd variant, one seed, one job, no
  // evaluation; the rate from the run's own seconds in runs.csv.
  {
    std::ifstream source(ctx.manifest.parent_path() / "explore-features.json");
    json m = json::parse(source);
    m["variants"] = {{"rnd", m["variants"]["rnd"]}};
    m["baseline"] = "rnd";
    m["seeds"] = 1;
    const std::int64_t run_steps = ctx.smoke ? 2'000 : 200'000;
    m["steps"] = run_steps;
    m["evaluation"] = {{"enabled", false}};
    const fs::path dir = ctx.scratch / "layered-rnd";
    const fs::path file = ctx.scratch / "layered-rnd.json";
    std::ofstream(file) << m.dump(2);
    const std::vector<std::string> run{ctx.host.string(), "run", file.string(), "--out", dir.string(),
                                       "--jobs", "1", "--no-plot", "--force"};
    std::vector<double> rates;
    for (int i = 0; i < ctx.timing.warmups + ctx.timing.repetitions; ++i) {
      if (const child_usage u = run_child(run); u.exit_status != 0)
        throw std::runtime_error(fmt::format("{} exited with status {}", fmt::join(run, " "), u.exit_status));
      std::ifstream runs(dir / "runs.csv");
      std::string header, row;
      std::getline(runs, header);
      std::getline(runs, row);
      const double seconds = std::stod(row.substr(row.rfind(',') + 1));
      if (i >= ctx.timing.warmups) rates.push_back(static_cast<double>(run_steps) / seconds / 1e3);
    }
    report({"layers", "imrl run: continuous-playworld-v1, tile-coding-v1, linear-q-lambda-v1 and rnd-v1", summarize(rates),
            "k steps/s", "target >= 100; one run, one job; wall time"});
  }

  // The growing map's cost per step against its node count: a map of exactly n nodes (threshold 0
  // adds one per distinct observation), then encode (nearest two, links) and encode_frozen.
  const plugin_descriptor& map_plugin = growing_map::descriptor();
  const json map_features = {"x", "y", "heading_cos", "heading_sin", "light", "door"};
  for (const std::int64_t nodes : {100, 1'000, 10'000}) {
    json params = defaults_of(map_plugin);
    params["features"] = map_features;
    params["threshold"] = 0.0;
    params["max_nodes"] = nodes;
    const std::unique_ptr<representation> map =
        map_plugin.make_representation(params, representation_context{world->spec(), 1});
    rng random(5);
    std::vector<double> x(world->spec().features.size(), 0.0);
    const auto draw = [&] {
      for (std::size_t j = 0; j < x.size(); ++j) {
        const feature_spec& f = world->spec().features[j];
        x[j] = f.low + (f.high - f.low) * random.uniform();
      }
    };
    for (std::int64_t k = 0; k < nodes; ++k) {
      draw();
      (void)map->encode(observation{0, x});
    }
    if (map->report().at("nodes").get<std::int64_t>() != nodes) throw std::logic_error("the map did not fill");
    const std::int64_t queries = ctx.smoke ? 100 : std::max<std::int64_t>(2'000, 20'000'000 / nodes);
    std::vector<std::vector<double>> points;
    for (std::int64_t q = 0; q < queries; ++q) {
      draw();
      points.push_back(x);
    }
    state_id ids = 0;
    const std::vector<double> learning = cpu_repetitions(ctx.timing, [&] {
      for (const auto& p : points)
        ids += map->encode(observation{0, p}).state;
    });
    const std::vector<double> frozen = cpu_repetitions(ctx.timing, [&] {
      for (const auto& p : points)
        ids += map->encode_frozen(observation{0, p}).state;
    });
    if (ids < 0) throw std::logic_error("growing-map-v1 gave a negative state id");
    const auto micros = [&](const std::vector<double>& seconds) {
      std::vector<double> us;
      for (double s : seconds)
        us.push_back(s / static_cast<double>(queries) * 1e6);
      return summarize(us);
    };
    report({"layers", fmt::format("growing-map-v1 encode, 6 features, {} nodes", nodes), micros(learning), "us/step",
            "nearest two, link, Thales pruning; CPU time"});
    report({"layers", fmt::format("growing-map-v1 encode_frozen, 6 features, {} nodes", nodes), micros(frozen),
            "us/step", "nearest node; CPU time"});
  }
}

} // namespace imrl::bench
