// Classic radiosity by gathering (Goral, Torrance, Greenberg, Battaile 1984; Cohen & Greenberg
// 1985): the radiosity equation on N uniform elements as a linear system,
//     (I − ρ F) B = E,
// with the full N × N form-factor matrix F from one hemicube per element (classic/hemicube.hpp)
// stored densely in float, solved by Jacobi or Gauss-Seidel iteration to the same tolerance as
// the hierarchical solver. O(N²) in memory and in time per iteration: the baseline hierarchical
// radiosity is measured against. The form factors depend on geometry alone, so a lighting change
// (set_emission) solves again without computing them again.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <sstream>
#include <utility>
#include <vector>

#include "hrad/classic/element_mesh.hpp"
#include "hrad/classic/hemicube.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/executor.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/core/traits.hpp"
#include "hrad/form_factor/area_quadrature.hpp"

namespace hrad {

/// How the gathering solver computes its form factors.
enum class ClassicFactors {
  hemicube,    ///< one hemicube per element centre, occlusion included (the classic method)
  quadrature,  ///< area-to-area Gauss-Legendre quadrature, no occlusion: for convex enclosures
               ///< and tests against the closed forms of the patch systems
};

struct GatheringOptions {
  std::size_t elements = 1000;  ///< the target element count N
  ClassicFactors factors = ClassicFactors::hemicube;
  HemicubeOptions hemicube{};
  int quadrature_order = 8;
  bool gauss_seidel = true;     ///< false: Jacobi (the hierarchical solver's iteration)
  double tolerance = 1e-4;      ///< as HierarchicalOptions::tolerance
  int max_iterations = 2000;
  /// The largest form-factor matrix allowed, in bytes: a larger N is refused with an Error
  /// before anything is allocated.
  std::size_t max_matrix_bytes = std::size_t(4) << 30;
};

/// Bytes of the dense float form-factor matrix of n elements (the largest size_t when that does
/// not fit in one).
inline std::size_t form_factor_matrix_bytes(std::size_t n) {
  const double bytes = double(n) * double(n) * double(sizeof(float));
  return bytes < 0x1p63 ? n * n * sizeof(float) : std::numeric_limits<std::size_t>::max();
}

struct ClassicCounts {
  std::size_t roots = 0, elements = 0, hemicubes = 0;
  double time_form_factors = 0.0, time_solve = 0.0;  ///< seconds
  std::size_t memory_bytes = 0;  ///< forest, matrix and vectors
};

template <class Traits = DefaultTraits, class Exec = SerialExecutor>
class GatheringSolver {
 public:
  using Color = typename Traits::Color;
  using Accum = typename ColorTraits<Color>::Accum;

  /// Meshes the scene; throws Error, before anything large is allocated, when the matrix of the
  /// planned N would exceed options.max_matrix_bytes (the message gives N, the size and the limit).
  GatheringSolver(std::span<const InputFace> faces, std::span<const Material> materials,
                  GatheringOptions options = {}, Exec exec = {})
      : faces_(faces),
        mesh_(faces, materials, options.elements,
              [&](std::size_t n) { check_matrix(n, options.max_matrix_bytes); }),
        options_(options),
        hemicube_(options.hemicube),
        exec_(std::move(exec)) {}

  std::size_t size() const { return mesh_.size(); }
  const ElementMesh<Traits>& mesh() const { return mesh_; }
  const PatchForest<Traits>& forest() const { return mesh_.forest(); }
  const ClassicCounts& counts() const { return counts_; }
  /// Row i: the factors from element i to every element (empty until the first solve).
  std::span<const float> matrix() const { return f_; }

