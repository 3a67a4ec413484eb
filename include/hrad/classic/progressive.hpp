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
//
// Adaptive subdivision a posteriori (Cohen, Greenberg, Immel and Brock, "An efficient radiosity
// approach for realistic image synthesis", 1986; Cohen et al. 1988, §5): a uniform mesh fine
// enough for a shadow's edge is too fine everywhere else, so the receivers are split where the
// solution says it varies. Every `subdivide_every` shots, once the light is representative (the
// unshot share at most `subdivide_after`: the emitters have shot), an element whose luminance
// differs from that of a neighbour on its face by more than `subdivide_threshold` times the
// receivers' mean is split in four, the largest differences first. Its children gather again
// the light of the shots that carried most power (each such shooter's hemicube again, from
// where it shot, now seeing the children), each child's share replacing the element's mean, so
// that a shadow's edge already cast is resolved at once and the four keep the element's power
// exactly; they keep its unshot radiosity (its power split by area). A shooter's later shots
// are from its children.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <sstream>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "hrad/classic/element_mesh.hpp"
#include "hrad/classic/gathering.hpp"
#include "hrad/classic/hemicube.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/patch_forest.hpp"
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
  /// N is refused with an Error before anything large is allocated (with adaptive subdivision,
  /// its max_elements).
  std::size_t max_bytes = std::size_t(4) << 30;
  /// Adaptive subdivision (the header's comment): every this many shots (0: never), once the
  /// unshot share is at most `subdivide_after`, elements whose luminance differs from a
  /// neighbour's by more than `subdivide_threshold` times the receivers' mean are split, up to
  /// `max_elements` in all (0: 4 × elements) and none below `min_element_area` of the scene's
  /// area.
  int subdivide_every = 0;
  double subdivide_after = 0.3;
  double subdivide_threshold = 0.1;
  std::size_t max_elements = 0;
  double min_element_area = 1e-5;
  /// The children of a split gather again the shots that carried at least this share of the
  /// emitted power (largest channel); the rest of their light is the element's mean.
  double regather_share = 1e-3;
  /// ... from this many points squared over the shooter, a hemicube each (and with adaptive
  /// subdivision those shots are made so in the first place).
  int regather_points = 4;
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
              [&](std::size_t n) {
                check_memory(options.subdivide_every > 0 ? std::max(n, max_elements(options, n))
                                                         : n,
                             options.max_bytes);
              }),
        options_(options),
        hemicube_(options.hemicube) {
    HRAD_CHECK_GE(options.subdivide_every, 0);
    limit_ = max_elements(options, mesh_.size());
    for (const PatchNode& n : mesh_.forest().nodes())
      if (n.parent == PatchNode::none) total_area_ += n.area;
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
    std::size_t n = mesh_.size();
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
      const Color shot = unshot_[s];
      const double as = mesh_.area(s);
      const Shot made{mesh_.node(s).corner, mesh_.node(s).count, mesh_.root(s).normal, as, shot,
                      as * double(ColorTraits<Color>::max_channel(shot)), std::uint32_t(s)};
      // With adaptive subdivision, a shot its children would gather again is made as they
      // would gather it: from points over the shooter (shot_row).
      const bool adaptive = options_.subdivide_every > 0;
      const bool spread = adaptive && made.power >= options_.regather_share * emitted_;
      const auto th = std::chrono::steady_clock::now();
      if (spread) {
        shot_row(made, row);
      } else if (rows_) {
        rows_(mesh_, s, row);
      } else {
        mesh_.form_factors(hemicube_, s, row);
        ++counts_.hemicubes;
      }
      counts_.time_form_factors +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - th).count();
      unshot_[s] = Color{};
      if (spread) shots_made_.push_back(made);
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
      if (options_.subdivide_every > 0 && shots_ % options_.subdivide_every == 0 &&
          unshot_share() <= options_.subdivide_after && subdivide() > 0) {
        n = mesh_.size();
        row.resize(n);
      }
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

  /// Elements split by adaptive subdivision so far, and the shots their children gathered again
  /// (each `regather_points`² hemicubes, counted in `counts().hemicubes`).
  std::size_t subdivided() const { return subdivided_; }
  std::size_t regathered() const { return regathered_; }

 private:
  // One shot, as the children of a later split gather it again.
  struct Shot {
    std::array<glm::vec3, 4> corner;  // the shooter's polygon
    std::uint32_t count;
    glm::vec3 normal;
    double area;
    Color radiosity;          // the ΔB shot
    double power;             // A·ΔB, largest channel
    std::uint32_t shooter;    // its element then
  };

  static std::size_t max_elements(const ProgressiveOptions& o, std::size_t n) {
    return o.max_elements > 0 ? o.max_elements : 4 * std::max(n, o.elements);
  }

  // The factors of `shot` to every element into `row`: with `rows_`, from the shooter's element
  // now (its first child, if split since); else a hemicube at each of `regather_points`² points
  // over the shooter, averaged (a hemicube at its centre alone is a point source, whose hard
  // shadow fine receivers would resolve as if it were the light's).
  void shot_row(const Shot& shot, std::vector<double>& row) {
    if (rows_) {
      rows_(mesh_, shot.shooter, row);
      return;
    }
    std::fill(row.begin(), row.end(), 0.0);
    std::vector<double> part(row.size());
    const int k = std::max(1, options_.regather_points);
    const auto& c = shot.corner;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) {
        float u = (float(i) + 0.5f) / float(k), v = (float(j) + 0.5f) / float(k);
        glm::vec3 x;
        if (shot.count == 4) {
          x = (1 - u) * (1 - v) * c[0] + u * (1 - v) * c[1] + u * v * c[2] + (1 - u) * v * c[3];
        } else {
          if (u + v > 1.0f) {  // folded back: uniform over the triangle
            u = 1.0f - u;
            v = 1.0f - v;
          }
          x = c[0] + u * (c[1] - c[0]) + v * (c[2] - c[0]);
        }
        hemicube_.form_factors(glm::dvec3(x), glm::dvec3(shot.normal), mesh_.polygons(), part,
                               shot.shooter);
        for (std::size_t e = 0; e < row.size(); ++e) row[e] += part[e] / double(k * k);
        ++counts_.hemicubes;
      }
  }

  // One pass of adaptive subdivision (the header's comment); returns the elements split.
  std::size_t subdivide() {
    const std::size_t n = mesh_.size();
    if (limit_ < n + 3) return 0;
    const auto& forest = mesh_.forest();
    double lum = 0.0, area = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      if (ColorTraits<Color>::max_channel(mesh_.root(k).emission) > 0.0f) continue;
      lum += mesh_.area(k) * double(luminance(ColorTraits<Color>::to_rgb(b_[k])));
      area += mesh_.area(k);
    }
    if (!(lum > 0.0)) return 0;
    const double threshold = options_.subdivide_threshold * lum / area;
    const double smallest = 4.0 * options_.min_element_area * total_area_;
    // Each element's largest difference from a neighbour on its face: the leaves just beyond
    // the quarter and middle points of each of its edges.
    std::vector<std::pair<double, std::size_t>> split;
    for (std::size_t k = 0; k < n; ++k) {
      const PatchNode& e = mesh_.node(k);
      if (!(e.area >= smallest) || e.depth + 1 >= PatchForest<Traits>::max_depth) continue;
      const double lk = double(luminance(ColorTraits<Color>::to_rgb(b_[k])));
      double most = 0.0;
      for (std::uint32_t i = 0; i < e.count; ++i)
        for (const float t : {0.25f, 0.5f, 0.75f}) {
          const glm::vec3 p = e.corner[i] + t * (e.corner[(i + 1) % e.count] - e.corner[i]);
          const glm::vec3 q = p + 1e-3f * (p - e.centre);
          const std::uint32_t j = mesh_.element_of(forest.locate(RootIndex(e.root), q));
          if (j == ElementMesh<Traits>::none || j == k) continue;
          most = std::max(most,
                          std::abs(lk - double(luminance(ColorTraits<Color>::to_rgb(b_[j])))));
        }
      if (most > threshold) split.emplace_back(most, k);
    }
    std::stable_sort(split.begin(), split.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    split.resize(std::min(split.size(), (limit_ - n) / 3));
    if (split.empty()) return 0;
    std::vector<std::array<std::size_t, 4>> groups;
    for (const auto& [d, k] : split) {
      const Color unshot = unshot_[k], h = h_[k];
      groups.push_back(mesh_.split(k));
      for (const std::size_t c : groups.back()) {
        if (c >= b_.size()) {
          b_.resize(c + 1);
          unshot_.resize(c + 1);
          h_.resize(c + 1);
        }
        unshot_[c] = unshot;
        h_[c] = h;
      }
    }
    // The children gather again each shot that carried at least regather_share of the emitted
    // power, each child's share of it replacing the element's mean (so the four together keep
    // the element's power exactly); the lesser shots stay at the element's mean.
    std::vector<double> row(mesh_.size());
    const auto th = std::chrono::steady_clock::now();
    for (const Shot& shot : shots_made_) {
      if (!(shot.power >= options_.regather_share * emitted_)) continue;
      shot_row(shot, row);
      ++regathered_;
      for (const std::array<std::size_t, 4>& g : groups) {
        double whole = 0.0, area = 0.0;  // the element's factor, and its area
        for (const std::size_t c : g) {
          whole += row[c];
          area += mesh_.area(c);
        }
        const double mean = whole * shot.area / area;
        for (const std::size_t c : g)
          h_[c] += Color(Accum(shot.radiosity) * (row[c] * shot.area / mesh_.area(c) - mean));
      }
    }
    counts_.time_form_factors +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - th).count();
    for (const std::array<std::size_t, 4>& g : groups)
      for (const std::size_t c : g) {
        h_[c] = ColorTraits<Color>::from_rgb(
            glm::max(ColorTraits<Color>::to_rgb(h_[c]), glm::vec3(0.0f)));
        b_[c] = mesh_.root(c).emission + mesh_.root(c).reflectance * h_[c];
      }
    subdivided_ += split.size();
    return split.size();
  }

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
    shots_made_.clear();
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
  std::vector<Shot> shots_made_;  // with adaptive subdivision: the shots children gather again
  std::size_t limit_ = 0;         // the most elements
  double total_area_ = 0.0;
  std::size_t subdivided_ = 0, regathered_ = 0;
};

}  // namespace hrad
