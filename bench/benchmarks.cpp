#include "benchmarks.hpp"

#include "continuous.hpp"
#include "event_grid.hpp"
#include "signals.hpp"
#include "layers.hpp"
#include "minigrid_bench.hpp"

#include <imrl/random.hpp>
#include <imrl/registry/registry.hpp>
#include <imrl/runtime/manifest.hpp>
#include <imrl/runtime/runner.hpp>

#include <options.hpp>
#include <playworld.hpp>
#include <salient_novelty.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <memory>
#include <set>
#include <stdexcept>

namespace imrl::bench {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr std::int64_t paper_steps = 25'000;
constexpr std::int64_t smoke_steps = 500;

/// Resolves the plugins linked into this binary by id, and every other id through `fallback`.
class linked_resolver final : public runtime::plugin_resolver {
public:
  linked_resolver(const std::vector<const plugin_descriptor*>& linked, runtime::plugin_resolver* fallback)
      : fallback_(fallback) {
    for (const plugin_descriptor* d : linked) linked_.push_back(runtime::loaded_plugin::from_descriptor(*d));
  }
  void append_search_path(const std::vector<fs::path>& dirs) override {
    if (fallback_ != nullptr) fallback_->append_search_path(dirs);
  }
  std::shared_ptr<const runtime::loaded_plugin> resolve(std::string_view id) override {
    for (const auto& p : linked_) {
      if (p->id() == id) return p;
    }
    if (fallback_ != nullptr) return fallback_->resolve(id);
    throw runtime::user_error("registry.unknown_id", fmt::format("{} is not linked into imrl-bench", id));
  }

private:
  std::vector<std::shared_ptr<const runtime::loaded_plugin>> linked_;
  runtime::plugin_resolver* fallback_;
};

/// The in-tree plugins only: the built-in folder, whatever IMRL_PLUGIN_PATH says.
registry::registry in_tree(const context& ctx) { return registry::registry({ctx.plugin_dir}); }

/// The paper's manifest with `patch` merged in (RFC 7386), resolved through `resolver`.
runtime::manifest paper_with(const context& ctx, const json& patch, runtime::plugin_resolver& resolver) {
  const runtime::manifest_source source = runtime::read_manifest_file(ctx.manifest);
  json doc = runtime::parse_manifest(source);
  doc.merge_patch(patch);
  return runtime::resolve_manifest(doc, source, resolver);
}

/// The paper's agent without evaluation, for `steps` steps per run.
json training_only(std::int64_t steps) { return {{"steps", steps}, {"evaluation", {{"enabled", false}}}}; }

runtime::run_result run_checked(const runtime::manifest& m, std::uint64_t seed_index) {
  runtime::run_result r = runtime::run_one(m.variants.front(), m.root_seed, seed_index);
  if (!r.ok) throw std::runtime_error(fmt::format("{} seed {} failed: {}", m.name, seed_index, r.error));
  return r;
}

/// Runs seed indices 0 .. runs-1 of `m`, the body of one repetition.
std::function<void()> runs_of(const runtime::manifest& m, int runs) {
  return [&m, runs] {
    for (int s = 0; s < runs; ++s) (void)run_checked(m, static_cast<std::uint64_t>(s));
  };
}

/// Options the learner formed in a run: one per distinct salient event that occurred.
std::size_t options_formed(const runtime::run_result& r) {
  std::set<event_id> events;
  for (const runtime::intrinsic_row& row : r.intrinsic) events.insert(row.event);
  return events.size();
}

summary per_second(const std::vector<double>& seconds, double work, double unit) {
  std::vector<double> rates;
  for (double s : seconds) rates.push_back(work / s / unit);
  return summarize(rates);
}

summary scaled(const std::vector<double>& seconds, double factor) {
  std::vector<double> values;
  for (double s : seconds) values.push_back(s * factor);
  return summarize(values);
}


// ---------------------------------------------------------------------------------------------

void environment_rates(const context& ctx, const reporter& report) {
  registry::registry reg = in_tree(ctx);
  const std::int64_t steps = ctx.smoke ? 10'000 : 2'000'000;
  std::vector<std::string> failed;
  for (const registry::entry& e : reg.scan()) {
    if (e.status != registry::entry_status::ok || e.plugin->kind() != plugin_kind::environment) continue;
    try {
      const std::shared_ptr<environment> env = e.plugin->make_environment(defaults_of(e.plugin->descriptor()));
      const environment_spec& spec = env->spec();
      rng random(1);
      (void)env->reset(1);
      bool ended = false;
      const auto body = [&] {
        for (std::int64_t i = 0; i < steps; ++i) {
          if (ended) (void)env->reset();
          const step_result r = env->step(static_cast<action_id>(random.below(static_cast<std::uint64_t>(spec.action_count))));
          ended = r.terminated || r.truncated;
        }
      };
      report({"environment", e.id, per_second(time_repetitions(ctx.timing, body), static_cast<double>(steps), 1e6),
              "M steps/s",
              fmt::format("{} states, {} actions, {} events", spec.state_count, spec.action_count, spec.events.size())});
    } catch (const std::exception& error) {
      failed.push_back(fmt::format("{}: {}", e.id, error.what()));
    }
  }
  if (!failed.empty()) throw std::runtime_error(fmt::format("{}", fmt::join(failed, "; ")));
}

void agent_rates(const context& ctx, const reporter& report) {
  registry::registry reg = in_tree(ctx);
  linked_resolver linked({&playworld::descriptor(), &options::descriptor(), &salient_novelty::descriptor()}, nullptr);
  const std::int64_t steps = ctx.smoke ? smoke_steps : paper_steps;
  const int runs = ctx.smoke ? 1 : 10;
  const runtime::manifest through_plugins = paper_with(ctx, training_only(steps), reg);
  const runtime::manifest linked_in = paper_with(ctx, training_only(steps), linked);
  const auto [plugin_seconds, linked_seconds] =
      time_pairs(ctx.timing, runs_of(through_plugins, runs), runs_of(linked_in, runs));
  const double work = static_cast<double>(steps) * runs;
  report({"agent", fmt::format("through plugins, {} runs of {} steps", runs, steps),
          per_second(plugin_seconds, work, 1e6), "M steps/s", "target >= 5"});
  report({"agent", "linked statically, the same runs", per_second(linked_seconds, work, 1e6), "M steps/s", ""});
  std::vector<double> overhead;
  for (std::size_t i = 0; i < plugin_seconds.size(); ++i)
    overhead.push_back(100.0 * (plugin_seconds[i] / linked_seconds[i] - 1.0));
  report({"agent", "plugin boundary overhead, paired repetitions", summarize(overhead), "%", "target <= 5"});

  // Creating a run's components, its tables and its result vectors: a one-step run.
  const runtime::manifest setup = paper_with(ctx, training_only(1), reg);
  const int setup_runs = ctx.smoke ? 1 : 50;
  report({"agent", "setup of one run (a one-step run)",
          scaled(time_repetitions(ctx.timing, runs_of(setup, setup_runs)), 1e6 / setup_runs), "us", ""});

  const std::int64_t long_steps = ctx.smoke ? smoke_steps : 10 * paper_steps;
  const runtime::manifest long_run = paper_with(ctx, training_only(long_steps), reg);
  report({"agent", fmt::format("through plugins, one run of {} steps", long_steps),
          per_second(time_repetitions(ctx.timing, runs_of(long_run, 1)), static_cast<double>(long_steps), 1e6),
          "M steps/s", "setup amortised"});
}

/// Times `argv` as a child process, the run directory `out` removed before each repetition.
std::vector<child_usage> time_child(const context& ctx, const std::vector<std::string>& argv, const fs::path& out) {
  std::vector<child_usage> timed;
  for (int i = 0; i < ctx.timing.warmups + ctx.timing.repetitions; ++i) {
    fs::remove_all(out);
    const child_usage u = run_child(argv);
    if (u.exit_status != 0)
      throw std::runtime_error(fmt::format("{} exited with status {}", fmt::join(argv, " "), u.exit_status));
    if (i >= ctx.timing.warmups) timed.push_back(u);
  }
  fs::remove_all(out);
  return timed;
}

std::vector<std::string> host_run(const context& ctx, const fs::path& out, int seeds) {
  std::vector<std::string> argv{ctx.host.string(), "run", ctx.manifest.string(), "--seeds", std::to_string(seeds),
                                "--out", out.string(), "--no-plot"};
  if (ctx.smoke) {
    argv.emplace_back("--set");
    argv.push_back(fmt::format("/steps={}", smoke_steps));
  }
  return argv;
}

void paper_experiment(const context& ctx, const reporter& report) {
  registry::registry reg = in_tree(ctx);
  const runtime::manifest m = paper_with(ctx, ctx.smoke ? json{{"steps", smoke_steps}} : json::object(), reg);
  const runtime::experiment& e = m.variants.front();
  report({"paper", fmt::format("one seed in process: {} steps, {} evaluations", e.steps, e.steps / e.evaluation.every),
          scaled(time_repetitions(ctx.timing, runs_of(m, 1)), 1e3), "ms", "target <= 20"});

  const fs::path out = ctx.scratch / "paper";
  std::vector<double> seconds;
  for (const child_usage& u : time_child(ctx, host_run(ctx, out, 1), out)) seconds.push_back(u.seconds);
  report({"paper", "one seed, the whole imrl run command (start, load, run, write)", scaled(seconds, 1e3), "ms",
          "--no-plot"});
}

void sweep(const context& ctx, const reporter& report) {
  const int seeds = ctx.smoke ? 2 : 100;
  // The run directory on disk, as a user has it, and in memory, which takes the disk's write speed
  // out of the figure and leaves the host's own cost.
  std::vector<std::pair<std::string, fs::path>> places{{"run directory on disk", ctx.scratch}};
  if (!ctx.memory_scratch.empty()) places.emplace_back("run directory in memory (tmpfs)", ctx.memory_scratch);
  for (const auto& [place, folder] : places) {
    for (const int jobs : {1, 2}) {
      const fs::path out = folder / "sweep";
      std::vector<std::string> argv = host_run(ctx, out, seeds);
      argv.insert(argv.end(), {"--jobs", std::to_string(jobs)});
      std::vector<double> seconds, megabytes;
      for (const child_usage& u : time_child(ctx, argv, out)) {
        seconds.push_back(u.seconds);
        megabytes.push_back(static_cast<double>(u.peak_rss_kib) * 1024.0 / 1e6);
      }
      const std::string name = fmt::format("{} seeds, --jobs {}, {}", seeds, jobs, place);
      report({"sweep", name + ": wall time", scaled(seconds, 1.0), "s", jobs == 2 ? "target <= 1.5" : ""});
      report({"sweep", name + ": peak resident memory", summarize(megabytes), "MB",
              jobs == 2 ? "target <= 100" : ""});
    }
  }
}

void room_scaling(const context& ctx, const reporter& report) {
  registry::registry reg = in_tree(ctx);
  const std::int64_t steps = ctx.smoke ? smoke_steps : paper_steps;
  const int runs = ctx.smoke ? 1 : 4;
  const std::vector<int> sides = ctx.smoke ? std::vector<int>{5, 50} : std::vector<int>{5, 10, 20, 30, 40, 50};
  double smallest = 0.0;
  for (const int side : sides) {
    const json rooms = {{"environment", {{"params", {{"room_width", side}, {"room_height", side}}}}}};
    json patch = training_only(steps);
    patch.merge_patch(rooms);
    const runtime::manifest m = paper_with(ctx, patch, reg);
    json setup_patch = training_only(1);
    setup_patch.merge_patch(rooms);
    const runtime::manifest setup = paper_with(ctx, setup_patch, reg);
    const summary per_step = scaled(time_repetitions(ctx.timing, runs_of(m, runs)), 1e9 / (static_cast<double>(steps) * runs));
    const summary setup_us = scaled(time_repetitions(ctx.timing, runs_of(setup, runs)), 1e6 / runs);
    if (smallest == 0.0) smallest = per_step.median;
    const state_id states = m.variants.front().environment.library->make_environment(m.variants.front().environment.params)->spec().state_count;
    report({"rooms", fmt::format("{0}x{0} rooms, {1} states: cost per step of {2}-step runs", side, states, steps),
            per_step, "ns",
            fmt::format("{:.2f}x the {}x{} rooms; setup {:.0f} us of each run; {} options", per_step.median / smallest,
                        sides.front(), sides.front(), setup_us.median, options_formed(run_checked(m, 0)))});
  }
}

void event_scaling(const context& ctx, const reporter& report) {
  registry::registry reg = in_tree(ctx);
  linked_resolver resolver({&event_grid_descriptor()}, &reg);
  const std::int64_t steps = ctx.smoke ? smoke_steps : paper_steps;
  const int runs = ctx.smoke ? 1 : 4;
  constexpr int side = 24;
  const std::vector<int> counts = ctx.smoke ? std::vector<int>{1, 64} : std::vector<int>{1, 2, 4, 8, 16, 32, 64};
  double fewest = 0.0;
  for (const int events : counts) {
    json patch = training_only(steps);
    patch["environment"] = {{"plugin", "bench/event-grid-v1"}, {"params", {{"side", side}, {"events", events}}}};
    const runtime::manifest m = paper_with(ctx, patch, resolver);
    const summary per_step = scaled(time_repetitions(ctx.timing, runs_of(m, runs)), 1e9 / (static_cast<double>(steps) * runs));
    if (fewest == 0.0) fewest = per_step.median;
    report({"events", fmt::format("{0}x{0} grid, {1} salient cells: cost per step of {2}-step runs", side, events, steps),
            per_step, "ns",
            fmt::format("{:.2f}x one event; {} options", per_step.median / fewest, options_formed(run_checked(m, 0)))});
  }
}

} // namespace

