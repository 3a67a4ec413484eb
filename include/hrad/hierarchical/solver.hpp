// Hierarchical radiosity (Hanrahan, Salzman, Aupperle, "A rapid hierarchical radiosity algorithm",
// SIGGRAPH 1991; Cohen & Wallace, "Radiosity and Realistic Image Synthesis", ch. 7):
//  1. link every pair of root patches that face each other and are not wholly hidden;
//  2. refine: an oracle looks at each link and either keeps it or splits its larger side, linking
//     the children instead, until every link carries its energy accurately enough;
//  3. gather: each node collects H = Σ F·V·B_source over its own links;
//  4. push-pull: push H down to the leaves (B = E + ρ·H there), pull area-weighted means of B up;
//  5. repeat 3-4 until B stops changing; with a radiosity-weighted oracle, refine again as B
//     sharpens and solve again (multigridding, §4.2 of the paper).
//
// Determinism. Every parallel loop writes only to its own slots; links are refined in passes whose
// decisions are made in parallel and whose new nodes are made serially in link order; visibility is
// seeded from the two nodes' keys, which name a node by its place in the tree. So the hierarchy,
// the links and every B are the same for any number of threads (tests/hierarchical prove it).
#pragma once

#include <algorithm>
#include <cfloat>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/executor.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/core/traits.hpp"
#include "hrad/core/visibility.hpp"
#include "hrad/hierarchical/estimator.hpp"
#include "hrad/hierarchical/link.hpp"
#include "hrad/hierarchical/oracle.hpp"
#include "hrad/core/patch_forest.hpp"

namespace hrad {

/// Options of the hierarchical solver that are not the oracle's (its eps and minimum area are).
struct HierarchicalOptions {
  /// Converged when the largest change of a leaf's B in one iteration, relative to the brightest
  /// emitter's E (largest channel), is below this.
  double tolerance = 1e-4;
  /// Gather iterations allowed in all, over every refinement round.
  int max_iterations = 2000;
  /// Refinement rounds with a radiosity-weighted oracle: refine, solve, refine again while links
  /// change (the first round refines with B = E).
  int max_rounds = 6;
  /// Ray pairs per visibility estimate of a link.
  int visibility_samples = 16;
};

/// Counts and times of the last solve (the statistics JSON of docs/design.md is made from these).
struct HierarchicalCounts {
  std::size_t roots = 0, elements = 0, leaves = 0, links = 0;
  std::uint64_t shadow_rays = 0;
  double time_link = 0.0, time_refine = 0.0, time_solve = 0.0;  ///< seconds
  std::size_t memory_bytes = 0;  ///< forest plus links (capacity, not just size)
};

/// The hierarchical radiosity solver.
///
/// Template parameters, each a policy with a default:
/// - Traits: the colour type (DefaultTraits: RGB); a grey scene can use one channel;
/// - Oracle: when to refine a link (BFOracle; FOracle; NoRefinementOracle; or a user's own, see
///   hierarchical/oracle.hpp for the contract and examples/04_custom_oracle.cpp);
/// - Estimator: the unoccluded form factor of a link (PointPolygonEstimator; PointDiskEstimator;
///   AreaQuadratureEstimator), see hierarchical/estimator.hpp;
/// - Vis: visibility between two nodes (Unoccluded; hrad::EmbreeVisibility on Embree);
/// - Exec: how loops run (SerialExecutor; TbbExecutor from hrad/embree/tbb_executor.hpp).
///
/// The faces, materials and visibility object must outlive the solver. Not thread-safe itself
/// (one solve at a time); it runs its loops on the executor.
template <class Traits = DefaultTraits, class Oracle = BFOracle,
          class Estimator = PointPolygonEstimator, class Vis = Unoccluded,
          class Exec = SerialExecutor>
class HierarchicalSolver {
 public:
  using Color = typename Traits::Color;
  using Accum = typename ColorTraits<Color>::Accum;
  /// Links store their factors in Traits::Real (hierarchical/link.hpp).
  using Link = BasicLink<typename Traits::Real>;
  static_assert(RefinementOracle<Oracle>,
                "Oracle must be callable as Refine(const LinkState&, const OracleContext&) and "
                "have min_area and a static uses_radiosity (hierarchical/oracle.hpp)");
  static_assert(FormFactorEstimator<Estimator>,
                "Estimator must be callable as double(const PatchNode&, const glm::vec3&, const "
                "PatchNode&, const glm::vec3&) (hierarchical/estimator.hpp)");
  static_assert(VisibilityPolicy<Vis>,
                "Vis must have VisibilityEstimate fraction(span, span, int, uint64_t) const "
                "(core/visibility.hpp)");

