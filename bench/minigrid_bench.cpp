#include "minigrid_bench.hpp"

#include "benchmarks.hpp"

#include <imrl/random.hpp>
#include <imrl/registry/registry.hpp>

#include <minigrid.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace imrl::bench {

namespace {

using json = nlohmann::json;

/// The worlds stepped, with their targets in M steps/s.
struct stepped_world {
  const char* name;
  double target;
};
constexpr std::array<stepped_world, 3> stepped_worlds{{{"DoorKey-8x8", 10.0}, {"MultiRoom-N6", 5.0},
                                                       {"KeyCorridorS3R3", 5.0}}};

/// imrl/minigrid-v1's default parameters with `env` set to `world`.
json params_for(std::string_view world) {
  json params = defaults_of(minigrid::descriptor());
  params["env"] = std::string(world);
  return params;
}

/// `steps` uniformly random actions (of the 7) from imrl::rng through environment::step, which
/// builds the 148 features every step; reset after a terminated or truncated step. Each call
/// repeats the same work: the world is reset with seed 1 and the actions drawn from seed 1.
/// Returns the episodes that ended.
std::int64_t random_walk(environment& env, std::int64_t steps) {
  rng random(1);
  (void)env.reset(1);
  bool ended = false;
  std::int64_t episodes = 0;
  for (std::int64_t i = 0; i < steps; ++i) {
    if (ended) (void)env.reset();
    const step_result r = env.step(static_cast<action_id>(random.below(minigrid::action_count)));
    ended = r.terminated || r.truncated;
    episodes += ended ? 1 : 0;
  }
  return episodes;
}

/// Resets per repetition for a reset benchmark: enough for about 50 ms, measured once beforehand
/// so that every repetition does the same work.
std::int64_t resets_per_repetition(environment& env, bool smoke) {
  if (smoke) return 20;
  using clock = std::chrono::steady_clock;
  (void)env.reset(7);
  std::int64_t n = 0;
  const auto start = clock::now();
  double elapsed = 0.0;
  do {
    (void)env.reset();
    ++n;
    elapsed = std::chrono::duration<double>(clock::now() - start).count();
  } while (elapsed < 0.02 || n < 10);
  return std::clamp<std::int64_t>(std::llround(0.05 * static_cast<double>(n) / elapsed), 200, 2'000'000);
}

// --- Farama's MiniGrid, bench/peers/minigrid_farama.py ----------------------------------------

struct peer_result {
  std::string skipped;       ///< the peer's reason when it could not import Farama's MiniGrid
  std::string versions;      ///< its header: "minigrid=3.1.0 gymnasium=1.4.0 ..."
  std::array<double, stepped_worlds.size()> wall_rates{}; ///< steps per second of each world, wall time
  std::array<double, stepped_worlds.size()> cpu_rates{};  ///< the same in the process's CPU time
  std::array<double, stepped_worlds.size()> episodes{};
};

/// Runs the peer once over the three worlds, `steps` steps each, with $IMRL_PYTHON (else
/// /usr/bin/python3); it finds Farama's code through $IMRL_FARAMA_PATH, which it inherits.
peer_result farama_rates(std::int64_t steps) {
  const char* python = std::getenv("IMRL_PYTHON"); // the figure scripts' rule, as rnd_torch.py's
  std::string command = fmt::format("'{}' '{}/minigrid_farama.py' {}",
                                    python != nullptr && *python != '\0' ? python : "/usr/bin/python3",
                                    IMRL_BENCH_PEERS, steps);
  for (const stepped_world& w : stepped_worlds)
    command += fmt::format(" {}", w.name);
  command += " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error(fmt::format("cannot start {}", command));
  std::string output;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr)
    output += buffer.data();
  const int status = pclose(pipe);

  peer_result result;
  std::array<bool, stepped_worlds.size()> seen{};
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("skip: ", 0) == 0) {
      result.skipped = line.substr(6);
      return result;
    }
    if (line.rfind("farama ", 0) == 0) {
      result.versions = line.substr(7);
      continue;
    }
    std::istringstream fields(line);
    std::string name;
    double wall = 0.0, cpu = 0.0, episodes = 0.0;
    if (!(fields >> name >> wall >> cpu >> episodes)) continue; // a warning on stderr
    for (std::size_t w = 0; w < stepped_worlds.size(); ++w) {
      if (name == stepped_worlds[w].name) {
        result.wall_rates[w] = wall;
        result.cpu_rates[w] = cpu;
        result.episodes[w] = episodes;
        seen[w] = true;
      }
    }
  }
  if (status != 0 || std::find(seen.begin(), seen.end(), false) != seen.end())
    throw std::runtime_error(fmt::format("{} failed (status {}): {}", command, status, output));
  return result;
}

} // namespace

