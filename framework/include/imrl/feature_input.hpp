#pragma once
/// Which features a feature-space signal reads: the world's own (transition::world_obs, described by
/// motivation_context::world) or the representation's dense output (transition::obs, described by
/// motivation_context::env). Without a representation the two are the same.

#include <imrl/motivation.hpp>
#include <imrl/plugin.hpp>

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace imrl {

/// The schema entry of the parameter every feature-space signal offers under this name.
inline constexpr param_spec feature_input_param{
    .name = "input",
    .type = param_type::string,
    .default_json = "\"world\"",
    .choices = "world|layer",
    .description = "Which features are read: the environment's own (\"world\") or the representation's dense "
                   "output (\"layer\"; the same as \"world\" without a representation)"};

class feature_input {
public:
  /// `which` is "world" or "layer" (a context without `world`, from a host that has no layers,
  /// reads transition::obs either way). Throws std::invalid_argument, naming `plugin`, when the chosen
  /// observation has no dense features.
  feature_input(std::string_view which, const motivation_context& ctx, std::string_view plugin)
      : layer_(which == "layer" || ctx.world == nullptr), spec_(layer_ ? &ctx.env : ctx.world) {
    if (which != "world" && which != "layer")
      throw std::invalid_argument(std::string(plugin) + ": input must be \"world\" or \"layer\", not \"" +
                                  std::string(which) + "\"");
    if (spec_->features.empty())
      throw std::invalid_argument(std::string(plugin) + " reads dense features, but the " +
                                  (layer_ ? "representation's output" : "environment's observation") +
                                  " has none" + (layer_ ? "; read the world's features (input \"world\")" : ""));
  }

  [[nodiscard]] std::size_t size() const noexcept { return spec_->features.size(); }
  [[nodiscard]] const std::vector<feature_spec>& specs() const noexcept { return spec_->features; }
  /// The features of s_t and of s_t+1.
  [[nodiscard]] std::span<const double> current(const transition& t) const noexcept {
    return layer_ ? t.obs.features : t.world_obs.features;
  }
  [[nodiscard]] std::span<const double> next(const transition& t) const noexcept {
    return layer_ ? t.next_obs.features : t.world_next_obs.features;
  }

private:
  bool layer_;
  const environment_spec* spec_;
};

} // namespace imrl