  HierarchicalSolver(std::span<const InputFace> faces, std::span<const Material> materials,
                     const Vis& visibility, Oracle oracle = {}, HierarchicalOptions options = {},
                     Estimator estimator = {}, Exec exec = {})
      : faces_(faces),
        forest_(faces, materials),
        vis_(visibility),
        oracle_(oracle),
        options_(options),
        estimator_(estimator),
        exec_(std::move(exec)) {
    HRAD_CHECK_GE(options_.visibility_samples, 1);
    HRAD_CHECK_GE(oracle_.min_area, 0.0);
    Bounds b;
    for (const InputFace& f : faces)
      for (const glm::vec3& p : f.vertices()) b.extend(p);
    // A corner within rounding of a plane is on it: float corners are known to about an ulp of
    // the largest coordinate. Four of those, and 1e-7 of the size, and no more: 1e-6 of the
    // size made two squares 1e-6 apart "coplanar", and they exchanged nothing (F is 0.999998).
    plane_tolerance_ = 4.0 * double(FLT_EPSILON) * double(b.max_abs_coordinate()) +
                       1e-7 * double(b.diagonal());
    context_.total_area = forest_.total_area();
    context_.min_area = oracle_.min_area * forest_.total_area();
    context_.visibility_samples = options_.visibility_samples;
    update_context();
  }

  /// Links, refines and solves; returns how it ended. Calling it again continues from the current
  /// hierarchy and radiosities (after set_emission, say). `progress`, when given, is called after
  /// each phase and gather iteration; returning false cancels, leaving a consistent hierarchy (B
  /// from the last finished iteration).
  SolveResult solve(const ProgressCallback& progress = {}) {
    using clock = std::chrono::steady_clock;
    auto seconds = [](clock::time_point a, clock::time_point b) {
      return std::chrono::duration<double>(b - a).count();
    };
    SolveResult result;
    auto report = [&](const char* phase) {
      if (!progress) return true;
      SolveProgress p;
      p.phase = phase;
      p.round = result.rounds;
      p.iteration = result.iterations;
      p.residual = result.residual;
      p.leaves = forest_.leaf_count();
      p.links = links_.size();
      return progress(p);
    };

    if (!linked_) {
      const auto t0 = clock::now();
      link_roots();
      counts_.time_link += seconds(t0, clock::now());
      linked_ = true;
      if (!report("link")) return cancel(result);
    }
    for (;;) {
      const auto t0 = clock::now();
      const bool changed = refine_all();
      counts_.time_refine += seconds(t0, clock::now());
      ++result.rounds;
      if (!report("refine")) return cancel(result);
      if (!changed && result.rounds > 1) break;  // the hierarchy no longer changes

      const auto t1 = clock::now();
      bool converged = false;
      while (result.iterations < options_.max_iterations) {
        result.residual = iterate();
        ++result.iterations;
        if (!report("solve")) {
          counts_.time_solve += seconds(t1, clock::now());
          return cancel(result);
        }
        if (result.residual < options_.tolerance) {
          converged = true;
          break;
        }
      }
      counts_.time_solve += seconds(t1, clock::now());
      if (!converged) {
        result.status = SolveStatus::iteration_limit;
        break;
      }
      if (!Oracle::uses_radiosity || result.rounds >= options_.max_rounds) break;
    }
    finish_counts();
    return result;
  }

  /// Takes the emission of every root from `materials` (indexed like the scene's): a lighting
  /// change reuses the hierarchy and the links, so only the solve runs again (and, with a
  /// radiosity-weighted oracle, refinement where the new light asks for it).
  void set_emission(std::span<const Material> materials) {
    forest_.set_emission(faces_, materials);
    update_context();
  }

  const PatchForest<Traits>& forest() const { return forest_; }
  std::span<const Link> links() const { return links_; }
  const HierarchicalCounts& counts() const { return counts_; }
  const OracleContext& context() const { return context_; }

  /// Energy bookkeeping per channel, in W (PatchForest::energy).
  using Energy = typename PatchForest<Traits>::Energy;
  Energy energy() const { return forest_.energy(); }