const std::vector<group>& groups() {
  static const std::vector<group> all{
      {"environment", "step rate of every in-tree environment, random actions", environment_rates},
      {"agent", "the paper's agent on the playworld, evaluation off: through plugins and linked in", agent_rates},
      {"paper", "the paper's experiment for one seed, in process and as the imrl command", paper_experiment},
      {"sweep", "100 seeds of the paper's experiment with the imrl command, --jobs 1 and 2", sweep},
      {"rooms", "cost per agent step as the playworld's rooms grow from 5x5 to 50x50", room_scaling},
      {"events", "cost per agent step as the number of salient events (options) grows", event_scaling},
      {"signals", "feature-space signals' cost per step on 16 features; RND against PyTorch", feature_signal_costs},
      {"cluster", "imrl gather of a 2,000-run directory against imrl run's writing of the same files", gathering},
      {"continuous", "the continuous playworld alone, grid-v1's encodings, the paper's agent over grid-v1",
       continuous_rates},
      {"layers", "tile-coding-v1, linear-q-lambda-v1 over 8 tilings, growing-map-v1 at 100 to 10,000 nodes",
       layer_rates},
      {"minigrid", "imrl/minigrid-v1: random steps with the view on 3 worlds, each family's reset, against Farama's",
       minigrid_rates},
  };
  return all;
}

nlohmann::json defaults_of(const plugin_descriptor& d) {
  nlohmann::json params = nlohmann::json::object();
  for (const param_spec& p : d.params) params[p.name] = nlohmann::json::parse(p.default_json);
  return params;
}

} // namespace imrl::bench
