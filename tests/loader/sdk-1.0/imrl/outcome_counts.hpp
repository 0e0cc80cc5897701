#pragma once
/// A sparse count model of outcomes per key, for signals that keep their own model of the world
/// (P(s' | s, a) or P(event | s, a) as frequencies).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace imrl {

/// How often each outcome followed each key (a state-action pair), stored sparsely: per key the
/// number of trials and a short list of (outcome, count) for the outcomes seen so far. Memory grows
/// with the distinct (key, outcome) pairs met, never with keys x outcomes.
class outcome_counts {
public:
  explicit outcome_counts(std::size_t key_count) : trials_(key_count, 0), seen_(key_count) {}

  /// Times `key` was tried.
  [[nodiscard]] std::uint64_t trials(std::size_t key) const noexcept { return trials_[key]; }

  /// Times `outcome` followed `key`.
  [[nodiscard]] std::uint64_t count(std::size_t key, std::int64_t outcome) const noexcept {
    for (const entry& e : seen_[key])
      if (e.outcome == outcome) return e.count;
    return 0;
  }

  /// count / trials, the maximum-likelihood probability of `outcome` after `key`; 0 before the
  /// first trial.
  [[nodiscard]] double frequency(std::size_t key, std::int64_t outcome) const noexcept {
    const std::uint64_t n = trials_[key];
    return n == 0 ? 0.0 : static_cast<double>(count(key, outcome)) / static_cast<double>(n);
  }

  void add_trial(std::size_t key) noexcept { ++trials_[key]; }

  /// Counts one more `outcome` after `key`. Allocates only the first time a key meets more
  /// distinct outcomes than its list has room for (amortised growth).
  void add_outcome(std::size_t key, std::int64_t outcome) {
    for (entry& e : seen_[key]) {
      if (e.outcome == outcome) {
        ++e.count;
        return;
      }
    }
    seen_[key].push_back(entry{outcome, 1});
  }

  /// Forgets every count; keeps the lists' capacity.
  void clear() noexcept {
    std::fill(trials_.begin(), trials_.end(), std::uint64_t{0});
    for (auto& list : seen_)
      list.clear();
  }

private:
  struct entry {
    std::int64_t outcome;
    std::uint64_t count;
  };
  std::vector<std::uint64_t> trials_;
  std::vector<std::vector<entry>> seen_;
};

} // namespace imrl