 private:
  void update_context() {
    double power = 0.0, brightest = 0.0;
    for (std::uint32_t r = 0; r < forest_.roots().size(); ++r) {
      const float e = ColorTraits<Color>::max_channel(forest_.roots()[r].emission);
      power += double(forest_.node(r).area) * e;
      brightest = std::max(brightest, double(e));
    }
    context_.emitted_power = power;
    brightest_ = brightest;
  }

  SolveResult& cancel(SolveResult& r) {
    r.status = SolveStatus::cancelled;
    finish_counts();
    return r;
  }

  void finish_counts() {
    counts_.roots = forest_.roots().size();
    counts_.elements = forest_.nodes().size();
    counts_.leaves = forest_.leaf_count();
    counts_.links = links_.size();
    counts_.memory_bytes = forest_.memory_bytes() + links_.capacity() * sizeof(Link) +
                           offsets_.capacity() * sizeof(std::uint32_t);
  }

  // Node i faces node j: some corner of j is in front of i's plane, and some corner of i in front
  // of j's. Coplanar and back-to-back pairs exchange nothing.
  bool facing(const PatchNode& a, const glm::vec3& na, const PatchNode& b,
              const glm::vec3& nb) const {
    auto any_in_front = [&](const PatchNode& x, const PatchNode& plane, const glm::vec3& n) {
      for (std::uint32_t k = 0; k < x.count; ++k)
        if (glm::dot(glm::dvec3(n), glm::dvec3(x.corner[k]) - glm::dvec3(plane.centre)) >
            plane_tolerance_)
          return true;
      return false;
    };
    return any_in_front(b, a, na) && any_in_front(a, b, nb);
  }

  // The link receiver ← source with its form factor and visibility, or false when it carries
  // nothing (not facing, zero factor, wholly hidden). `rays` receives the shadow rays traced.
  bool make_link(std::uint32_t r, std::uint32_t s, Link& out, std::uint32_t& rays) const {
    rays = 0;
    const PatchNode& nr = forest_.node(r);
    const PatchNode& ns = forest_.node(s);
    const glm::vec3 normal_r = forest_.roots()[nr.root].normal;
    const glm::vec3 normal_s = forest_.roots()[ns.root].normal;
    if (nr.root == ns.root || !facing(nr, normal_r, ns, normal_s)) return false;
    const FormFactorEstimate f = estimator_(nr, normal_r, ns, normal_s);
    if (!(f.value > 0.0)) return false;
    const VisibilityEstimate v = vis_.fraction(nr.polygon(), ns.polygon(),
                                               options_.visibility_samples,
                                               pair_seed(nr.key, ns.key));
    rays = v.shadow_rays;
    // A link none of whose sample rays got through is kept while refining: it may be mostly, not
    // wholly, hidden, and its children can see what its samples missed. Refinement drops it if
    // the oracle keeps it as it is (refine_all).
    out = {r, s, typename Traits::Real(f.value), typename Traits::Real(v.fraction)};
    out.set_deviation(f);
    return true;
  }

  // Evaluates candidate pairs in parallel; appends the links that carry energy, in pair order.
  // `hidden_parent`, when given, says per four consecutive pairs (the children of one refined
  // link) whether that link's rays were all blocked: if every child's are too, the 5n rays
  // between them say the link is hidden, and the children are dropped rather than refined again
  // (a wholly hidden region, the floor under a block, say, would otherwise be refined to the
  // minimum area, each level's 16 blocked rays as inconclusive as the last's).
  void evaluate(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs,
                std::vector<Link>& out, const std::vector<std::uint8_t>* hidden_parent = nullptr) {
    std::vector<Link> made(pairs.size());
    std::vector<std::uint32_t> rays(pairs.size());
    std::vector<std::uint8_t> ok(pairs.size());
    exec_.for_each(pairs.size(), [&](std::size_t i) {
      ok[i] = make_link(pairs[i].first, pairs[i].second, made[i], rays[i]);
    });
    for (std::size_t i = 0; i < pairs.size(); ++i) counts_.shadow_rays += rays[i];
    if (hidden_parent)
      for (std::size_t g = 0; g < hidden_parent->size(); ++g) {
        if (!(*hidden_parent)[g]) continue;
        bool all_hidden = true;
        for (std::size_t i = 4 * g; i < 4 * g + 4; ++i)
          all_hidden = all_hidden && (!ok[i] || !(made[i].visibility > 0.0f));
        if (all_hidden)
          for (std::size_t i = 4 * g; i < 4 * g + 4; ++i) ok[i] = 0;
      }
    for (std::size_t i = 0; i < pairs.size(); ++i)
      if (ok[i]) out.push_back(made[i]);
  }

