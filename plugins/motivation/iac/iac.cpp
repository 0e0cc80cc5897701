#include "iac.hpp"

#include <imrl/param_reader.hpp>

#include <algorithm>
#include <cmath>

namespace imrl::iac {

namespace {

constexpr param_spec schema[] = {
    feature_input_param,
    {.name = "hidden", .type = param_type::integer, .default_json = "64", .min = 1, .max = 4096, .unit = "units",
     .description = "Hidden layer of the forward model that predicts the next features"},
    {.name = "learning_rate", .type = param_type::real, .default_json = "0.001", .min = 0.0, .max = 1.0,
     .description = "Adam's step size for the forward model"},
    {.name = "max_region_size", .type = param_type::integer, .default_json = "200", .min = 2, .max = 1000000,
     .unit = "exemplars", .description = "A region with more exemplars splits (R-IAC 200; IAC's threshold C1 250)"},
    {.name = "min_region_size", .type = param_type::integer, .default_json = "20", .min = 1, .max = 1000000,
     .unit = "exemplars", .description = "Neither part of a split may hold fewer exemplars"},
    {.name = "window", .type = param_type::integer, .default_json = "200", .min = 2, .max = 1000000, .unit = "errors",
     .description = "The latest errors of a region its progress is measured over, in two halves (R-IAC 200; IAC "
                    "tau 15 with smoothing 25)"},
    {.name = "split_attempts", .type = param_type::integer, .default_json = "50", .min = 1, .max = 100000,
     .description = "Random cuts tried when a region splits; the best one is kept (R-IAC 50)"},
    {.name = "progress", .type = param_type::string, .default_json = "\"absolute\"", .choices = "absolute|signed",
     .description = "\"absolute\": |mean(older half) - mean(newer half)| (R-IAC); \"signed\": only a falling "
                    "error earns (IAC's decrease of the mean error)"},
    {.name = "scale", .type = param_type::real, .default_json = "1.0", .min = 0.0,
     .description = "Multiplies the learning progress"},
};

} // namespace

iac_config config_from_json(const nlohmann::json& params) {
  const param_reader p("iac", schema, params);
  iac_config c;
  c.input = p.choice("input") == 1 ? "layer" : "world";
  c.hidden = p.small_integer("hidden");
  c.learning_rate = p.real("learning_rate");
  c.max_region_size = p.small_integer("max_region_size");
  c.min_region_size = p.small_integer("min_region_size");
  c.window = p.small_integer("window");
  c.split_attempts = p.small_integer("split_attempts");
  c.progress = p.choice("progress") == 1 ? progress_kind::signed_ : progress_kind::absolute;
  c.scale = p.real("scale");
  if (2 * c.min_region_size > c.max_region_size + 1)
    p.reject("min_region_size must be at most half of max_region_size + 1, or no region could ever split");
  return c;
}

iac_motivation::iac_motivation(const iac_config& config, const motivation_context& ctx)
    : config_(config), input_(config.input, ctx, "iac"), actions_(ctx.env.action_count), seed_(ctx.seed),
      dims_(input_.size() + 1),
      model_(static_cast<nn::index>(input_.size()) + actions_,
             {{config.hidden, nn::activation::relu}, {static_cast<nn::index>(input_.size()), nn::activation::identity}}),
      centre_(static_cast<nn::index>(input_.size())), inverse_half_range_(static_cast<nn::index>(input_.size())),
      model_input_(model_.inputs(), 1), next_(model_.outputs(), 1), gradient_(model_.outputs(), 1), point_(dims_) {
  if (actions_ <= 0) throw std::invalid_argument("iac: the environment declares no actions");
  for (std::size_t i = 0; i < input_.size(); ++i) {
    const feature_spec& f = input_.specs()[i];
    const bool bounded = std::isfinite(f.low) && std::isfinite(f.high) && f.high > f.low;
    centre_[static_cast<nn::index>(i)] = bounded ? static_cast<float>(0.5 * (f.low + f.high)) : 0.0F;
    inverse_half_range_[static_cast<nn::index>(i)] = bounded ? static_cast<float>(2.0 / (f.high - f.low)) : 1.0F;
  }
  initialise();
}

void iac_motivation::initialise() {
  random_.reseed(seed_);
  model_.init(random_, nn::initialisation::glorot_uniform);
  optimiser_.emplace(model_, nn::adam<float>::settings{.learning_rate = config_.learning_rate});
  regions_.assign(1, region{});
  leaves_ = 1;
}

void iac_motivation::reset() { initialise(); }

double iac_motivation::progress(std::span<const double> errors, int window, progress_kind kind) {
  const std::size_t w = std::min(errors.size(), static_cast<std::size_t>(window));
  if (w < 2) return 0.0;
  const std::span<const double> latest = errors.last(w);
  const std::size_t older = w / 2;
  double old_sum = 0.0, new_sum = 0.0;
  for (std::size_t i = 0; i < older; ++i) old_sum += latest[i];
  for (std::size_t i = older; i < w; ++i) new_sum += latest[i];
  const double lp = old_sum / static_cast<double>(older) - new_sum / static_cast<double>(w - older);
  return kind == progress_kind::absolute ? std::abs(lp) : std::max(lp, 0.0);
}

int iac_motivation::leaf_of(std::span<const float> point) const {
  int i = 0;
  while (regions_[static_cast<std::size_t>(i)].below >= 0) {
    const region& r = regions_[static_cast<std::size_t>(i)];
    i = point[static_cast<std::size_t>(r.dimension)] < r.threshold ? r.below : r.above;
  }
  return i;
}

double iac_motivation::split_score(const region& r, int dimension, float threshold) {
  // explauto's score: card(below) * card(above) * |LP(below) - LP(above)|.
  std::vector<double>& below = below_errors_;
  std::vector<double>& above = above_errors_;
  below.clear();
  above.clear();
  for (std::size_t k = 0; k < r.errors.size(); ++k)
    (r.points[k * dims_ + static_cast<std::size_t>(dimension)] < threshold ? below : above).push_back(r.errors[k]);
  if (below.size() < static_cast<std::size_t>(config_.min_region_size) ||
      above.size() < static_cast<std::size_t>(config_.min_region_size))
    return -1.0;
  return static_cast<double>(below.size()) * static_cast<double>(above.size()) *
         std::abs(progress(below, config_.window, config_.progress) - progress(above, config_.window, config_.progress));
}

int iac_motivation::split(int index) {
  const auto at = static_cast<std::size_t>(index);
  double best = -1.0;
  int best_dimension = 0;
  float best_threshold = 0.0F;
  for (int attempt = 0; attempt < config_.split_attempts; ++attempt) {
    const auto d = static_cast<int>(random_.below(dims_));
    float low = regions_[at].points[static_cast<std::size_t>(d)], high = low;
    for (std::size_t k = 0; k < regions_[at].errors.size(); ++k) {
      low = std::min(low, regions_[at].points[k * dims_ + static_cast<std::size_t>(d)]);
      high = std::max(high, regions_[at].points[k * dims_ + static_cast<std::size_t>(d)]);
    }
    const float threshold = low + static_cast<float>(random_.uniform()) * (high - low);
    if (!(threshold > low)) continue;
    const double score = split_score(regions_[at], d, threshold);
    if (score > best) {
      best = score;
      best_dimension = d;
      best_threshold = threshold;
    }
  }
  if (best < 0.0) {
    // No cut leaves both parts large enough: forget the oldest quarter, as R-IAC does.
    region& r = regions_[at];
    const std::size_t drop = r.errors.size() / 4;
    r.errors.erase(r.errors.begin(), r.errors.begin() + static_cast<std::ptrdiff_t>(drop));
    r.points.erase(r.points.begin(), r.points.begin() + static_cast<std::ptrdiff_t>(drop * dims_));
    return index;
  }
  region below, above;
  const region& r = regions_[at];
  for (std::size_t k = 0; k < r.errors.size(); ++k) {
    region& to = r.points[k * dims_ + static_cast<std::size_t>(best_dimension)] < best_threshold ? below : above;
    to.points.insert(to.points.end(), r.points.begin() + static_cast<std::ptrdiff_t>(k * dims_),
                     r.points.begin() + static_cast<std::ptrdiff_t>((k + 1) * dims_));
    to.errors.push_back(r.errors[k]);
  }
  const bool newest_below = r.points[(r.errors.size() - 1) * dims_ + static_cast<std::size_t>(best_dimension)] < best_threshold;
  const int below_index = static_cast<int>(regions_.size());
  regions_.push_back(std::move(below));
  regions_.push_back(std::move(above));
  region& parent = regions_[at];
  parent.below = below_index;
  parent.above = below_index + 1;
  parent.dimension = best_dimension;
  parent.threshold = best_threshold;
  parent.points = {};
  parent.errors = {};
  ++leaves_;
  return newest_below ? below_index : below_index + 1;
}

double iac_motivation::add(std::span<const float> point, double error) {
  int leaf = leaf_of(point);
  region& r = regions_[static_cast<std::size_t>(leaf)];
  r.points.insert(r.points.end(), point.begin(), point.end());
  r.errors.push_back(error);
  if (r.errors.size() > static_cast<std::size_t>(config_.max_region_size)) leaf = split(leaf);
  return progress(regions_[static_cast<std::size_t>(leaf)].errors, config_.window, config_.progress);
}

double iac_motivation::reward(const transition& t) {
  const std::span<const double> now = input_.current(t), next = input_.next(t);
  const auto d = static_cast<nn::index>(now.size());
  for (nn::index i = 0; i < d; ++i) {
    model_input_(i, 0) = (static_cast<float>(now[static_cast<std::size_t>(i)]) - centre_[i]) * inverse_half_range_[i];
    next_(i, 0) = (static_cast<float>(next[static_cast<std::size_t>(i)]) - centre_[i]) * inverse_half_range_[i];
    point_[static_cast<std::size_t>(i)] = model_input_(i, 0);
  }
  model_input_.bottomRows(actions_).setZero();
  model_input_(d + t.action, 0) = 1.0F;
  point_[dims_ - 1] = static_cast<float>(t.action);
  // The error is the model's before it learns from this step.
  gradient_ = model_.forward(model_input_) - next_;
  const double error = 0.5 * static_cast<double>(gradient_.squaredNorm());
  model_.backward(gradient_);
  optimiser_->step();
  return config_.scale * add(point_, error);
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = "imrl/iac-v1";
    p.version = "1.0.0";
    p.summary = "Learning progress over regions of (features, action) space (IAC, Oudeyer et al. 2007; R-IAC, "
                "Baranes & Oudeyer 2009), from a learned forward model's prediction error";
    p.params = schema;
    p.reads = observation_parts::dense_features;
    p.make_motivation = [](const nlohmann::json& params, const motivation_context& ctx) -> std::unique_ptr<motivation> {
      return std::make_unique<iac_motivation>(config_from_json(params), ctx);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::iac
