// Small, fast, reproducible random numbers: the PCG32 generator, a 64-bit mixing function and the
// seed of a pair of elements. Nothing here is global or thread-local: every user makes its own
// generator from a seed, so a computation that seeds from its inputs gives the same numbers on
// any thread, in any order, with any thread count (docs/design.md, "Determinism").
#pragma once

#include <cstdint>
#include <utility>

namespace hrad {

/// The SplitMix64 output function (Steele, Lea, Flood, "Fast Splittable Pseudorandom Number
/// Generators", OOPSLA 2014): a bijection of 64-bit words whose every output bit depends on every
/// input bit. Used to turn ids and counters into well-spread seeds. constexpr, no state.
constexpr std::uint64_t mix64(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ull;  // 2^64 / golden ratio: keeps mix64(0) away from 0
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/// The seed for the random numbers of a pair of elements (two patches, two faces), from their ids.
/// Symmetric: pair_seed(a, b) == pair_seed(b, a), so that the estimate for a link a→b and for b→a
/// draws the same numbers and, with EmbreeVisibility::fraction (which also orders its two regions), gives
/// the same answer in both directions. Different unordered pairs give unrelated seeds (the ids go
/// through mix64 one after the other, so (a, b) and (a + 1, b - 1) do not collide as they would
/// under a plain sum or xor). `salt` separates independent uses of the same pair (another
/// iteration, another estimator).
constexpr std::uint64_t pair_seed(std::uint64_t a, std::uint64_t b,
                                  std::uint64_t salt = 0) noexcept {
  if (b < a) std::swap(a, b);
  return mix64(mix64(mix64(salt) ^ a) ^ b);
}

/// PCG32, the XSH-RR 64/32 member of the PCG family (O'Neill, "PCG: A Family of Simple Fast
/// Space-Efficient Statistically Good Algorithms for Random Number Generation", HMC-CS-2014-0905):
/// a 64-bit linear congruential state whose output is a permuted (xorshift, then a rotation chosen
/// by the top bits) 32-bit word. Period 2^64 per stream; 2^63 streams.
///
/// Seeding follows the paper's reference procedure, so Pcg32(42, 54) yields the well-known sequence
/// 0xa15c02b7, 0x7b47f409, 0xba1d3330, ... (the tests check it).
///
/// A value type: copy it to fork a sequence; not thread-safe (one generator per task).
class Pcg32 {
 public:
  /// `seed` picks the starting point, `stream` one of 2^63 independent sequences.
  explicit constexpr Pcg32(std::uint64_t seed, std::uint64_t stream = 0) noexcept
      : state_(0), inc_((stream << 1) | 1u) {
    next_u32();
    state_ += seed;
    next_u32();
  }

  /// The next 32 uniformly distributed bits.
  constexpr std::uint32_t next_u32() noexcept {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18) ^ old) >> 27);
    const auto rot = static_cast<std::uint32_t>(old >> 59);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }

  /// A float uniform on [0, 1): the top 24 bits over 2^24, so every value is exact and 1 is never
  /// returned.
  constexpr float uniform_float() noexcept {
    return static_cast<float>(next_u32() >> 8) * 0x1p-24f;
  }

  /// An integer uniform on [0, bound), bound > 0, without modulo bias: Lemire's multiply-and-reject
  /// ("Fast Random Integer Generation in an Interval", ACM TOMACS 2019).
  constexpr std::uint32_t uniform_below(std::uint32_t bound) noexcept {
    std::uint64_t m = std::uint64_t(next_u32()) * bound;
    auto low = static_cast<std::uint32_t>(m);
    if (low < bound) {
      const std::uint32_t threshold = (0u - bound) % bound;  // 2^32 mod bound
      while (low < threshold) {
        m = std::uint64_t(next_u32()) * bound;
        low = static_cast<std::uint32_t>(m);
      }
    }
    return static_cast<std::uint32_t>(m >> 32);
  }

 private:
  std::uint64_t state_;
  std::uint64_t inc_;
};

}  // namespace hrad