  void link_roots() {
    const auto n = static_cast<std::uint32_t>(forest_.roots().size());
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    // O(k²) over the root patches: clustering (Smits, Arvo, Greenberg 1994) replaces this later.
    for (std::uint32_t r = 0; r < n; ++r)
      for (std::uint32_t s = 0; s < n; ++s)
        if (r != s) pairs.emplace_back(r, s);
    links_.clear();
    evaluate(pairs, links_);
  }

  LinkState state_of(const Link& l, double uncancelled) const {
    const PatchNode& r = forest_.node(l.receiver);
    const PatchNode& s = forest_.node(l.source);
    LinkState st;
    st.form_factor = l.form_factor;
    st.variation = l.variation();
    st.uncancelled = uncancelled;
    st.visibility = l.visibility;
    st.receiver_area = r.area;
    st.source_area = s.area;
    const Color bs = forest_.radiosity()[l.source];
    st.source_radiosity = ColorTraits<Color>::max_channel(bs);
    if (!s.is_leaf())
      for (std::uint32_t k = 0; k < 4; ++k)
        st.source_radiosity_variation = std::max(
            st.source_radiosity_variation,
            double(ColorTraits<Color>::max_channel(
                glm::abs(forest_.radiosity()[s.first_child + k] - bs))));
    st.receiver_reflectance = ColorTraits<Color>::max_channel(forest_.roots()[r.root].reflectance);
    auto splittable = [&](const PatchNode& n) {
      return n.depth < PatchForest<Traits>::max_depth && double(n.area) / 4.0 >= context_.min_area;
    };
    st.receiver_splittable = splittable(r);
    st.source_splittable = splittable(s);
    return st;
  }

  // What a receiver's links add up to, for LinkState::uncancelled: Σ c_l, where c_l is link l's
  // deviations at the receiver's sample points weighted by V·B_s (per channel; B_s = 1 for an
  // oracle that does not use radiosities, as if every source were equally bright); Σ |c_l|; and
  // how far the links' 16-bit deviations may have rounded the sum (Link::deviation).
  struct Group {
    std::array<Accum, kVariationSamples> sum{};
    double norms = 0.0;
    double rounding = 0.0;
  };
  struct Weighted {
    std::array<Accum, kVariationSamples> c;
    double norm = 0.0;      // |c| = |w| · |d|
    double rounding = 0.0;
  };
  Weighted weighted_deviation(const Link& l) const {
    const Accum w = double(l.visibility) * (Oracle::uses_radiosity
                                                ? Accum(forest_.radiosity()[l.source])
                                                : Accum(1.0));
    const double w_norm = std::sqrt(double(glm::dot(w, w)));
    Weighted out;
    double d2 = 0.0;
    for (int k = 0; k < kVariationSamples; ++k) {
      const double d = l.deviation_at(k);
      out.c[k] = d * w;
      d2 += d * d;
    }
    out.norm = w_norm * std::sqrt(d2);
    // Half a step of 1/32767 of the scale per sample and channel: √(K·channels)/2 steps, bounded
    // by √K/2 · |w| (|w| is the channels' norm).
    out.rounding = std::sqrt(double(kVariationSamples)) * 0.5 * w_norm *
                   double(l.deviation_scale) / 32767.0;
    return out;
  }
  static double norm(const std::array<Accum, kVariationSamples>& c) {
    double s = 0.0;
    for (const Accum& x : c) s += glm::dot(x, x);
    return std::sqrt(s);
  }
  static void add(Group& g, const Weighted& w) {
    for (int k = 0; k < kVariationSamples; ++k) g.sum[k] += w.c[k];
    g.norms += w.norm;
    g.rounding += w.rounding;
  }
  static void subtract(Group& g, const Weighted& w) {
    for (int k = 0; k < kVariationSamples; ++k) g.sum[k] -= w.c[k];
    g.norms -= w.norm;
    g.rounding -= w.rounding;
  }
  // The share of link l's variation its receiver's links leave uncancelled: the cosine between
  // c_l and the group's sum G (0 when c_l lowers the error), times |G| / Σ|c|, the share of the
  // group's variation that survives their adding up (|G| less what rounding may have left of it:
  // in a furnace the deviations cancel exactly, and the rounding residue must not refine it).
  // So the links of a receiver whose errors cancel all count little, however large each one's,
  // and the shares of a group add up to |G| at most.
  double uncancelled(const Link& l, const Group& g) const {
    const Weighted w = weighted_deviation(l);
    const double own = w.norm, total = norm(g.sum);
    const double surviving = total - g.rounding;
    if (!(own > 0.0) || !(surviving > 0.0) || !(g.norms > 0.0)) return 0.0;
    double dot = 0.0;
    for (int k = 0; k < kVariationSamples; ++k) dot += glm::dot(w.c[k], g.sum[k]);
    return std::clamp(dot / (own * total), 0.0, 1.0) * std::min(1.0, surviving / g.norms);
  }

