#pragma once
#include <imrl/feature_input.hpp>
#include <imrl/nn/matrix.hpp>
#include <imrl/plugin.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace imrl::hash_count {

struct hash_count_config {
  std::string input = "world";
  int key_bits = 32;  ///< k: hyperplanes, one bit each
  double beta = 0.1;  ///< the reward of a first visit
};

[[nodiscard]] hash_count_config config_from_json(const nlohmann::json& params);

/// Counts of a key in a flat open-addressing table: a lookup allocates nothing, and the table grows
/// (doubling) only when a new key would fill more than half of it.
class key_counts {
public:
  /// The count of `key` after adding one visit.
  std::uint64_t add(std::uint64_t key);
  [[nodiscard]] std::uint64_t count(std::uint64_t key) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  void clear();

private:
  struct slot {
    std::uint64_t key = 0;
    std::uint64_t count = 0; // 0: empty
  };
  void grow();
  std::vector<slot> slots_ = std::vector<slot>(1024);
  std::size_t size_ = 0;
};

/// Counts over SimHash keys (Tang et al. 2017): the key of s_t+1 is sign(A x) for a fixed Gaussian
/// k x D matrix A and x the features centred and scaled by their declared bounds; the reward is
/// beta / sqrt(n), n the key's count with this visit.
class hash_count_motivation final : public motivation {
public:
  hash_count_motivation(const hash_count_config& config, const motivation_context& ctx);

  double reward(const transition& t) override;
  void reset() override;

  /// The SimHash key of `features`.
  [[nodiscard]] std::uint64_t key(std::span<const double> features);
  [[nodiscard]] const key_counts& counts() const noexcept { return counts_; }

private:
  hash_count_config config_;
  feature_input input_;
  nn::matrix<double> projection_; // A, k x D
  nn::vector<double> centre_, inverse_half_range_;
  nn::vector<double> scaled_, projected_;
  key_counts counts_;
};

const plugin_descriptor& descriptor();

} // namespace imrl::hash_count
