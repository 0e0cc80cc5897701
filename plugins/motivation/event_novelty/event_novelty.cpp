#include "event_novelty.hpp"

#include <imrl/param_reader.hpp>

#include <cmath>
#include <memory>

namespace imrl::event_novelty {

namespace {

constexpr const char* plugin_id = "imrl/event-novelty-v1";

constexpr param_spec schema[] = {
    {.name = "beta",
     .type = param_type::real,
     .default_json = "1.0",
     .min = 0.0,
     .unit = "reward",
     .description = "Intrinsic reward of an event's first occurrence; its N-th earns beta / sqrt(N)"},
};

} // namespace

double event_novelty_motivation::reward(const transition& t) {
  double r = 0.0;
  t.events.for_each([&](event_id e) {
    const std::int64_t n = ++counts_[static_cast<std::size_t>(e)];
    r += beta_ / std::sqrt(static_cast<double>(n));
  });
  return r;
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = plugin_id;
    p.version = "1.0.0";
    p.summary = "Novelty of salient events counted without state: beta / sqrt(occurrences so far)";
    p.params = schema;
    p.reads = observation_parts::none;
    p.make_motivation = [](const nlohmann::json& params, const motivation_context&) -> std::unique_ptr<motivation> {
      const param_reader read(plugin_id, schema, params);
      const double beta = read.real("beta");
      if (!(beta >= 0.0) || !std::isfinite(beta))
        read.reject("parameter 'beta' is " + std::to_string(beta) + "; it must be a finite number >= 0");
      return std::make_unique<event_novelty_motivation>(beta);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::event_novelty