  // One refinement round over all links, in passes: decide (in parallel), make the children the
  // decisions need (serially, in link order), link the children (in parallel). A link is judged
  // with the links its receiver has at the time, and later passes can give the receiver more (the
  // children of a source split), so the round sweeps again over the links of those receivers until
  // a sweep refines none: the result is a fixed point, and refining again without new radiosities
  // changes nothing. Returns whether any link was refined.
  bool refine_all() {
    // The links as the last round left them: sorted by receiver, offsets_ indexing them.
    bool sorted = !links_.empty() && offsets_.size() == forest_.nodes().size() + 1 &&
                  offsets_.back() == links_.size();
    std::vector<Link> pending = std::move(links_), done;
    links_.clear();
    bool changed = false;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    std::vector<std::uint8_t> hidden_parent;  // per four pairs: see evaluate
    // Per node: what its links add up to (those kept so far in this round, and while
    // a pass decides, its pending ones), how many it has kept, and whether it got new links after
    // some were kept.
    std::vector<Group> kept;
    std::vector<std::uint32_t> kept_count;
    std::vector<std::uint8_t> revisit;
    for (;;) {
      if (pending.empty()) {
        // End of a sweep: judge again the links of the receivers whose links changed since some
        // were kept (any sweep's: `done` holds every kept link). Those few are copied out;
        // the rest close up in place.
        std::size_t stay = 0;
        for (const Link& l : done) {
          if (revisit[l.receiver])
            pending.push_back(l);
          else
            done[stay++] = l;
        }
        done.resize(stay);
        if (pending.empty()) break;
        for (std::size_t i = 0; i < revisit.size(); ++i)
          if (revisit[i]) {
            kept[i] = Group{};
            kept_count[i] = 0;
            revisit[i] = 0;
          }
      }
      // Each pending link is judged with all the links its receiver has now: the kept ones and
      // the pending ones.
      kept.resize(forest_.nodes().size());
      kept_count.resize(forest_.nodes().size(), 0);
      revisit.resize(forest_.nodes().size(), 0);
      // (Added to `kept` now, and taken out again below for the links that do not stay.) A
      // round's first pass holds the last round's links, still sorted by receiver with their
      // offsets: each receiver's sum is then made on its own, in parallel, in the same order.
      if (sorted) {
        exec_.for_each(offsets_.size() - 1, [&](std::size_t r) {
          for (std::uint32_t k = offsets_[r]; k < offsets_[r + 1]; ++k)
            add(kept[r], weighted_deviation(pending[k]));
        });
        sorted = false;
      } else {
        for (const Link& l : pending) add(kept[l.receiver], weighted_deviation(l));
      }
      std::vector<Refine> decision(pending.size());
      exec_.for_each(pending.size(), [&](std::size_t i) {
        const Link& l = pending[i];
        decision[i] = oracle_(state_of(l, uncancelled(l, kept[l.receiver])), context_);
      });
      pairs.clear();
      hidden_parent.clear();
      // The kept links close up at the front of `pending` (a round's first pass holds every
      // link: moving them to `done` one by one would hold them twice).
      std::size_t stay = 0;
      for (std::size_t i = 0; i < pending.size(); ++i) {
        const Link l = pending[i];
        if (decision[i] == Refine::keep && l.visibility > 0.0f) {
          pending[stay++] = l;
          ++kept_count[l.receiver];
          continue;
        }
        subtract(kept[l.receiver], weighted_deviation(l));
        if (decision[i] == Refine::keep) continue;  // a wholly hidden link carries nothing
        changed = true;
        revisit[l.receiver] = 1;  // its receiver's group loses this link: judge the rest again
        hidden_parent.push_back(!(l.visibility > 0.0f));
        const std::uint32_t split = decision[i] == Refine::receiver ? l.receiver : l.source;
        const std::uint32_t first = forest_.node(split).is_leaf()
                                        ? forest_.subdivide(split)
                                        : forest_.node(split).first_child;
        for (std::uint32_t k = 0; k < 4; ++k) {
          if (decision[i] == Refine::receiver)
            pairs.emplace_back(first + k, l.source);
          else
            pairs.emplace_back(l.receiver, first + k);
        }
      }
      pending.resize(stay);
      if (done.empty()) {
        done = std::move(pending);
      } else {
        done.insert(done.end(), pending.begin(), pending.end());
      }
      // Free the decided links before the children's links are made, so a refinement round holds
      // the links about once, not twice.
      pending = std::vector<Link>();
      decision = std::vector<Refine>();
      evaluate(pairs, pending, &hidden_parent);
      kept_count.resize(forest_.nodes().size(), 0);
      revisit.resize(forest_.nodes().size(), 0);
      for (const Link& l : pending)
        if (kept_count[l.receiver] > 0) revisit[l.receiver] = 1;
    }
    links_ = std::move(done);
    // Gathering walks links grouped by receiver, in memory order, each receiver's by source (a
    // node pair has one link at most), so sums are made in the same order for any thread count.
    // In place: std::stable_sort would take a buffer as large as the links.
    std::sort(links_.begin(), links_.end(), [](const Link& a, const Link& b) {
      return a.receiver != b.receiver ? a.receiver < b.receiver : a.source < b.source;
    });
    links_.shrink_to_fit();
    offsets_.assign(forest_.nodes().size() + 1, 0);
    for (const Link& l : links_) ++offsets_[l.receiver + 1];
    for (std::size_t i = 1; i < offsets_.size(); ++i) offsets_[i] += offsets_[i - 1];
    return changed;
  }