void minigrid_rates(const context& ctx, const reporter& report) {
  const plugin_descriptor& plugin = minigrid::descriptor();

  // Random steps with the observation, linked in (imrl_minigrid_impl), wall and CPU time.
  const std::int64_t steps = ctx.smoke ? 10'000 : 5'000'000;
  std::vector<std::unique_ptr<environment>> linked;
  for (const stepped_world& w : stepped_worlds) {
    linked.push_back(plugin.make_environment(params_for(w.name)));
    environment& env = *linked.back();
    std::int64_t episodes = 0;
    const timings t = time_wall_and_cpu(ctx.timing, [&] { episodes = random_walk(env, steps); });
    const std::string name = fmt::format("{}: random steps with the view, linked in", w.name);
    report({"minigrid", name + ", wall time", rate(t.wall, static_cast<double>(steps), 1e6), "M steps/s",
            fmt::format("target >= {:.0f}; {} episodes ended in {} steps", w.target, episodes, steps)});
    report({"minigrid", name + ", CPU time", rate(t.cpu, static_cast<double>(steps), 1e6), "M steps/s",
            "the same repetitions"});
  }

  // The same through the plugin's library, as a run loads it.
  registry::registry reg({ctx.plugin_dir});
  const std::shared_ptr<const runtime::loaded_plugin> library = reg.resolve(plugin.id);
  for (const stepped_world& w : stepped_worlds) {
    const std::shared_ptr<environment> env = library->make_environment(params_for(w.name));
    const timings t = time_wall_and_cpu(ctx.timing, [&] { (void)random_walk(*env, steps); });
    report({"minigrid", fmt::format("{}: the same through its plugin library, wall time", w.name),
            rate(t.wall, static_cast<double>(steps), 1e6), "M steps/s",
            fmt::format("target >= {:.0f}; CPU time {:.2f}", w.target,
                        rate(t.cpu, static_cast<double>(steps), 1e6).median)});
  }

  // One reset of every family: a new layout from the family's generator and its first observation.
  for (const minigrid::family& f : minigrid::families()) {
    const std::unique_ptr<environment> env = plugin.make_environment(params_for(f.name));
    const std::int64_t resets = resets_per_repetition(*env, ctx.smoke);
    const timings t = time_wall_and_cpu(ctx.timing, [&] {
      (void)env->reset(1);
      for (std::int64_t i = 1; i < resets; ++i)
        (void)env->reset();
    });
    const auto* world = dynamic_cast<const minigrid::minigrid_environment*>(env.get());
    const std::string grid = world != nullptr ? fmt::format("{}x{} grid", world->current().width(),
                                                            world->current().height())
                                              : std::string("grid");
    // The CPU time is the figure (as in the `layers` group): on a shared machine a reset's wall time
    // is mostly the waits for a core; the wall time's median is in the note.
    const double per_reset = 1e6 / static_cast<double>(resets);
    const summary cpu = summarize(t.cpu);
    report({"minigrid", fmt::format("{}: one reset (a new layout and its view), CPU time", f.name),
            {cpu.median * per_reset, cpu.min * per_reset, cpu.max * per_reset}, "us",
            fmt::format("{}; {} resets per repetition; wall time {:.3g} us", grid, resets,
                        summarize(t.wall).median * per_reset)});
  }

  // Farama's MiniGrid on the same worlds, paired with ours in each repetition (the order alternates).
  const std::int64_t our_steps = ctx.smoke ? 10'000 : 2'000'000;
  const std::int64_t peer_steps = ctx.smoke ? 300 : 20'000;
  const std::size_t n = stepped_worlds.size();
  std::vector<std::vector<double>> ours(n), theirs(n), theirs_cpu(n), ratios(n), cpu_ratios(n);
  std::vector<double> episodes(n);
  std::string versions;
  for (int rep = 0; rep < ctx.timing.warmups + ctx.timing.repetitions; ++rep) {
    std::array<double, stepped_worlds.size()> our_rates{}, our_cpu_rates{};
    const auto run_ours = [&] {
      for (std::size_t w = 0; w < n; ++w) {
        const double cpu_start = thread_cpu_seconds();
        const double wall =
            time_repetitions(protocol{0, 1}, [&] { (void)random_walk(*linked[w], our_steps); }).front();
        our_cpu_rates[w] = static_cast<double>(our_steps) / (thread_cpu_seconds() - cpu_start);
        our_rates[w] = static_cast<double>(our_steps) / wall;
      }
    };
    peer_result peer;
    if (rep % 2 == 0) {
      run_ours();
      peer = farama_rates(peer_steps);
    } else {
      peer = farama_rates(peer_steps);
      run_ours();
    }
    if (!peer.skipped.empty()) {
      report({"minigrid", "Farama's MiniGrid (bench/peers/minigrid_farama.py)", {}, "x", "skipped: " + peer.skipped});
      return;
    }
    versions = peer.versions;
    if (rep < ctx.timing.warmups) continue;
    for (std::size_t w = 0; w < n; ++w) {
      ours[w].push_back(our_rates[w] / 1e6);
      theirs[w].push_back(peer.wall_rates[w] / 1e3);
      theirs_cpu[w].push_back(peer.cpu_rates[w] / 1e3);
      ratios[w].push_back(our_rates[w] / peer.wall_rates[w]);
      cpu_ratios[w].push_back(our_cpu_rates[w] / peer.cpu_rates[w]);
      episodes[w] = peer.episodes[w];
    }
  }
  for (std::size_t w = 0; w < n; ++w) {
    const char* name = stepped_worlds[w].name;
    report({"minigrid", fmt::format("{}: Farama's MiniGrid (gymnasium.make), paired steps", name),
            summarize(theirs[w]), "k steps/s",
            fmt::format("CPU time {:.3g}; {} steps, {:.0f} episodes ended; {}", summarize(theirs_cpu[w]).median,
                        peer_steps, episodes[w], versions)});
    report({"minigrid", fmt::format("{}: ours linked in, the same repetitions", name), summarize(ours[w]),
            "M steps/s", fmt::format("{} steps", our_steps)});
    report({"minigrid", fmt::format("{}: ours against Farama's MiniGrid, paired repetitions", name),
            summarize(ratios[w]), "x", "wall time"});
    report({"minigrid", fmt::format("{}: the same in CPU time", name), summarize(cpu_ratios[w]), "x",
            "this thread's against the peer process's"});
  }
}

} // namespace imrl::bench
