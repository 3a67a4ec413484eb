// hrad/core/random.hpp: PCG32 against O'Neill's reference sequence, uniformity, pair seeds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>

#include "hrad/core/random.hpp"

TEST_CASE("Pcg32 matches the reference sequence, and pair_seed is symmetric", "[random]") {
  // O'Neill's pcg32-demo, seed 42, stream 54 (pcg-c-basic, pcg32_srandom_r(&rng, 42u, 54u)).
  hrad::Pcg32 rng(42u, 54u);
  const std::uint32_t expected[] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u,
                                    0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
  for (std::uint32_t e : expected) {
    const std::uint32_t got = rng.next_u32();
    CAPTURE(e, got);
    CHECK(got == e);
  }

  // uniform_below: a chi-square test of 70,000 draws into 7 bins; the 0.1% critical value for
  // 6 degrees of freedom is 22.46.
  hrad::Pcg32 r2(7);
  int bins[7] = {};
  for (int i = 0; i < 70000; ++i) ++bins[r2.uniform_below(7)];
  double chi2 = 0.0;
  for (int b : bins) chi2 += (b - 10000.0) * (b - 10000.0) / 10000.0;
  CAPTURE(chi2);
  CHECK(chi2 < 22.46);

  float lo = 1.0f, hi = 0.0f;
  for (int i = 0; i < 100000; ++i) {
    const float u = r2.uniform_float();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  CAPTURE(lo, hi);
  CHECK(lo >= 0.0f);
  CHECK(hi < 1.0f);

  CHECK(hrad::pair_seed(3, 11) == hrad::pair_seed(11, 3));
  CHECK(hrad::pair_seed(3, 11) != hrad::pair_seed(4, 10));
  CHECK(hrad::pair_seed(3, 11) != hrad::pair_seed(3, 11, 1));
  CHECK(hrad::pair_seed(0, 0) != 0u);
}