  // One Jacobi iteration: gather over every link from the current B, then push-pull. Returns the
  // largest change of a leaf's B relative to the brightest emitter.
  double iterate() {
    const std::size_t n = forest_.nodes().size();
    auto b = forest_.radiosity();
    auto g = forest_.gathered();
    exec_.for_each(n, [&](std::size_t i) {
      Accum sum{};
      for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k)
        sum += double(links_[k].transport()) * Accum(b[links_[k].source]);
      g[i] = Color(sum);
    });
    const std::size_t roots = forest_.roots().size();
    std::vector<double> change(roots, 0.0);
    exec_.for_each(roots, [&](std::size_t r) {
      push_pull(static_cast<std::uint32_t>(r), Color{}, change[r]);
    });
    const double biggest = *std::max_element(change.begin(), change.end());
    return brightest_ > 0.0 ? biggest / brightest_ : biggest;
  }

  // Pushes the irradiance `down` gathered by the ancestors to the leaves below node i, sets B there
  // to E + ρ·H, and pulls area-weighted means back up; returns node i's new B. Only the nodes of
  // one root are touched, so roots run in parallel.
  Color push_pull(std::uint32_t i, const Color& down, double& change) {
    const PatchNode& n = forest_.node(i);
    const RootPatch<Color>& root = forest_.roots()[n.root];
    const Color h = down + forest_.gathered()[i];
    Color b;
    if (n.is_leaf()) {
      forest_.irradiance()[i] = h;
      b = root.emission + root.reflectance * h;
      change = std::max(change, double(ColorTraits<Color>::max_channel(
                                    glm::abs(b - forest_.radiosity()[i]))));
    } else {
      Accum sum{};
      double area = 0.0;
      for (std::uint32_t k = 0; k < 4; ++k) {
        const std::uint32_t c = n.first_child + k;
        const double a = forest_.node(c).area;
        sum += a * Accum(push_pull(c, h, change));
        area += a;
      }
      b = Color(sum / area);
    }
    forest_.radiosity()[i] = b;
    return b;
  }

  std::span<const InputFace> faces_;
  PatchForest<Traits> forest_;
  const Vis& vis_;
  Oracle oracle_;
  HierarchicalOptions options_;
  Estimator estimator_;
  Exec exec_;
  OracleContext context_;
  double brightest_ = 0.0;
  double plane_tolerance_ = 0.0;
  bool linked_ = false;
  std::vector<Link> links_;
  std::vector<std::uint32_t> offsets_;
  HierarchicalCounts counts_;
};

}  // namespace hrad
