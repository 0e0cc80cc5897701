#pragma once

#include <imrl/outcome_counts.hpp>
#include <imrl/plugin.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace imrl::learning_progress {

/// What a window of prediction errors belongs to.
enum class progress_over : std::uint8_t {
  event,        ///< one region per salient event; a sample on each step where the event occurs
  state,        ///< one region per state s_t the prediction is made from; a sample every step
  state_action, ///< one region per pair (s_t, a_t); a sample every step
  partition,    ///< one region per id of a user partition of the states, looked up by s_t
};

enum class progress_form : std::uint8_t {
  signed_decrease, ///< <e>_{n-tau} - <e>_n: rewards errors that fall, punishes errors that rise
  absolute,        ///< |<e>_{n-tau} - <e>_n|: rewards any change of the error
};

/// Where the prediction errors come from.
enum class error_source : std::uint8_t {
  own,     ///< the signal's own frequency model, from its counts before this step
  learner, ///< the learner's predictor: 1 - P^{o_e}(s_t+1 | s_t), for events only
};

/// The parameters of one signal, read from the descriptor's schema (see README.md for ranges).
struct learning_progress_config {
  progress_over over;
  progress_form form;
  error_source model;
  std::int64_t tau;                  ///< samples between the past and the current window, >= 1
  std::int64_t theta;                ///< samples averaged by each window, >= 1
  std::vector<std::int64_t> regions; ///< with progress_over::partition: the region of each state
};

/// Reads a complete, schema-valid params object. Throws std::invalid_argument for a value the
/// schema cannot express (a region list of something other than non-negative integers).
[[nodiscard]] learning_progress_config config_from_json(const nlohmann::json& params);

/// The recent prediction errors of every region, each in a ring of the last tau + theta samples.
/// A region's ring is taken from one shared pool the first time the region gets a sample, so
/// memory grows with the regions actually met (amortised), not with all the regions there are.
class error_windows {
public:
  error_windows(std::size_t region_count, std::int64_t tau, std::int64_t theta);

  /// Records `error` as the newest sample of `region` and returns (past, current): the mean of the
  /// last theta samples ending tau samples ago, and the mean of the last theta samples, each over
  /// the samples that exist (fewer than theta early on). std::nullopt while the region has tau
  /// samples or fewer, when there is no past window yet.
  [[nodiscard]] std::optional<std::pair<double, double>> add(std::size_t region, double error);

  /// Samples recorded for `region` so far.
  [[nodiscard]] std::int64_t samples(std::size_t region) const noexcept;

  /// Forgets every sample; keeps the pool's capacity.
  void clear() noexcept;

private:
  [[nodiscard]] double mean(std::size_t slot, std::int64_t first, std::int64_t end) const noexcept;

  std::int64_t tau_;
  std::int64_t theta_;
  std::size_t ring_;                // tau + theta: the samples the two windows span together
  std::vector<std::int64_t> slot_;  // per region: its ring's index in the pool, or -1 before its first sample
  std::vector<std::int64_t> count_; // per ring: samples recorded
  std::vector<double> pool_;        // ring after ring; sample k of a ring lives at k % ring_
};

/// Learning progress (Oudeyer, Kaplan & Hafner 2007): the decrease of a region's mean prediction
/// error, <e>_{n-tau} - <e>_n (signed) or its magnitude (absolute), where <e>_n averages the region's
/// last theta errors up to its n-th sample. See README.md for what an error and a region are.
class learning_progress_motivation final : public motivation {
public:
  /// `learner_model` is the learner's predictor (may be null unless config.model is learner) and
  /// must outlive the signal. Throws std::invalid_argument for a combination that cannot work:
  /// see README.md, "Errors".
  learning_progress_motivation(learning_progress_config config, const environment_spec& env,
                               const predictor* learner_model);

  double reward(const transition& t) override;
  void reset() override;

private:
  [[nodiscard]] double progress(std::size_t region, double error);
  [[nodiscard]] double event_error(event_id e, const transition& t) const noexcept;
  [[nodiscard]] std::size_t pair_of(const transition& t) const noexcept;
  [[nodiscard]] std::size_t region_of(const transition& t) const noexcept;
  [[nodiscard]] double event_reward(const transition& t);
  [[nodiscard]] double region_reward(const transition& t);

  learning_progress_config config_;
  std::size_t action_count_;
  const predictor* learner_model_;
  error_windows windows_;
  outcome_counts counts_; // own model: per (s, a), the events (per event) or next states (per region)
};

const plugin_descriptor& descriptor();

} // namespace imrl::learning_progress
