// The representation checks: determinism, bounds of the output, frozen in evaluation, reset. A
// layer is fed observations of the check world under random actions.
#include "checks.hpp"
#include "describe.hpp"
#include "workloads.hpp"

#include <fmt/format.h>

#include <cmath>

namespace imrl::conformance::detail {

namespace {

constexpr std::uint64_t layer_seed = 5;
constexpr std::uint64_t observed_world_seed = 11;
constexpr std::int64_t observations = 3000;

std::shared_ptr<representation> make_layer(check_context& ctx, const environment_spec& world, std::uint64_t seed) {
  note_call("the factory");
  return ctx.plugin().make_representation(ctx.params(), representation_context{world, seed});
}

/// What `layer` encodes (learning) of the observations from `from` to `to`.
std::vector<encoded> encode_all(representation& layer, const world_observations& in, std::size_t from, std::size_t to) {
  std::vector<encoded> out;
  out.reserve(to - from);
  note_call("encode()");
  for (std::size_t i = from; i < to; ++i) {
    note_step(static_cast<std::int64_t>(i));
    out.emplace_back(layer.encode(in.at(i)));
  }
  return out;
}

std::string describe(const encoded& e) {
  return fmt::format("state {}, features ({}), active ({})", e.state, fmt::join(e.features, ", "),
                     fmt::join(e.active, ", "));
}

std::optional<std::size_t> first_difference(const std::vector<encoded>& a, const std::vector<encoded>& b) {
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (!(a[i] == b[i])) return i;
  if (a.size() != b.size()) return std::min(a.size(), b.size());
  return std::nullopt;
}

/// What is wrong with `o` as an output in `spec`, or nullopt.
std::optional<std::string> outside(const observation& o, const encoding_spec& spec) {
  if (spec.state_count > 0 ? o.state < 0 || o.state >= spec.state_count : o.state != 0)
    return spec.state_count > 0 ? fmt::format("state {} is outside [0, {})", o.state, spec.state_count)
                                : fmt::format("state {} is not 0, and the spec declares no states", o.state);
  if (o.features.size() != spec.features.size())
    return fmt::format("{} features, but the spec declares {}", o.features.size(), spec.features.size());
  for (std::size_t i = 0; i < o.features.size(); ++i) {
    const feature_spec& f = spec.features[i];
    if (!std::isfinite(o.features[i]) || o.features[i] < f.low || o.features[i] > f.high)
      return fmt::format("feature {} ({}) is {}, outside its bounds [{}, {}]", i, f.name, o.features[i], f.low, f.high);
  }
  for (std::size_t i = 0; i < o.active.size(); ++i) {
    if (o.active[i] >= spec.sparse_features)
      return fmt::format("active index {} is outside [0, {})", o.active[i], spec.sparse_features);
    if (i > 0 && o.active[i] <= o.active[i - 1])
      return fmt::format("active indices {} then {} are not increasing", o.active[i - 1], o.active[i]);
  }
  return std::nullopt;
}

/// What is wrong with the spec against the descriptor's yields, or nullopt.
std::optional<std::string> spec_against_yields(const encoding_spec& spec, std::uint32_t yields) {
  const auto says = [&](std::uint32_t part) { return (yields & part) != 0; };
  if (says(observation_parts::state_ids) != (spec.state_count > 0))
    return fmt::format("state_count is {} but the descriptor's yields {} state ids", spec.state_count,
                       says(observation_parts::state_ids) ? "includes" : "omits");
  if (says(observation_parts::dense_features) != !spec.features.empty())
    return fmt::format("the spec has {} features but the descriptor's yields {} dense features", spec.features.size(),
                       says(observation_parts::dense_features) ? "includes" : "omits");
  if (says(observation_parts::sparse_features) != (spec.sparse_features > 0))
    return fmt::format("sparse_features is {} but the descriptor's yields {} sparse features", spec.sparse_features,
                       says(observation_parts::sparse_features) ? "includes" : "omits");
  return std::nullopt;
}

/// Whether two layers with the same seed encode `in` the same: the frozen and reset checks judge by
/// comparing such runs. `encodings` gets the first one's.
bool repeats_itself(check_context& ctx, const world_observations& in, std::vector<encoded>& encodings) {
  const auto first = make_layer(ctx, in.spec(), layer_seed);
  const auto second = make_layer(ctx, in.spec(), layer_seed);
  encodings = encode_all(*first, in, 0, in.size());
  return !first_difference(encodings, encode_all(*second, in, 0, in.size()));
}

child_outcome not_repeatable(std::string_view judged) {
  return skip(fmt::format("the layer does not repeat itself from the same seed (see representation.determinism), "
                          "and {} is judged by repeating encodings",
                          judged));
}

} // namespace

child_outcome representation_determinism(check_context& ctx) {
  const world_observations in(observed_world_seed, observations);
  const auto first = make_layer(ctx, in.spec(), layer_seed);
  const auto second = make_layer(ctx, in.spec(), layer_seed);
  const auto a = encode_all(*first, in, 0, in.size());
  const auto b = encode_all(*second, in, 0, in.size());
  if (const auto at = first_difference(a, b))
    return fail("two layers created with the same seed and fed the same observations encode them the same",
                fmt::format("observation {} is encoded as {} by one and as {} by the other", *at, describe(a[*at]),
                            describe(b[*at])),
                "the layer draws on a source other than its context's seed (a clock, a global generator, "
                "std::random_device) or on state shared between objects");
  return pass();
}

child_outcome representation_bounds(check_context& ctx) {
  const world_observations in(observed_world_seed, observations);
  const auto layer = make_layer(ctx, in.spec(), layer_seed);
  note_call("spec()");
  const encoding_spec& spec = layer->spec();
  if (const auto problem = spec_against_yields(spec, ctx.plugin().descriptor().yields))
    return fail("the encoding spec holds exactly the parts the descriptor's yields names", *problem,
                "the descriptor's yields and the spec disagree: the host refuses a run whose layer says one thing "
                "and does another");
  for (std::size_t i = 0; i < in.size(); ++i) {
    note_call("encode()");
    note_step(static_cast<std::int64_t>(i));
    const observation trained = layer->encode(in.at(i));
    if (const auto problem = outside(trained, spec))
      return fail("every encoding lies inside the layer's spec (state ids, feature bounds, increasing active indices)",
                  fmt::format("encode() of observation {}: {}", i, *problem),
                  "the spec's bounds are too narrow for what the layer makes, or the output is built wrongly");
    note_call("encode_frozen()");
    const observation frozen = layer->encode_frozen(in.at(i));
    if (const auto problem = outside(frozen, spec))
      return fail("every encoding lies inside the layer's spec (state ids, feature bounds, increasing active indices)",
                  fmt::format("encode_frozen() of observation {}: {}", i, *problem),
                  "the spec's bounds are too narrow for what the layer makes, or the output is built wrongly");
  }
  return pass();
}

child_outcome representation_frozen(check_context& ctx) {
  const world_observations in(observed_world_seed, observations);
  const world_observations probes(observed_world_seed + 1, observations);
  std::vector<encoded> expected;
  if (!repeats_itself(ctx, in, expected)) return not_repeatable("freezing");
  const auto probed = make_layer(ctx, in.spec(), layer_seed);
  for (std::size_t i = 0; i < in.size(); ++i) {
    // Evaluation between training steps: a frozen encoding of another observation, asked twice.
    note_call("encode_frozen()");
    note_step(static_cast<std::int64_t>(i));
    const encoded once(probed->encode_frozen(probes.at(i)));
    const encoded twice(probed->encode_frozen(probes.at(i)));
    if (!(once == twice))
      return fail("encode_frozen() of the same observation gives the same encoding, however often it is asked",
                  fmt::format("before training step {}, observation {} is encoded as {} and then as {}", i, i,
                              describe(once), describe(twice)),
                  "encode_frozen() learns, or keeps a stream or a cache that changes what it returns");
    note_call("encode()");
    const encoded trained(probed->encode(in.at(i)));
    if (!(trained == expected[i]))
      return fail("calls of encode_frozen() between training steps leave what encode() returns unchanged",
                  fmt::format("with encode_frozen() calls interleaved, training step {} is encoded as {} instead "
                              "of {}",
                              i, describe(trained), describe(expected[i])),
                  "encode_frozen() changes what the layer has learned (a node, a count, a random stream): evaluation "
                  "would change training");
  }
  return pass();
}

child_outcome representation_reset(check_context& ctx) {
  const world_observations in(observed_world_seed, observations);
  const world_observations before(observed_world_seed + 2, observations);
  std::vector<encoded> expected;
  if (!repeats_itself(ctx, in, expected)) return not_repeatable("reset()");
  const auto used = make_layer(ctx, in.spec(), layer_seed);
  static_cast<void>(encode_all(*used, before, 0, before.size()));
  note_call("reset()");
  used->reset();
  const auto after = encode_all(*used, in, 0, in.size());
  if (const auto at = first_difference(expected, after))
    return fail("after reset() the layer encodes as when it was created",
                fmt::format("after reset(), observation {} is encoded as {}; a new layer encodes it as {}", *at,
                            describe(after[*at]), describe(expected[*at])),
                "reset() does not clear everything encode() learns from (a map's nodes, counts, a random stream)");
  return pass();
}

} // namespace imrl::conformance::detail
