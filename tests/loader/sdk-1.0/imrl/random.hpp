#pragma once
/// Deterministic random numbers for plugins and the host. Same seed, same stream, on every
/// standard library (std:: distributions are implementation-defined, so none are used here).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace imrl {

/// One step of splitmix64: a good 64-bit mixer, used to derive independent seeds.
[[nodiscard]] constexpr std::uint64_t mix_seed(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Seed of a named sub-stream ("environment", "learner", ...) of `parent`: adding a draw in one
/// component never moves another component's stream.
[[nodiscard]] constexpr std::uint64_t derive_seed(std::uint64_t parent, std::string_view tag) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL; // FNV-1a over the tag
  for (char c : tag) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return mix_seed(parent ^ mix_seed(h));
}
[[nodiscard]] constexpr std::uint64_t derive_seed(std::uint64_t parent, std::uint64_t index) noexcept {
  return mix_seed(parent ^ mix_seed(index + 0x5851f42d4c957f2dULL));
}

/// xoshiro256** (Blackman & Vigna): fast, small state, passes BigCrush.
__extension__ using uint128 = unsigned __int128; // NOLINT: GCC and Clang both have it

class rng {
public:
  using result_type = std::uint64_t;
  explicit constexpr rng(std::uint64_t seed = 0) noexcept { reseed(seed); }

  constexpr void reseed(std::uint64_t seed) noexcept {
    for (auto& s : s_) s = seed = mix_seed(seed);
  }
  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return ~result_type{0}; }

  constexpr result_type operator()() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias below 2^-32 for n < 2^32).
  constexpr std::uint64_t below(std::uint64_t n) noexcept {
    return static_cast<std::uint64_t>((static_cast<uint128>((*this)()) * n) >> 64);
  }
  /// Uniform double in [0, 1) with 53 random bits.
  constexpr double uniform() noexcept { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }
  /// True with probability p.
  constexpr bool bernoulli(double p) noexcept { return uniform() < p; }

private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
};

/// The index of a largest of `values` (not empty), ties broken uniformly at random. One pass,
/// reservoir style: the k-th value tied with the best so far replaces the choice with probability
/// 1/k, which leaves each of the final ties chosen with equal probability; a draw is made only at
/// a tie.
[[nodiscard]] inline std::size_t argmax_with_random_ties(std::span<const double> values, rng& random) noexcept {
  std::size_t chosen = 0;
  double best = values[0];
  std::uint64_t ties = 1;
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (values[i] > best) {
      best = values[i];
      chosen = i;
      ties = 1;
    } else if (values[i] == best && random.below(++ties) == 0) {
      chosen = i;
    }
  }
  return chosen;
}

} // namespace imrl