  /// Computes the form factors (once), then iterates to the tolerance. Calling it again after
  /// set_emission reuses the factors. `progress` is called after the form factors ("form
  /// factors") and each iteration ("solve"); returning false cancels.
  SolveResult solve(const ProgressCallback& progress = {}) {
    using clock = std::chrono::steady_clock;
    SolveResult result;
    auto report = [&](const char* phase) {
      if (!progress) return true;
      SolveProgress p;
      p.phase = phase;
      p.iteration = result.iterations;
      p.residual = result.residual;
      p.leaves = mesh_.size();
      return progress(p);
    };
    const std::size_t n = mesh_.size();
    if (f_.empty()) {
      const auto t0 = clock::now();
      f_.assign(n * n, 0.0f);
      exec_.for_each(n, [&](std::size_t i) {
        std::vector<double> row(n, 0.0);
        if (rows_) {
          rows_(mesh_, i, row);
        } else if (options_.factors == ClassicFactors::hemicube) {
          mesh_.form_factors(hemicube_, i, row);
        } else {
          for (std::size_t j = 0; j < n; ++j)
            if (j != i)
              row[j] = std::clamp(area_form_factor<double>(mesh_.node(i).polygon(),
                                                           mesh_.node(j).polygon(),
                                                           options_.quadrature_order),
                                  0.0, 1.0);
        }
        for (std::size_t j = 0; j < n; ++j) f_[i * n + j] = float(row[j]);
      });
      if (!rows_ && options_.factors == ClassicFactors::hemicube) counts_.hemicubes += n;
      counts_.time_form_factors += std::chrono::duration<double>(clock::now() - t0).count();
      if (!report("form factors")) return finish(result, SolveStatus::cancelled);
    }
    const auto t1 = clock::now();
    std::vector<Color> e(n), rho(n);
    double brightest = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      e[k] = mesh_.root(k).emission;
      rho[k] = mesh_.root(k).reflectance;
      brightest = std::max(brightest, double(ColorTraits<Color>::max_channel(e[k])));
    }
    if (b_.size() != n) b_ = e;
    h_.resize(n);
    std::vector<Color> next(n);
    SolveStatus status = SolveStatus::iteration_limit;
    while (result.iterations < options_.max_iterations) {
      double change = 0.0;
      if (options_.gauss_seidel) {
        for (std::size_t i = 0; i < n; ++i) {  // serial: each row uses the rows before it
          h_[i] = gather(i);
          const Color b = e[i] + rho[i] * h_[i];
          change = std::max(change, double(ColorTraits<Color>::max_channel(glm::abs(b - b_[i]))));
          b_[i] = b;
        }
      } else {
        exec_.for_each(n, [&](std::size_t i) {
          h_[i] = gather(i);
          next[i] = e[i] + rho[i] * h_[i];
        });
        for (std::size_t i = 0; i < n; ++i)
          change = std::max(change,
                            double(ColorTraits<Color>::max_channel(glm::abs(next[i] - b_[i]))));
        std::swap(b_, next);
      }
      ++result.iterations;
      result.residual = brightest > 0.0 ? change / brightest : change;
      if (!report("solve")) {
        status = SolveStatus::cancelled;
        break;
      }
      if (result.residual < options_.tolerance) {
        status = SolveStatus::converged;
        break;
      }
    }
    counts_.time_solve += std::chrono::duration<double>(clock::now() - t1).count();
    return finish(result, status);
  }

  /// Computes the form factors with `rows` instead of options.factors (before the first solve):
  /// hemisphere rays, say (hrad/embree/hemisphere_factors.hpp).
  void set_form_factor_rows(FormFactorRows<Traits> rows) {
    HRAD_CHECK_MSG(f_.empty(), "set_form_factor_rows after the form factors were computed");
    rows_ = std::move(rows);
  }

  /// Takes the emission of every root from `materials` (indexed like the scene's); the form
  /// factors are kept.
  void set_emission(std::span<const Material> materials) {
    mesh_.forest().set_emission(faces_, materials);
  }
  using Energy = typename PatchForest<Traits>::Energy;
  Energy energy() const { return forest().energy(); }

 private:
  static void check_matrix(std::size_t n, std::size_t limit) {
    if (form_factor_matrix_bytes(n) <= limit) return;
    std::ostringstream m;
    m << "classic solver: " << n << " elements need a form-factor matrix of "
      << double(n) * double(n) * double(sizeof(float)) / 1e6
      << " MB (N² floats), more than the limit of "
      << double(limit) / 1e6 << " MB; ask for fewer elements or allow more memory";
    HRAD_THROW(Error(m.str()));
  }

  Color gather(std::size_t i) const {
    const std::size_t n = mesh_.size();
    const float* row = f_.data() + i * n;
    Accum sum{};
    for (std::size_t j = 0; j < n; ++j) sum += double(row[j]) * Accum(b_[j]);
    return Color(sum);
  }

  SolveResult& finish(SolveResult& r, SolveStatus s) {
    r.status = s;
    if (b_.size() == mesh_.size()) mesh_.store(b_, h_);
    counts_.roots = forest().roots().size();
    counts_.elements = mesh_.size();
    counts_.memory_bytes = forest().memory_bytes() + f_.capacity() * sizeof(float) +
                           (b_.capacity() + h_.capacity()) * sizeof(Color);
    return r;
  }

  std::span<const InputFace> faces_;
  ElementMesh<Traits> mesh_;
  GatheringOptions options_;
  Hemicube hemicube_;
  Exec exec_;
  FormFactorRows<Traits> rows_;
  std::vector<float> f_;
  std::vector<Color> b_, h_;
  ClassicCounts counts_;
};

}  // namespace hrad
