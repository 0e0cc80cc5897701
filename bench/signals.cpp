#include "signals.hpp"

#include <imrl/random.hpp>
#include <imrl/registry/registry.hpp>

#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace imrl::bench {

namespace {

using json = nlohmann::json;
constexpr std::size_t feature_count = 16;

/// A stream of transitions over 16 features in [-1, 1] and 4 actions, generated before timing so
/// that only the signal is measured.
class feature_transitions {
public:
  explicit feature_transitions(std::size_t count) : features_(count + 1), transitions_(count) {
    rng random(3);
    for (auto& f : features_)
      for (double& x : f) x = 2.0 * random.uniform() - 1.0;
    for (std::size_t i = 0; i < count; ++i) {
      transition& t = transitions_[i];
      t.obs.features = t.world_obs.features = features_[i];
      t.next_obs.features = t.world_next_obs.features = features_[i + 1];
      t.action = static_cast<action_id>(random.below(4));
      t.truncated = (i + 1) % 250 == 0;
      t.step = static_cast<std::int64_t>(i);
    }
  }
  [[nodiscard]] const std::vector<transition>& all() const noexcept { return transitions_; }

private:
  std::vector<std::array<double, feature_count>> features_;
  std::vector<transition> transitions_;
};

environment_spec feature_world() {
  environment_spec spec;
  spec.action_count = 4;
  for (std::size_t i = 0; i < feature_count; ++i) spec.features.push_back({fmt::format("x{}", i), -1.0, 1.0});
  return spec;
}

struct measured_signal {
  const char* id;
  json params;
  const char* what;
};

/// The steps per second of `python3 bench/peers/rnd_torch.py STEPS` ($IMRL_PYTHON, else /usr/bin/python3), or a negative number when
/// PyTorch is not installed (the peer prints nothing then).
double torch_rnd_rate(std::int64_t steps) {
  const char* python = std::getenv("IMRL_PYTHON"); // the figure scripts' rule
  const std::string command = fmt::format("{} {}/rnd_torch.py {} 2>/dev/null",
                                          python != nullptr && *python != '\0' ? python : "/usr/bin/python3",
                                          IMRL_BENCH_PEERS, steps);
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return -1.0;
  char line[128] = {};
  if (std::fgets(line, sizeof line, pipe.get()) == nullptr) return -1.0;
  return std::stod(line);
}

} // namespace

void feature_signal_costs(const context& ctx, const reporter& report) {
  registry::registry reg({ctx.plugin_dir});
  const std::size_t steps = ctx.smoke ? 500 : 20'000;
  const feature_transitions stream(steps);
  const environment_spec world = feature_world();
  const std::vector<measured_signal> signals{
      {"imrl/rnd-v1", {{"hidden", 64}, {"outputs", 32}, {"warmup_steps", 0}}, "target 16-64-32, predictor 16-64-64-32, Adam every step"},
      {"imrl/forward-model-v1", {{"hidden", 64}}, "raw features, 20-64-16, Adam every step"},
      {"imrl/forward-model-v1", {{"hidden", 64}, {"feature_space", "icm"}}, "ICM: encoder 16-64-64-16, inverse and forward 64"},
      {"imrl/iac-v1", {{"hidden", 64}}, "forward model 20-64-16, regions of 200"},
      {"imrl/episodic-novelty-v1", json::object(), "k = 10 over 250-step episodes"},
      {"imrl/episodic-novelty-v1", {{"lifelong", true}}, "k = 10, lifelong RND factor"},
      {"imrl/hash-count-v1", json::object(), "32-bit SimHash keys"},
  };
  for (const measured_signal& s : signals) {
    const auto plugin = reg.resolve(s.id);
    json params = json::object();
    for (const param_spec& p : plugin->descriptor().params) params[p.name] = json::parse(p.default_json);
    params.merge_patch(s.params);
    const auto body = [&] {
      const std::shared_ptr<motivation> signal = plugin->make_motivation(params, motivation_context{world, nullptr, 1, &world});
      double sum = 0.0;
      for (const transition& t : stream.all()) sum += signal->reward(t);
      if (!std::isfinite(sum)) throw std::runtime_error(fmt::format("{} gave a non-finite reward", s.id));
    };
    const summary seconds = summarize(time_repetitions(ctx.timing, body));
    const double per_step = 1e6 / static_cast<double>(steps);
    report({"signals", fmt::format("{} ({})", s.id, s.what),
            {seconds.median * per_step, seconds.min * per_step, seconds.max * per_step}, "us/step",
            fmt::format("{:.0f} steps/s", static_cast<double>(steps) / seconds.median)});
  }

  // RND against PyTorch: the same networks (16-64-32 and 16-64-64-32), whitening and one Adam step
  // per transition, one transition at a time, measured back to back in each repetition.
  const auto rnd = reg.resolve("imrl/rnd-v1");
  json params = json::object();
  for (const param_spec& p : rnd->descriptor().params) params[p.name] = json::parse(p.default_json);
  params.merge_patch({{"hidden", 64}, {"outputs", 32}, {"warmup_steps", 0}, {"normalize_reward", false}});
  const std::int64_t torch_steps = ctx.smoke ? 200 : 5'000;
  std::vector<double> ours_rates, torch_rates;
  for (int rep = 0; rep < ctx.timing.warmups + ctx.timing.repetitions; ++rep) {
    const auto ours = time_repetitions({0, 1}, [&] {
      const std::shared_ptr<motivation> signal = rnd->make_motivation(params, motivation_context{world, nullptr, 1, &world});
      for (const transition& t : stream.all()) (void)signal->reward(t);
    });
    const double torch = torch_rnd_rate(torch_steps);
    if (torch < 0) {
      report({"signals", "RND in PyTorch (bench/peers/rnd_torch.py)", {}, "x", "skipped: python3-torch is not installed"});
      return;
    }
    if (rep < ctx.timing.warmups) continue;
    ours_rates.push_back(static_cast<double>(steps) / ours.front());
    torch_rates.push_back(torch);
  }
  std::vector<double> ratios;
  for (std::size_t i = 0; i < ours_rates.size(); ++i) ratios.push_back(ours_rates[i] / torch_rates[i]);
  report({"signals", "RND, ours", summarize(ours_rates), "steps/s", "one transition and one Adam step at a time"});
  report({"signals", "RND, PyTorch (bench/peers/rnd_torch.py)", summarize(torch_rates), "steps/s",
          "the same networks, whitening and Adam, one transition at a time"});
  report({"signals", "RND, ours against PyTorch", summarize(ratios), "x", "target: at least 30x"});
}

} // namespace imrl::bench
