// Progressive refinement radiosity (Cohen, Chen, Wallace, Greenberg, "A progressive refinement
// approach to fast radiosity image generation", SIGGRAPH 1988): instead of gathering over a stored
// matrix, repeatedly shoot the unshot radiosity ΔB of the element with the most unshot power A·ΔB.
// One hemicube at the shooter gives its factors F_ij to every element j, and by reciprocity
// F_ji = F_ij A_i / A_j, so each receiver gains ρ_j ΔB_i F_ij A_i / A_j. Memory stays O(N).
//
// Until it converges the solution lacks the light still unshot; the ambient term of the paper
// makes intermediate results viewable: ambient = R Σ A_i ΔB_i / Σ A_i with R = 1 / (1 − ρ_avg)
// (ρ_avg the area-weighted mean reflectance; the geometric series of interreflections of the
// unshot light), added as ρ_j · ambient to each element's displayed B. It fades to zero as the
// unshot power does. The solve stops when the unshot power falls below `tolerance` of the emitted.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <sstream>
#include <vector>

#include "hrad/classic/element_mesh.hpp"
#include "hrad/classic/gathering.hpp"
#include "hrad/classic/hemicube.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/core/traits.hpp"

namespace hrad {

struct ProgressiveOptions {
  std::size_t elements = 1000;  ///< the target element count N
  HemicubeOptions hemicube{};
  /// Converged when the unshot power (largest channel) is below this share of the emitted.
  double tolerance = 1e-4;
  int max_shots = 1000000;
  /// The most the elements may take, in bytes (ElementMesh::bytes_per_element each): a larger
  /// N is refused with an Error before anything large is allocated.
  std::size_t max_bytes = std::size_t(4) << 30;
};

/// What a shot callback is told; it returns false to stop.
struct ShotProgress {
  int shot = 0;                ///< shots so far
  std::size_t shooter = 0;     ///< the element that just shot
  double unshot = 0.0;         ///< unshot power over emitted power (largest channel)
};

template <class Traits = DefaultTraits>
class ProgressiveSolver {
 public:
  using Color = typename Traits::Color;
  using Accum = typename ColorTraits<Color>::Accum;
  using ShotCallback = std::function<bool(const ProgressiveSolver&, const ShotProgress&)>;

  ProgressiveSolver(std::span<const InputFace> faces, std::span<const Material> materials,
                    ProgressiveOptions options = {})
      : faces_(faces),
        mesh_(faces, materials, options.elements,
              [&](std::size_t n) { check_memory(n, options.max_bytes); }),
        options_(options),
        hemicube_(options.hemicube) {
    reset();
  }

  std::size_t size() const { return mesh_.size(); }
  const ElementMesh<Traits>& mesh() const { return mesh_; }
  const PatchForest<Traits>& forest() const { return mesh_.forest(); }
  const ClassicCounts& counts() const { return counts_; }

  /// Shoots until the unshot power is below the tolerance (converged), max_shots (iteration
  /// limit) or the callback, called after every shot, returns false (cancelled). The result's
  /// iterations are the shots; its residual the unshot share.
  SolveResult solve(const ShotCallback& after_shot = {}) {
    const auto t0 = std::chrono::steady_clock::now();
    const double form_factor_time_before = counts_.time_form_factors;
    SolveResult result;
    const std::size_t n = mesh_.size();
    std::vector<double> row(n);
    result.residual = unshot_share();
    SolveStatus status = SolveStatus::iteration_limit;
    while (shots_ < options_.max_shots) {
      if (!(result.residual >= options_.tolerance)) {
        status = SolveStatus::converged;
        break;
      }
      // The element with the most unshot power (ties to the lowest index: deterministic).
      std::size_t s = 0;
      double most = -1.0;
      for (std::size_t k = 0; k < n; ++k) {
        const double p = mesh_.area(k) * double(ColorTraits<Color>::max_channel(unshot_[k]));
        if (p > most) {
          most = p;
          s = k;
        }
      }
      const auto th = std::chrono::steady_clock::now();
      if (rows_)
        rows_(mesh_, s, row);
      else
        mesh_.form_factors(hemicube_, s, row);
      counts_.time_form_factors +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - th).count();
      counts_.hemicubes += rows_ ? 0 : 1;
      const Color shot = unshot_[s];
      unshot_[s] = Color{};
      const double as = mesh_.area(s);
      for (std::size_t j = 0; j < n; ++j) {
        if (row[j] == 0.0) continue;
        const Color rho = mesh_.root(j).reflectance;
        const Color arriving = Color(Accum(shot) * (row[j] * as / mesh_.area(j)));
        h_[j] += arriving;
        const Color gained = rho * arriving;
        b_[j] += gained;
        unshot_[j] += gained;
      }
      ++shots_;
      ++result.iterations;
      result.residual = unshot_share();
      if (after_shot && !after_shot(*this, {shots_, s, result.residual})) {
        status = SolveStatus::cancelled;
        break;
      }
    }
    // Solve time excludes the hemicubes (counted apart, as for gathering).
    counts_.time_solve += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                              .count() -
                          (counts_.time_form_factors - form_factor_time_before);
    mesh_.store(b_, h_);
    counts_.roots = forest().roots().size();
    counts_.elements = n;
    counts_.memory_bytes = forest().memory_bytes() + 3 * n * sizeof(Color) + n * sizeof(double);
    result.status = status;
    return result;
  }

