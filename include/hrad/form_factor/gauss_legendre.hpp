// Gauss–Legendre quadrature rules on [-1, 1] of orders 1 to 16, computed once, on first use, by
// Newton's iteration on the Legendre polynomials (Golub & Welsch 1969 give the alternative by
// eigenvalues; Press et al., "Numerical Recipes", Gaussian quadrature, the Newton form used here).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <span>

#include "hrad/core/check.hpp"

namespace hrad {

/// The highest order gauss_legendre_rule provides.
inline constexpr int kMaxGaussLegendreOrder = 16;

/// An n-point Gauss–Legendre rule: ∫_{-1}^{1} f(t) dt ≈ Σ_i weight[i] f(node[i]), exact for
/// polynomials of degree up to 2n - 1. Nodes ascend and are symmetric about 0.
template <class Real = double>
struct GaussLegendreRule {
  int order = 0;
  std::array<Real, kMaxGaussLegendreOrder> node{};    ///< the first `order` are used
  std::array<Real, kMaxGaussLegendreOrder> weight{};  ///< the first `order` are used

  std::span<const Real> nodes() const { return {node.data(), static_cast<std::size_t>(order)}; }
  std::span<const Real> weights() const {
    return {weight.data(), static_cast<std::size_t>(order)};
  }
};

namespace detail {

/// P_n(t) and its derivative P_n'(t), by the three-term recurrence
/// k P_k = (2k - 1) t P_{k-1} - (k - 1) P_{k-2} and P_n' = n (t P_n - P_{n-1}) / (t² - 1), |t| < 1.
inline std::array<long double, 2> legendre_and_derivative(int n, long double t) {
  using L = long double;
  L previous = 1, p = t;
  for (int k = 2; k <= n; ++k) {
    const L next = (L(2 * k - 1) * t * p - L(k - 1) * previous) / L(k);
    previous = p;
    p = next;
  }
  return {p, L(n) * (t * p - previous) / (t * t - L(1))};
}

/// Computes the n-point rule in long double: the roots of P_n by Newton's iteration from the
/// asymptotic estimate cos(π(i + 3/4)/(n + 1/2)) of the i-th root, then the weights
/// w_i = 2 / ((1 - t_i²) P_n'(t_i)²).
inline GaussLegendreRule<long double> compute_gauss_legendre_rule(int n) {
  using L = long double;
  GaussLegendreRule<L> rule;
  rule.order = n;
  for (int i = 0; i < (n + 1) / 2; ++i) {
    L t = std::cos(std::numbers::pi_v<L> * (L(i) + L(0.75)) / (L(n) + L(0.5)));
    if (2 * i + 1 == n) {
      t = 0;  // the middle root of an odd order is 0 exactly
    } else {
      for (int iteration = 0; iteration < 100; ++iteration) {
        const auto [p, dp] = legendre_and_derivative(n, t);
        const L step = p / dp;
        t -= step;
        if (std::abs(step) <= L(4) * std::numeric_limits<L>::epsilon()) break;
      }
    }
    const L dp = legendre_and_derivative(n, t)[1];
    const L w = L(2) / ((L(1) - t * t) * dp * dp);
    rule.node[static_cast<std::size_t>(i)] = -t;
    rule.node[static_cast<std::size_t>(n - 1 - i)] = t;
    rule.weight[static_cast<std::size_t>(i)] = w;
    rule.weight[static_cast<std::size_t>(n - 1 - i)] = w;
  }
  return rule;
}

}  // namespace detail

/// The `order`-point Gauss–Legendre rule on [-1, 1], for 1 <= order <= kMaxGaussLegendreOrder
/// (otherwise an HRAD_CHECK failure). Computed in long double, rounded to `Real`.
///
/// Thread-safe: the table is built once, on first use, as a function-local static.
template <class Real = double>
const GaussLegendreRule<Real>& gauss_legendre_rule(int order) {
  HRAD_CHECK_MSG(order >= 1 && order <= kMaxGaussLegendreOrder,
                 "Gauss-Legendre order " << order << " is outside [1, " << kMaxGaussLegendreOrder
                                         << "]");
  static const std::array<GaussLegendreRule<Real>, kMaxGaussLegendreOrder> rules = [] {
    std::array<GaussLegendreRule<Real>, kMaxGaussLegendreOrder> all{};
    for (int n = 1; n <= kMaxGaussLegendreOrder; ++n) {
      const GaussLegendreRule<long double> exact = detail::compute_gauss_legendre_rule(n);
      GaussLegendreRule<Real>& rule = all[static_cast<std::size_t>(n - 1)];
      rule.order = n;
      for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
        rule.node[i] = static_cast<Real>(exact.node[i]);
        rule.weight[i] = static_cast<Real>(exact.weight[i]);
      }
    }
    return all;
  }();
  return rules[static_cast<std::size_t>(order - 1)];
}

}  // namespace hrad
