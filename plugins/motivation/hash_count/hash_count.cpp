#include "hash_count.hpp"

#include <imrl/nn/init.hpp>
#include <imrl/param_reader.hpp>

#include <cmath>

namespace imrl::hash_count {

namespace {

constexpr param_spec schema[] = {
    feature_input_param,
    {.name = "key_bits",
     .type = param_type::integer,
     .default_json = "32",
     .min = 1,
     .max = 64,
     .unit = "bits",
     .description = "k, the number of random hyperplanes: the key's length (Tang et al.: 16 to 512; openai/EPG 128)"},
    {.name = "beta",
     .type = param_type::real,
     .default_json = "0.1",
     .min = 0.0,
     .unit = "intrinsic reward",
     .description = "The reward of a first visit: beta / sqrt(n) (Tang et al.: 0.01 to 0.2)"},
};

// splitmix64's finaliser spreads SimHash keys, whose low bits are often alike, over the table.
std::uint64_t spread(std::uint64_t key) noexcept {
  key = (key ^ (key >> 30)) * 0xbf58476d1ce4e5b9ULL;
  key = (key ^ (key >> 27)) * 0x94d049bb133111ebULL;
  return key ^ (key >> 31);
}

} // namespace

std::uint64_t key_counts::add(std::uint64_t key) {
  if (2 * (size_ + 1) > slots_.size()) grow();
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = spread(key) & mask;; i = (i + 1) & mask) {
    slot& s = slots_[i];
    if (s.count == 0) {
      s.key = key;
      ++size_;
      return s.count = 1;
    }
    if (s.key == key) return ++s.count;
  }
}

std::uint64_t key_counts::count(std::uint64_t key) const noexcept {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = spread(key) & mask;; i = (i + 1) & mask) {
    const slot& s = slots_[i];
    if (s.count == 0) return 0;
    if (s.key == key) return s.count;
  }
}

void key_counts::grow() {
  std::vector<slot> old(slots_.size() * 2);
  old.swap(slots_);
  const std::size_t mask = slots_.size() - 1;
  for (const slot& s : old) {
    if (s.count == 0) continue;
    std::size_t i = spread(s.key) & mask;
    while (slots_[i].count != 0) i = (i + 1) & mask;
    slots_[i] = s;
  }
}

void key_counts::clear() {
  slots_.assign(1024, slot{});
  size_ = 0;
}

hash_count_config config_from_json(const nlohmann::json& params) {
  const param_reader p("hash-count", schema, params);
  hash_count_config c;
  c.input = p.choice("input") == 1 ? "layer" : "world";
  c.key_bits = p.small_integer("key_bits");
  c.beta = p.real("beta");
  return c;
}

hash_count_motivation::hash_count_motivation(const hash_count_config& config, const motivation_context& ctx)
    : config_(config), input_(config.input, ctx, "hash-count"),
      projection_(config.key_bits, static_cast<nn::index>(input_.size())),
      centre_(static_cast<nn::index>(input_.size())), inverse_half_range_(static_cast<nn::index>(input_.size())),
      scaled_(static_cast<nn::index>(input_.size())), projected_(config.key_bits) {
  rng random(ctx.seed);
  for (nn::index j = 0; j < projection_.cols(); ++j)
    for (nn::index i = 0; i < projection_.rows(); ++i) projection_(i, j) = nn::standard_normal(random);
  for (std::size_t i = 0; i < input_.size(); ++i) {
    const feature_spec& f = input_.specs()[i];
    const bool bounded = std::isfinite(f.low) && std::isfinite(f.high) && f.high > f.low;
    centre_[static_cast<nn::index>(i)] = bounded ? 0.5 * (f.low + f.high) : 0.0;
    inverse_half_range_[static_cast<nn::index>(i)] = bounded ? 2.0 / (f.high - f.low) : 1.0;
  }
}

std::uint64_t hash_count_motivation::key(std::span<const double> features) {
  for (std::size_t i = 0; i < features.size(); ++i) scaled_[static_cast<nn::index>(i)] = features[i];
  scaled_ = (scaled_ - centre_).cwiseProduct(inverse_half_range_);
  projected_.noalias() = projection_ * scaled_;
  std::uint64_t bits = 0;
  for (nn::index i = 0; i < projected_.size(); ++i) bits |= static_cast<std::uint64_t>(projected_[i] > 0.0) << i;
  return bits;
}

double hash_count_motivation::reward(const transition& t) {
  const std::uint64_t n = counts_.add(key(input_.next(t)));
  return config_.beta / std::sqrt(static_cast<double>(n));
}

void hash_count_motivation::reset() { counts_.clear(); }

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = "imrl/hash-count-v1";
    p.version = "1.0.0";
    p.summary = "Counts over SimHash keys of the features (Tang et al. 2017): beta / sqrt(n)";
    p.params = schema;
    p.reads = observation_parts::dense_features;
    p.make_motivation = [](const nlohmann::json& params, const motivation_context& ctx) -> std::unique_ptr<motivation> {
      return std::make_unique<hash_count_motivation>(config_from_json(params), ctx);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::hash_count