  /// Shoots with factors from `rows` instead of the hemicube (hemisphere rays, say).
  void set_form_factor_rows(FormFactorRows<Traits> rows) { rows_ = std::move(rows); }

  /// B of element k so far, without the ambient term.
  const Color& radiosity(std::size_t k) const { return b_[k]; }
  /// B of element k with the ambient term: what an intermediate picture shows.
  Color displayed_radiosity(std::size_t k) const {
    return b_[k] + mesh_.root(k).reflectance * ambient();
  }
  /// The ambient radiosity of the unshot light (per channel).
  Color ambient() const {
    Accum unshot{};
    double area = 0.0, rho = 0.0;
    for (std::size_t k = 0; k < mesh_.size(); ++k) {
      unshot += mesh_.area(k) * Accum(unshot_[k]);
      rho += mesh_.area(k) * double(ColorTraits<Color>::max_channel(mesh_.root(k).reflectance));
      area += mesh_.area(k);
    }
    const double rho_avg = std::min(rho / area, 0.999);
    return Color(unshot / area / (1.0 - rho_avg));
  }

  /// Starts again from B = ΔB = E, taking the emission from `materials` (a lighting change: the
  /// shots are recomputed, there is no matrix to keep).
  void set_emission(std::span<const Material> materials) {
    mesh_.forest().set_emission(faces_, materials);
    reset();
  }
  using Energy = typename PatchForest<Traits>::Energy;
  Energy energy() const { return forest().energy(); }

 private:
  void reset() {
    const std::size_t n = mesh_.size();
    b_.resize(n);
    unshot_.resize(n);
    h_.assign(n, Color{});
    emitted_ = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      b_[k] = unshot_[k] = mesh_.root(k).emission;
      emitted_ += mesh_.area(k) * double(ColorTraits<Color>::max_channel(b_[k]));
    }
    shots_ = 0;
    mesh_.store(b_, h_);
  }

  static void check_memory(std::size_t n, std::size_t limit) {
    const double bytes = double(n) * double(ElementMesh<Traits>::bytes_per_element);
    if (bytes <= double(limit)) return;
    std::ostringstream m;
    m << "progressive solver: " << n << " elements need about " << bytes / 1e6
      << " MB, more than the limit of " << double(limit) / 1e6
      << " MB; ask for fewer elements or allow more memory";
    HRAD_THROW(Error(m.str()));
  }

  double unshot_share() const {
    if (!(emitted_ > 0.0)) return 0.0;
    double p = 0.0;
    for (std::size_t k = 0; k < mesh_.size(); ++k)
      p += mesh_.area(k) * double(ColorTraits<Color>::max_channel(unshot_[k]));
    return p / emitted_;
  }

  std::span<const InputFace> faces_;
  ElementMesh<Traits> mesh_;
  ProgressiveOptions options_;
  Hemicube hemicube_;
  FormFactorRows<Traits> rows_;
  std::vector<Color> b_, unshot_, h_;
  double emitted_ = 0.0;
  int shots_ = 0;
  ClassicCounts counts_;
};

}  // namespace hrad
