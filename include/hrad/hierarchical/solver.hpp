// Hierarchical radiosity (Hanrahan, Salzman, Aupperle, "A rapid hierarchical radiosity algorithm",
// SIGGRAPH 1991; Cohen & Wallace, "Radiosity and Realistic Image Synthesis", ch. 7), with clusters
// above the patches (Smits, Arvo, Greenberg, "A clustering algorithm for radiosity in complex
// environments", SIGGRAPH 1994; Sillion, "A unified hierarchical algorithm for global illumination
// with scattering volumes and object clusters", IEEE TVCG 1995):
//  1. link: with clusters (HierarchicalOptions::clusters), one link, the root cluster to itself
//     (core/cluster_tree.hpp), opened at once into the pairs of its children that can carry a
//     link: two clusters `cluster_separation` times their radii apart, a patch and a cluster
//     wholly in front of it and as clear of it, or two root patches that face each other (the
//     default); without, every pair of root patches, O(k²), for comparison;
//  2. refine: an oracle looks at each link and either keeps it or opens one side (a cluster's two
//     children, a patch's four), linking the children instead, until every link carries its
//     energy accurately enough;
//  3. gather: each patch collects H = Σ F·V·B_source over its own links; a cluster's links carry
//     the source's irradiance towards the cluster (see "Cluster links" below);
//  4. push-pull: push H down to the leaves (B = E + ρ·H there), each member of a cluster taking
//     what it gathers by its own orientation to the source; pull area-weighted means of B up,
//     through the patches and the clusters;
//  5. repeat 3-4 until B stops changing; with a radiosity-weighted oracle, refine again as B
//     sharpens and solve again (multigridding, §4.2 of the paper).
//
// Cluster links (the oriented model of Smits et al. and Sillion; options: ClusterTransfer). A link
// with a cluster at either end sends and receives by projected areas: its transfer F·A_r is summed
// over pairs of pieces of the two ends (piecewise_transfer), each pair as two facing discs. A
// patch receiver gathers with the factor F; a cluster receiver stores G = F / (A_r(u)/A_r), u
// from its centre to the source's, and at the push each member takes B_s·V·G·max(0, n_m·u)
// (normalised so that the members take exactly the link's transfer), so a cluster lit from one
// side does not light its faces turned away. Projected areas are summed over a cluster's members
// down to five levels and estimated below that (estimated_projected_area); a cluster whose normal
// cone lies wholly on one side of the direction ends the walk there, exactly (projected_sum,
// cone_side in core/cluster_tree.hpp). The error of a cluster
// link is the variation of the point kernel over the two ends' bounding spheres, sampled at four
// pairs of points (deviations the oracle adds up per receiver, as for patches), and the point
// model's bias. A source cluster sends the radiosity its members send towards the receiver,
// Σ B_m·A_m(−u) / Σ A_m(−u) (emitted_towards; its radiant intensity over its projected area,
// Sillion 1995), not its mean B, so that a cluster holding a bright face and dark ones turned
// elsewhere does not send the bright face's light every way. Visibility is the fraction of ray
// pairs that get through between points on member surfaces that face each other, drawn by
// projected area at the receiver and by power at the source.
//
// Sampled cluster links. Two ends closer than cluster_separation times their radii make the point
// model wrong, and are opened; but inside a curved surface the kernel cos θ_a·cos θ_b/(π d²) is
// even however close the ends are (on a sphere it is 1/(4πR²) for every pair of its points):
// opening every such pair down to the patches gave a closed sphere of 1 280 faces 163 links a
// face. So a near pair with a cluster end is first sampled (sample_kernel: kKernelSamples pairs
// of points drawn by area on its members, from the two keys). When every pair faces and the
// largest kernel is within kKernelSpread of the smallest, it is linked by those samples
// (make_sampled_link): F·A_r = A_r·A_s·mean K; V = Σ K·v / Σ K over pairs of its own, drawn by
// power at the source; its deviations those of the factor at four points of the receiver (by
// the source's samples) from F. The source sends its members' mean B, and each member of a
// cluster receiver takes F·V·B_s alike (the kernel being even, so is the irradiance). The oracle
// refines it as any other link; a near pair whose kernel is not even is opened as before. The
// sphere: 41 369 links instead of 208 802, its error against the exact solution 0.43 % instead of
// 0.56 %. Clear pairs keep the point model: sampled too, the sphere took 22 006 links, but the
// Cornell box cut into unmerged triangles lost half a point of accuracy (1 922 triangles: 4.36 %
// from the 17-face solution against 3.73 %), the receivers' four points being a less cautious
// error estimate than the point model's (benchmarks/CLUSTERS.md; docs/decisions.md).
//
// Determinism. Every parallel loop writes only to its own slots; links are refined in passes whose
// decisions are made in parallel and whose new nodes are made serially in link order; visibility is
// seeded from the two nodes' keys, which name a node by its place in the tree. So the hierarchy,
// the links and every B are the same for any number of threads (tests/hierarchical prove it).
//
// Moving surfaces (set_transform; Forsyth, Yang and Teo, "Efficient radiosity in dynamic
// environments", EGWR 1994; Drettakis and Sillion, "Interactive update of global illumination
// using a line-space hierarchy", SIGGRAPH 1997). The hierarchy and the radiosities are kept; what
// the move touches is made again: (1) every link with an end on the moved surface, or on a
// cluster holding it, is made again at its level (opened, should a moved cluster now be too near
// the other end); (2) every other link whose shaft (the hull of its two ends' boxes) meets the
// surface's box at its old or new place has its visibility traced again, at its level; (3) the
// rest keep what they had, to the bit; (4) four children's links that the move left finer than
// the light asks merge back into their parent's (coarsen). The next solve() judges only the
// receivers the move changed and iterates from the previous B. With
// HierarchicalOptions::dynamic a link that carries nothing (its rays all blocked, or its ends not
// facing) is kept, settled, rather than dropped, so the links cover every pair and light comes
// back where a shadow leaves.
#pragma once

#include <algorithm>
#include <cfloat>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <new>
#include <numbers>
#include <span>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/clip_polygon_to_halfspace.hpp"
#include "hrad/core/cluster_tree.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/coplanar_merge.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/executor.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"
#include "hrad/core/shaft.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/core/traits.hpp"
#include "hrad/core/visibility.hpp"
#include "hrad/hierarchical/estimator.hpp"
#include "hrad/hierarchical/link.hpp"
#include "hrad/hierarchical/oracle.hpp"
#include "hrad/core/patch_forest.hpp"

namespace hrad {

/// How a cluster sends and receives light (see the solver's comment, "Cluster links").
enum class ClusterTransfer {
  /// By its members' projected areas towards the other end, and each member receives by its own
  /// orientation (Smits, Arvo, Greenberg 1994; Sillion 1995's oriented clusters): the default.
  oriented,
  /// As an isotropic volume: a quarter of its area seen from every direction, and every member
  /// receives alike whatever its orientation (Sillion 1995's isotropic clusters). Cheaper, and
  /// wrong for a flat or one-sided cluster, which sends and receives on one side only; kept to
  /// measure the difference (tests/hierarchical/test_clusters.cpp, docs/decisions.md).
  isotropic,
};

/// Options of the hierarchical solver that are not the oracle's (its eps and minimum area are).
struct HierarchicalOptions {
  /// Converged when the largest change of a leaf's B in one iteration, relative to the brightest
  /// emitter's E (largest channel), is below this.
  double tolerance = 1e-4;
  /// Gather iterations allowed in all, over every refinement round.
  int max_iterations = 2000;
  /// Refinement rounds with a radiosity-weighted oracle: refine, solve, refine again while links
  /// change (the first round refines with B = E). Four: on the study scenes a fifth and sixth
  /// round changed under 0.1 % of the links and the pictures by under 0.001 points, for up to
  /// 24 % more time (docs/decisions.md, "Four rounds").
  int max_rounds = 4;
  /// Ray pairs per visibility estimate of a link.
  int visibility_samples = 16;
  /// A patch link whose shaft (the hull of its two ends' boxes; core/shaft.hpp; Haines and
  /// Wallace 1991) no other surface enters is visible, and traces no ray. Its rays could all
  /// only get through, so the solution is the same bit for bit, found faster.
  bool shaft_culling = true;
  /// With shaft culling, a patch link whose shaft one other surface cuts through (a convex root
  /// patch whose plane lies between the two ends and which holds every crossing of the shaft:
  /// core/shaft.hpp, `blocks`) is wholly hidden: it is dropped without tracing a ray, where its
  /// rays would all have been blocked and refinement would have kept it a level to look for
  /// light its rays missed. The first four roots met in the shaft are tried (all of them cost a
  /// hall of 10⁵ faces twenty times its time). Taken only with a visibility policy whose faces
  /// occlude (`Vis::faces_occlude`, EmbreeVisibility's).
  bool shaft_blocking = true;
  /// A patch link none of whose `visibility_samples` rays got through is dropped when the oracle
  /// keeps it (and the children of such a link when they are all hidden too). With this many ray
  /// pairs (> 0), it is first sampled again on pairs of its own, and kept with that estimate where
  /// some get through. Refining the links whose rays see something and dropping those whose rays
  /// see nothing is a biased rule: it loses on average the light the dropped links' rays missed,
  /// little in a room (0.13 % of the light arriving on the Cornell box at ε 1e-5,
  /// bench_link_budget) but much of the light through a small opening (46 % through a hole 6 %
  /// of the lamp's side wide; 3.7 % with 64 pairs: test_hidden_links.cpp). Off
  /// (0) by default: where a solid stands on a surface, the second look finds the rays that slip
  /// through the contact within the ray offset, and puts light under it (the Cornell box's balance
  /// went from 0.01 % to 0.14 %, a box on a floor's leak from 0.93 % to 1.14 % of the lit floor's
  /// irradiance: docs/decisions.md, "Hidden links sampled again").
  int hidden_link_samples = 0;
  /// Each node's gathered irradiance is a linear field over it, not one value: every link adds,
  /// beside F·V·B_s, the gradient of its factor over the receiver (the least-squares plane
  /// through the estimator's deviations at its sample points), and push-pull hands each child
  /// the parent's field at the child's centre, with its gradient (the two-scale relation of a
  /// linear basis on the receiver; Gortler, Schröder, Cohen, Hanrahan 1993). A link kept at a
  /// coarse receiver then gives a leaf at its edge what that leaf sees, not what the receiver's
  /// centre sees: by a concave edge the leaves took their ancestors' centre factors to the wall
  /// beside them, 28 % too much on the Cornell box's floor at ε 1e-5, and the bands along every
  /// edge were that excess. The leaves' gradients are the forest's slopes (PatchForest::slope),
  /// which the reconstructions show. Off: one value per node, as in Hanrahan et al. 1991.
  bool linear_irradiance = true;
  /// With linear irradiance, the gradient a patch link gives its receiver is that of F·V, not
  /// of F alone, where a shadow boundary crosses the link (some of its rays blocked): the
  /// visibility's plane fit over the receiver's ray origins (VisibilityEstimate::gradient) scales
  /// each deviation, so the light falls on the side that sees the source. The link's value stays
  /// F·V. The oracle sees the same deviations, so it takes that variation as the link's error.
  /// On the study scenes at the default ε the pictures' error falls from 1.94 % to 1.52 %
  /// (Cornell box) and 2.90 % to 2.19 % (furnished room), with the oracles' split rule for
  /// shadowed links (split_for_error; docs/decisions.md, "The visibility's gradient").
  bool visibility_gradient = true;
  /// With linear irradiance, the oracle judges a link by what its receiver's linear field
  /// leaves of its deviations (their plane removed: the kernel's curvature and twist over the
  /// receiver), not by the deviations whole: the error of the link's coefficients in the basis
  /// (Gortler, Schröder, Cohen, Hanrahan 1993). A link whose factor falls evenly across its
  /// receiver then stays coarse: two perpendicular squares reach 1.0 % pointwise with 2 636
  /// links, against 2.3 % with 12 032 judging the whole deviations. Off by default: on the study
  /// scenes it is no better at equal time (the furnished room 2.35 % in 0.91 s against 2.12 %
  /// in 0.79 s at ε 1e-5), as four samples see too little of what the plane misses and the whole
  /// deviations stand in for it (docs/decisions.md, "The error the basis leaves").
  bool basis_error = false;
  /// With linear irradiance, each node's gathered irradiance is a quadratic field, not a plane:
  /// beside the gradient, a Hessian from the same deviations (the two-scale relation of a
  /// quadratic basis on the receiver, Gortler, Schröder, Cohen, Hanrahan 1993; Zatz 1993), pushed
  /// to the children with it, and the leaves' curvatures shown by the reconstruction
  /// (PatchForest::curvature). Meant for links of eight samples (QuadraticTraits, 36 bytes a
  /// link), which fix the whole quadratic by least squares. Four (three on a triangle) and the
  /// centre's value do not fix its six coefficients: the Hessian is then the one of least
  /// Frobenius norm that explains what the plane leaves (on a parallelogram the curvatures
  /// along its two diagonals), and a curvature across a wall's foot spreads over both axes. The
  /// nodes hold 72 bytes more (RGB in float). Off by default: on the study scenes the
  /// eight-sample quadratic is on the linear basis's curve of error against time (better at
  /// equal ε, slower), with half the furnished room's bias, for 25 % more memory
  /// (docs/decisions.md, "The quadratic basis"). With four samples, incompatible with
  /// basis_error, whose rest it would leave zero.
  bool quadratic_irradiance = false;
  /// Start from a cluster hierarchy over the root patches (one link, the root cluster to itself),
  /// so that the cost follows what the light needs rather than the square of the face count
  /// (Smits, Arvo, Greenberg 1994; Sillion 1995). Off: link every pair of root patches, O(k²),
  /// kept for comparison. On the Cornell box and the furnished room the two give the same
  /// hierarchy and error (bench_tradeoff, hierarchical-clusters against hierarchical-roots);
  /// finely tessellated scenes with occluders that merging cannot make whole lose more light with
  /// clusters (docs/decisions.md, "Clusters").
  bool clusters = true;
  ClusterTransfer cluster_transfer = ClusterTransfer::oriented;
  /// A link with a cluster end is made only between ends whose distance is at least this many
  /// times the sum of their bounding radii; closer ones are opened. The point model of a cluster
  /// link overestimates a near transfer (the cosines fall off over an extended end): two facing
  /// squares as far apart as their side get 1/π from it, 0.1998 exactly.
  double cluster_separation = 2.0;
  /// A pair with a cluster end closer than cluster_separation whose kernel is even over the two
  /// ends (at kKernelSamples pairs of points drawn by area on their members, every pair facing
  /// and the largest kernel within four times the smallest: the inside of a curved surface, a
  /// sphere's, say) is linked by those samples, each member receiving alike, rather than opened
  /// (see the solver's comment, "Sampled cluster links"). Off: every near pair is opened.
  bool sampled_cluster_links = true;
  /// Merge adjacent coplanar faces of one material and surface into the convex triangle or quad
  /// their union is, one root patch for them all (core/coplanar_merge.hpp): a wall given as
  /// 2 000 triangles costs what one quad does. Only where exact, so on by default; off keeps one
  /// root per face, for comparison.
  bool merge_coplanar = true;
  /// The most the solver's own arrays may hold, in bytes, as counts().memory_bytes counts them
  /// (the forest, the links, the clusters, and while refining the per-node sums); 0: no limit.
  /// Each refinement pass estimates what it would add before making it; when that would pass
  /// the limit, only the refinements carrying the most power per byte are made, while they fit
  /// (the first round up to half the limit), and the solve converges on that hierarchy and
  /// returns SolveStatus::memory_limit. A first linking that cannot fit throws OutOfMemoryError
  /// before it allocates.
  std::size_t max_memory_bytes = 0;
  /// Keeps what moving surfaces needs (set_transform; dynamic radiosity): a link whose rays were
  /// all blocked, and whose children's were too, or whose ends do not face, is kept, carrying
  /// nothing, rather than dropped, so that when its occluder leaves (or its ends turn to each
  /// other), the light it would carry comes back. Costs the memory of
  /// those links (+9 % links on the Cornell box at the default ε, +11 % on the furnished room;
  /// the same leaves and time). Must be set before the first solve.
  bool dynamic = false;
  /// Refinement rounds of the solve after a set_transform (max_rounds for the first solve): the
  /// light a move changes is mostly direct, which the first round refines for; B changes little.
  int motion_rounds = 2;
  /// After a set_transform, merge the links the move made needless back into their parents'
  /// (the solver's comment, "Moving surfaces", step 4). Off only to measure what it saves.
  bool motion_coarsening = true;
};

/// What the last HierarchicalSolver::set_transform changed.
struct MotionUpdate {
  std::size_t links_removed = 0;      ///< links with an end on the moved surface, or its clusters
  std::size_t links_made = 0;         ///< links made anew in their place
  std::size_t links_reevaluated = 0;  ///< links whose shaft meets the old or the new place
  std::size_t links_kept = 0;         ///< links left as they were (their shafts miss both)
  std::size_t links_merged = 0;       ///< links merged four into one (coarsened) after it
  double seconds = 0.0;
};

/// Counts and times of the last solve (the statistics JSON of docs/design.md is made from these).
struct HierarchicalCounts {
  std::size_t roots = 0, elements = 0, leaves = 0, links = 0;
  std::size_t merged_faces = 0;   ///< input faces merged into roots of two or more faces
  std::size_t merged_roots = 0;   ///< groups of two or more faces (each one root, two if double-sided)
  std::size_t regions_not_convex = 0;  ///< coplanar regions too irregular to merge whole
  std::size_t clusters = 0;       ///< clusters above the root patches (0 without clustering)
  std::size_t cluster_links = 0;  ///< links with a cluster at either end (in `links`)
  std::size_t sampled_links = 0;  ///< of those, made by the sampled model (Link::sampled)
  std::uint64_t shadow_rays = 0;
  /// Patch links whose shaft no other surface entered, so that their rays were not traced
  /// (HierarchicalOptions::shaft_culling), over the solve.
  std::uint64_t shaft_culled = 0;
  /// Patch links dropped without rays because one surface cut their whole shaft
  /// (HierarchicalOptions::shaft_blocking), over the solve.
  std::uint64_t shaft_blocked = 0;
  /// Patch links whose rays were all blocked, sampled again before being dropped
  /// (HierarchicalOptions::hidden_link_samples), and those of them kept, some rays having got
  /// through, over the solve.
  std::uint64_t hidden_sampled = 0, hidden_kept = 0;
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
  using Slope = typename PatchForest<Traits>::Slope;  ///< a gradient along the root's tangent frame
  /// A Hessian {h_uu, h_uv, h_vv} along the same frame (quadratic_irradiance).
  using Curvature = typename PatchForest<Traits>::Curvature;
  static constexpr int kChannels = ColorTraits<Color>::channels;
  /// A cluster's Σ B_m·A_m·n_m, one vector per channel (projected_sum).
  using PowerScalar = typename Color::value_type;
  using PowerVector = glm::vec<3, PowerScalar>;
  using Power = std::array<PowerVector, kChannels>;
  /// Samples of the factor's departure a link holds (Traits::link_samples; 4 for traits
  /// that do not say).
  static constexpr int kSamples = [] {
    if constexpr (requires { Traits::link_samples; }) return int(Traits::link_samples);
    return kVariationSamples;
  }();
  /// Links store their factors in Traits::Real and kSamples departures (hierarchical/link.hpp).
  using Link = BasicLink<typename Traits::Real, kSamples>;
  static_assert(kSamples == kVariationSamples ||
                    requires(Estimator e) { e.edge_samples = true; },
                "links of eight samples need an estimator with edge_samples "
                "(hierarchical/estimator.hpp)");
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
        merge_(options.merge_coplanar ? merge_coplanar_faces(faces) : unmerged_faces(faces)),
        forest_(faces, materials, merge_),
        vis_(visibility),
        oracle_(oracle),
        options_(options),
        estimator_(estimator),
        exec_(std::move(exec)) {
    // The forest holds what it needs of the merge (every face's root); the counts stay.
    merge_.group_of_face = {};
    merge_.groups = {};
    merge_.first_face = {};
    HRAD_CHECK_GE(options_.visibility_samples, 1);
    HRAD_CHECK_GE(options_.hidden_link_samples, 0);
    HRAD_CHECK_GE(options_.cluster_separation, 1.0);
    HRAD_CHECK_MSG(!options_.quadratic_irradiance || options_.linear_irradiance,
                   "quadratic_irradiance needs linear_irradiance");
    HRAD_CHECK_MSG(!(options_.quadratic_irradiance && options_.basis_error &&
                     kSamples == kVariationSamples),
                   "basis_error with quadratic_irradiance needs links of eight samples "
                   "(Traits::link_samples): with four the quadratic leaves no rest");
    if constexpr (kSamples != kVariationSamples) estimator_.edge_samples = true;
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
    if (options_.clusters && forest_.roots().size() >= 2) {
      clusters_ = ClusterTree(forest_);
      cluster_b_.assign(clusters_.clusters().size(), Color{});
      if (options_.cluster_transfer != ClusterTransfer::isotropic)
        cluster_power_.assign(clusters_.clusters().size(), Power{});
      pull_clusters();
    }
    update_context();
    forest_.enable_slopes(options_.linear_irradiance);
    forest_.enable_curvatures(options_.quadratic_irradiance);
  }

  /// As above, with a visibility the solver may move surfaces in (set_transform: an
  /// EmbreeVisibility built with VisibilityOptions::movable_surfaces).
  HierarchicalSolver(std::span<const InputFace> faces, std::span<const Material> materials,
                     Vis& visibility, Oracle oracle = {}, HierarchicalOptions options = {},
                     Estimator estimator = {}, Exec exec = {})
      : HierarchicalSolver(faces, materials, std::as_const(visibility), std::move(oracle),
                           options, std::move(estimator), std::move(exec)) {
    movable_vis_ = &visibility;
  }

  /// Links, refines and solves; returns how it ended. Calling it again continues from the current
  /// hierarchy and radiosities (after set_emission, say). `progress`, when given, is called after
  /// each slice of the link phase and its end, each refinement pass, and each gather iteration;
  /// returning false cancels, leaving a consistent hierarchy (B from the last finished
  /// iteration).
  ///
  /// Memory: see HierarchicalOptions::max_memory_bytes. Running out (std::bad_alloc) throws
  /// OutOfMemoryError, which says what was being built and how large the solver was; the links
  /// are dropped then (the next solve links again), the hierarchy is kept.
  SolveResult solve(const ProgressCallback& progress = {}) {
#if HRAD_EXCEPTIONS
    try {
      return solve_phases(progress);
    } catch (const std::bad_alloc&) {
      // While a round runs, its links are outside links_ (refining_links_ counts them).
      const std::size_t held =
          held_bytes() + (links_.empty() ? refining_links_ * sizeof(Link) : 0);
      std::ostringstream m;
      m << "hierarchical solver: out of memory while " << phase_ << " (" << link_count()
        << " links, " << forest_.nodes().size() << " elements, " << clusters_.clusters().size()
        << " clusters, " << double(held) / 1e6 << " MB held)";
      links_ = std::vector<Link>();
      offsets_ = std::vector<std::uint32_t>();
      cluster_offsets_ = std::vector<std::uint32_t>();
      linked_ = false;
      throw OutOfMemoryError(m.str(), held);
    }
#else
    return solve_phases(progress);
#endif
  }

 private:
  SolveResult solve_phases(const ProgressCallback& progress) {
    using clock = std::chrono::steady_clock;
    auto seconds = [](clock::time_point a, clock::time_point b) {
      return std::chrono::duration<double>(b - a).count();
    };
    SolveResult result;
    auto report = [&](const char* phase, double done = -1.0) {
      if (!progress) return true;
      SolveProgress p;
      p.phase = phase;
      p.done = done;
      p.round = result.rounds;
      p.iteration = result.iterations;
      p.residual = result.residual;
      p.leaves = forest_.leaf_count();
      p.links = link_count();
      return progress(p);
    };

    memory_limited_ = false;
    if (!linked_) {
      phase_ = "linking";
      const auto t0 = clock::now();
      // Reported as the candidates are evaluated, in slices of a large scene's (the hall of
      // 98 828 faces spends 15 s here); cancelled, the next solve links again from the start.
      const bool linked = link_roots([&](double done) { return report("link", done); });
      counts_.time_link += seconds(t0, clock::now());
      if (!linked) {
        links_.clear();
        return cancel(result);
      }
      linked_ = true;
      if (!report("link", 1.0)) return cancel(result);
    }
    for (;;) {
      const auto t0 = clock::now();
      phase_ = "refining";
      // Reported after each pass over the links (at least once a round), and within a large
      // pass with its share done; a cancel there ends the round with the links as they are (the
      // children of the last pass linked, the rest not yet judged again).
      bool cancelled = false;
      int passes = 0;
      rounds_done_ = result.rounds;
      const bool changed = refine_all([&](double share) {
        if (share < 0.0) ++passes;
        return cancelled = !report("refine", share);
      });
      std::vector<float>().swap(spread_);
      forest_.shrink_to_fit();
      normalise_cluster_links();
      counts_.time_refine += seconds(t0, clock::now());
      ++result.rounds;
      if (cancelled || (passes == 0 && !report("refine"))) return cancel(result);
      if (!changed && result.rounds > 1) break;  // the hierarchy no longer changes

      phase_ = "solving";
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
      const int rounds = restrict_refinement_ ? options_.motion_rounds : options_.max_rounds;
      if (!Oracle::uses_radiosity || result.rounds >= rounds) break;
    }
    if (memory_limited_ && result.status == SolveStatus::converged)
      result.status = SolveStatus::memory_limit;
    restrict_refinement_ = false;  // the move's refinement is done
    moved_receivers_ = {};
    finish_counts();
    return result;
  }

 public:
  /// Takes the emission of every root from `materials` (indexed like the scene's): a lighting
  /// change reuses the hierarchy and the links, so only the solve runs again (and, with a
  /// radiosity-weighted oracle, refinement where the new light asks for it).
  void set_emission(std::span<const Material> materials) {
    forest_.set_emission(faces_, materials);
    restrict_refinement_ = false;  // new light: every link is judged again
    update_context();
  }

  /// Takes the emission and the reflectance of every root from `materials` (indexed like the
  /// scene's): a material change keeps the hierarchy and the links (neither a factor nor a
  /// visibility depends on them), and the next solve() refines where the new light asks. Throws
  /// InputError, changing nothing, when a material's double_sided differs from the one the
  /// solver was built with (that changes the roots: build a new solver).
  void set_materials(std::span<const Material> materials) {
    for (std::uint32_t r = 0; r < forest_.roots().size(); ++r) {
      const std::uint32_t f = forest_.roots()[r].face;
      HRAD_CHECK_LT(faces_[f].material, materials.size());
      const bool two = forest_.root_of_face(FaceIndex(f), true) !=
                       forest_.root_of_face(FaceIndex(f), false);
      if (materials[faces_[f].material].double_sided != two)
        HRAD_THROW(InputError("set_materials", "material " +
                                                   std::to_string(faces_[f].material) +
                                                   " changes double_sided, which changes the "
                                                   "patches: build a new solver"));
    }
    forest_.set_materials(faces_, materials);
    if (!clusters_.empty()) clusters_.refit(forest_);
    pull_clusters();
    restrict_refinement_ = false;  // new light: every link is judged again
    update_context();
  }

  /// Moves surface `surface` (InputFace::surface: a glTF node's mesh, a SceneBuilder mesh) to
  /// `m`, an affine map from where it was built (not from where it is: moving it by the identity
  /// puts it back, to the bit). The hierarchy and the radiosities are kept and only what the move
  /// touches is made again (the solver's comment, "Moving surfaces"); the next solve() continues
  /// from there. Needs HierarchicalOptions::dynamic, and a visibility constructed non-const that
  /// can move surfaces (EmbreeVisibility with VisibilityOptions::movable_surfaces), or none
  /// (Unoccluded). Throws InputError, changing nothing, for a surface the faces do not have, a
  /// matrix with a non-finite entry or a last row other than (0, 0, 0, 1), one that is not
  /// invertible or mirrors (determinant ≤ 0), or one that puts a corner at a non-finite place.
  MotionUpdate set_transform(std::uint32_t surface, const glm::mat4& m) {
    HRAD_CHECK_MSG(options_.dynamic,
                   "set_transform needs HierarchicalOptions::dynamic, set before the first solve");
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<std::uint32_t>& moved = roots_of_surface(surface);
    check_transform(surface, m, moved);
    MotionUpdate up;
    if (surface_transform_[surface] == m) {
      up.links_kept = links_.size();
      return last_motion_ = up;
    }
    if constexpr (requires(Vis& v) { v.set_transform(surface, m); }) {
      HRAD_CHECK_MSG(movable_vis_ != nullptr,
                     "set_transform: construct the solver with a non-const visibility to move "
                     "surfaces in it");
      movable_vis_->set_transform(surface, m);
    }
    surface_transform_[surface] = m;
    Bounds old_box, new_box;
    for (const std::uint32_t r : moved)
      for (const glm::vec3& c : forest_.node(r).polygon()) old_box.extend(c);
    forest_.transform_roots(moved, m);
    for (const std::uint32_t r : moved)
      for (const glm::vec3& c : forest_.node(r).polygon()) new_box.extend(c);
    if (!clusters_.empty()) {
      clusters_.refit(forest_);
      pull_clusters();  // the members' normals may have turned
    }
    update_context();

    // Which nodes the move touches: the moved roots and everything below them, and the clusters
    // holding any of them (children come after their parents).
    std::vector<std::uint8_t> moved_root(forest_.roots().size(), 0);
    for (const std::uint32_t r : moved) moved_root[r] = 1;
    std::vector<std::uint8_t> touched(clusters_.clusters().size(), 0);
    for (std::size_t c = clusters_.clusters().size(); c-- > 0;)
      for (const std::uint32_t id : clusters_.cluster(std::uint32_t(c)).child)
        touched[c] |= is_cluster_id(id) ? touched[cluster_of_id(id)] : moved_root[id];
    auto inside = [&](std::uint32_t id) {
      return !is_cluster_id(id) && moved_root[forest_.node(id).root] != 0;
    };
    auto touches = [&](std::uint32_t id) {
      return is_cluster_id(id) ? touched[cluster_of_id(id)] != 0 : inside(id);
    };
    // (1) The links the move touches go; (2) those whose shaft meets either place are traced
    // again, in parallel, each into its own slot.
    std::vector<Candidate> candidates;
    std::vector<std::uint8_t> fate(links_.size(), 0);  // 0 kept, 1 traced again, 2 made again
    exec_.for_each(links_.size(), [&](std::size_t i) {
      const Link& l = links_[i];
      if (touches(l.receiver) || touches(l.source)) {
        fate[i] = 2;
      } else {
        // Touching counts as meeting here: a link is kept only when its shaft clearly misses.
        const Shaft shaft(bounds_of(l.receiver), bounds_of(l.source));
        fate[i] = !shaft.misses(old_box, 0.0) || !shaft.misses(new_box, 0.0);
      }
    });
    std::size_t stay = 0;
    std::vector<std::uint32_t> again;
    for (std::size_t i = 0; i < links_.size(); ++i) {
      const Link& l = links_[i];
      if (fate[i] == 2) {
        ++up.links_removed;
        candidates.push_back({l.receiver, l.source, no_group});
        continue;
      }
      if (fate[i] == 1) again.push_back(std::uint32_t(stay));
      links_[stay++] = l;
    }
    links_.resize(stay);
    std::vector<std::uint8_t> keep(again.size(), 1);
    std::vector<std::uint32_t> rays(again.size(), 0);
    exec_.for_each(again.size(), [&](std::size_t k) {
      Link& l = links_[again[k]];
      const bool was_settled = settled(l);
      Link fresh;
      std::uint8_t culled = 0;
      keep[k] = make_link_or_nothing(l.receiver, l.source, fresh, rays[k], culled);
      if (!keep[k]) return;
      // A settled link still hidden stays settled; one that sees light again is judged anew.
      if (was_settled && !(fresh.visibility > 0.0f)) settle(fresh);
      l = fresh;
    });
    for (std::size_t k = 0; k < again.size(); ++k) {
      counts_.shadow_rays += rays[k];
      // Dynamic, every pair but a root's with itself is a link (make_link_or_nothing).
      HRAD_CHECK(keep[k]);
    }
    up.links_reevaluated = again.size();
    up.links_kept = links_.size() - again.size();

    // The pairs the move touched, made again at their level (opened, should a moved cluster now
    // be too near the other end): dynamic, a pair that carried nothing is still a link, so these
    // cover what they covered, the move's new light included.
    const std::size_t before = links_.size();
    evaluate(expand(std::move(candidates)), links_);
    up.links_made = links_.size() - before;
    // Where the move left the links finer than the light now asks, they merge again.
    std::vector<std::uint32_t> dirty = std::move(again);
    for (std::size_t i = before; i < links_.size(); ++i) dirty.push_back(std::uint32_t(i));
    if (options_.motion_coarsening) {
      up.links_merged = coarsen(dirty);
    } else {
      changed_links_ = std::move(dirty);
    }
    // The next solve judges again only the links of the receivers the move gave new links (and
    // those refinement gives new ones then): the rest of the hierarchy stands as it was.
    if (linked_) {  // (unlinked, the next solve links and refines everything anyway)
      moved_receivers_.resize(forest_.nodes().size(), clusters_.clusters().size());
      for (const std::uint32_t i : changed_links_) moved_receivers_[links_[i].receiver] = 1;
      restrict_refinement_ = true;
    }
    // The links are no longer sorted by receiver: the next refinement sorts them again.
    offsets_.clear();
    cluster_offsets_.clear();
    up.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return last_motion_ = up;
  }

  /// Surface `surface`'s transform from where it was built (the identity unless moved).
  glm::mat4 transform_of(std::uint32_t surface) const {
    return surface < surface_transform_.size() ? surface_transform_[surface] : glm::mat4(1.0f);
  }
  /// What the last set_transform did.
  const MotionUpdate& last_motion() const { return last_motion_; }

  const PatchForest<Traits>& forest() const { return forest_; }
  /// The clusters above the root patches (empty without clustering); links name a cluster by
  /// cluster_id(c) (core/cluster_tree.hpp).
  const ClusterTree& clusters() const { return clusters_; }
  /// B of every cluster: the area-weighted mean of its members'.
  std::span<const Color> cluster_radiosity() const { return cluster_b_; }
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

  // The links now: links_, or while a refinement round runs (links_ empty), those of its last
  // pass.
  std::size_t link_count() const { return links_.empty() ? refining_links_ : links_.size(); }

  // What the solver's arrays hold now (capacities), as counts().memory_bytes counts them.
  std::size_t held_bytes() const {
    return forest_.memory_bytes() + links_.capacity() * sizeof(Link) +
           (offsets_.capacity() + cluster_offsets_.capacity()) * sizeof(std::uint32_t) +
           clusters_.memory_bytes() + cluster_b_.capacity() * sizeof(Color) +
           cluster_power_.capacity() * sizeof(Power) + cluster_scale_.capacity() * sizeof(float) +
           gathered_slope_.capacity() * sizeof(Slope) +
           gathered_curvature_.capacity() * sizeof(Curvature) + spread_.capacity() * sizeof(float);
  }

  void finish_counts() {
    counts_.roots = forest_.roots().size();
    counts_.merged_faces = merge_.merged_faces;
    counts_.merged_roots = merge_.merged_groups;
    counts_.regions_not_convex = merge_.regions_not_convex;
    counts_.elements = forest_.nodes().size();
    counts_.leaves = forest_.leaf_count();
    counts_.links = links_.size();
    counts_.clusters = clusters_.clusters().size();
    counts_.cluster_links = 0;
    counts_.sampled_links = 0;
    for (const Link& l : links_) {
      counts_.cluster_links += is_cluster_id(l.receiver) || is_cluster_id(l.source);
      counts_.sampled_links += l.sampled();
    }
    counts_.memory_bytes = held_bytes();
  }

  // ---- Nodes: a patch node's index, or a cluster's (cluster_id) ----
  const ClusterNode& cluster_of(std::uint32_t id) const {
    return clusters_.cluster(cluster_of_id(id));
  }
  double area_of(std::uint32_t id) const {
    return is_cluster_id(id) ? double(cluster_of(id).area) : double(forest_.node(id).area);
  }
  glm::vec3 centre_of(std::uint32_t id) const {
    return is_cluster_id(id) ? cluster_of(id).centre : forest_.node(id).centre;
  }
  glm::vec3 normal_of(std::uint32_t patch) const {
    return forest_.roots()[forest_.node(patch).root].normal;
  }
  // The radius of a node's bounding sphere about centre_of.
  double radius_of(std::uint32_t id) const {
    if (is_cluster_id(id)) return cluster_of(id).radius;
    const PatchNode& n = forest_.node(id);
    double r = 0.0;
    for (const glm::vec3& c : n.polygon()) r = std::max(r, double(glm::distance(c, n.centre)));
    return r;
  }
  // A cluster's key: the top bit set, which no patch key has (the root index is below 2^24).
  std::uint64_t key_of(std::uint32_t id) const {
    return is_cluster_id(id) ? (std::uint64_t(1) << 63) | cluster_of_id(id) : forest_.node(id).key;
  }
  const Color& b_of(std::uint32_t id) const {
    return is_cluster_id(id) ? cluster_b_[cluster_of_id(id)] : forest_.radiosity()[id];
  }
  double reflectance_of(std::uint32_t id) const {
    return is_cluster_id(id)
               ? double(cluster_of(id).reflectance)
               : double(ColorTraits<Color>::max_channel(forest_.root_of(id).reflectance));
  }
  static bool is_cluster_link(const Link& l) {
    return is_cluster_id(l.receiver) || is_cluster_id(l.source);
  }
  // A node's children (a cluster's two, an inner patch's four); none for a leaf patch.
  struct Children {
    std::array<std::uint32_t, 4> id{};
    std::uint32_t count = 0;
  };
  Children children_of(std::uint32_t id) const {
    Children c;
    if (is_cluster_id(id)) {
      c.id[0] = cluster_of(id).child[0];
      c.id[1] = cluster_of(id).child[1];
      c.count = 2;
    } else if (!forest_.node(id).is_leaf()) {
      for (std::uint32_t k = 0; k < 4; ++k) c.id[k] = forest_.node(id).first_child + k;
      c.count = 4;
    }
    return c;
  }

  // Σ A_m·max(0, n_m·w) over the members m of node `id` (its projected area towards unit
  // direction w), and with kPower Σ B_m·A_m·max(0, n_m·w) too, walked depth first so that the
  // order, and the rounding of the sums, is fixed: a patch exactly; a cluster whose members all
  // face w (cone_side) as w·a and w·P (a its vector area, P = Σ B_m·A_m·n_m from pull_clusters),
  // one whose members all face away as nothing, both exact without visiting them; a cluster of
  // mixed members opened, down to `levels` below `id` (kAllLevels: to the patches), and at that
  // depth estimated from its area and vector area with its mean B (estimated_projected_area).
  // The cones spare most of the walk: a cluster on one wall, or on a gently curved surface, is
  // one step. (A walk of every member five levels down took about 40 % of a clustered solve.)
  static constexpr int kExactLevels = 5;
  static constexpr int kAllLevels = 62;  // a median-split tree of 2^31 roots is 31 deep
  struct Projected {
    double area = 0.0;
    Accum power{};
  };
  template <bool kPower>
  Projected projected_sum(std::uint32_t id, const glm::vec3& w, int levels) const {
    Projected out;
    // Depth first, a binary tree: the stack holds at most one node per level, plus one.
    std::array<std::uint32_t, kAllLevels + 2> stack;
    std::array<int, kAllLevels + 2> level;
    int top = 0;
    stack[top] = id;
    level[top++] = 0;
    while (top > 0) {
      --top;
      const std::uint32_t x = stack[top];
      const int lv = level[top];
      if (!is_cluster_id(x)) {
        const double a = double(forest_.node(x).area) * std::max(0.0f, glm::dot(normal_of(x), w));
        out.area += a;
        if constexpr (kPower) out.power += a * Accum(b_of(x));
        continue;
      }
      const ClusterNode& c = cluster_of(x);
      const ConeSide side = cone_side(c, w);
      if (side == ConeSide::back) continue;
      if (side == ConeSide::front) {
        out.area += double(glm::dot(w, c.vector_area));
        if constexpr (kPower) {
          const Power& p = cluster_power_[cluster_of_id(x)];
          for (int ch = 0; ch < kChannels; ++ch)
            out.power[ch] += double(glm::dot(PowerVector(w), p[ch]));
        }
      } else if (lv == levels) {
        const double a = estimated_projected_area(c, w);
        out.area += a;
        if constexpr (kPower) out.power += a * Accum(b_of(x));
      } else {
        HRAD_CHECK_LE(top + 2, int(stack.size()));
        for (std::uint32_t k : c.child) {
          stack[top] = k;
          level[top++] = lv + 1;
        }
      }
    }
    return out;
  }

  // The projected area of node `id` towards unit direction w: Σ A_i·max(0, n_i·w) over its
  // members, opened exactly down to `levels` below it and estimated beneath (projected_sum).
  // Isotropic clusters: A/4.
  double projected_area(std::uint32_t id, const glm::vec3& w, int levels = kExactLevels) const {
    if (!is_cluster_id(id))
      return double(forest_.node(id).area) * std::max(0.0f, glm::dot(normal_of(id), w));
    if (options_.cluster_transfer == ClusterTransfer::isotropic) return 0.25 * area_of(id);
    return projected_sum<false>(id, w, levels).area;
  }

  // The radiosity source `id` sends towards unit direction w: a patch's B; for a cluster its
  // members' B weighted by their projected areas towards w, Σ B_m·A_m(w) / Σ A_m(w), over the
  // parts projected_area sums (each mixed cluster at the depth limit with its mean B), so that it
  // and the projected area in the link's G agree. Its mean B when nothing faces w, and for
  // isotropic clusters. Moving from the mean to this took the Cornell box cut 16 × 16 per face
  // from 2.99 % to 2.01 % of its power lost (docs/decisions.md, "Clusters").
  Accum emitted_towards(std::uint32_t id, const glm::vec3& w) const {
    if (!is_cluster_id(id) || options_.cluster_transfer == ClusterTransfer::isotropic)
      return Accum(b_of(id));
    const Projected p = projected_sum<true>(id, w, kExactLevels);
    return p.area > 0.0 ? p.power / p.area : Accum(b_of(id));
  }

  // What source `src` sends to receiver `r` along their link, per unit transport.
  // A sampled link's source sends its mean B.
  Accum source_radiosity(const Link& l) const {
    const std::uint32_t src = l.source, r = l.receiver;
    if (!is_cluster_id(src) || l.sampled()) return Accum(b_of(src));
    const glm::vec3 d = centre_of(r) - centre_of(src);
    const float len = glm::length(d);
    return len > 0.0f ? emitted_towards(src, d / len) : Accum(b_of(src));
  }

  // Pulls B up the clusters: each the area-weighted mean of its children's (children come after
  // their parent, so a pass from the last cluster visits children first).
  // With oriented transfers, each cluster's P = Σ B_m·A_m·n_m (per channel) too, for
  // projected_sum.
  void pull_clusters() {
    const bool oriented = options_.cluster_transfer != ClusterTransfer::isotropic;
    for (std::size_t c = cluster_b_.size(); c-- > 0;) {
      const ClusterNode& k = clusters_.cluster(std::uint32_t(c));
      Accum sum{};
      Power power{};
      for (std::uint32_t id : k.child) {
        sum += area_of(id) * Accum(b_of(id));
        if (!oriented) continue;
        if (is_cluster_id(id)) {
          const Power& p = cluster_power_[cluster_of_id(id)];
          for (int ch = 0; ch < kChannels; ++ch) power[ch] += p[ch];
        } else {
          const PowerVector n(normal_of(id));
          for (int ch = 0; ch < kChannels; ++ch)
            power[ch] += PowerScalar(forest_.node(id).area * b_of(id)[ch]) * n;
        }
      }
      cluster_b_[c] = k.area > 0.0f ? Color(sum / double(k.area)) : Color{};
      if (oriented) cluster_power_[c] = power;
    }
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

  // The part of node x in front of the plane of node `plane` (normal n): x itself unless a corner
  // is behind it by more than the plane tolerance, else x clipped to the plane (a quad may become
  // a pentagon). A link's visibility is sampled between the two front parts. The factor already
  // leaves out what lies behind (the estimators' front part; the contour integral clips the source
  // to the receiver's horizon), and a ray to the back of a one-sided face is hidden, so sampling
  // the whole patches counted the part behind twice: a floor reaching under table and chair legs
  // exchanged 57 to 70 % of the light it should with their sides, and a closed hall of 6 188
  // faces lost 2.6 % of its power (0.5 % with the front parts).
  using FrontPolygon = SmallPolygon<glm::vec3, 8>;
  FrontPolygon front_of(const PatchNode& x, const PatchNode& plane, const glm::vec3& n) const {
    FrontPolygon out;
    const glm::dvec3 o(plane.centre), dn(n);
    bool behind = false;
    for (std::uint32_t k = 0; k < x.count; ++k)
      behind = behind || glm::dot(dn, glm::dvec3(x.corner[k]) - o) < -plane_tolerance_;
    if (!behind) {
      for (const glm::vec3& c : x.polygon()) out.push_back(c);
      return out;
    }
    const auto clip = clip_polygon_to_halfspace<double>(x.polygon(), o, dn);
    if (clip.size() < 3) {  // only touches the plane: facing() let it through on the tolerance
      for (const glm::vec3& c : x.polygon()) out.push_back(c);
      return out;
    }
    for (const glm::dvec3& c : clip) out.push_back(glm::vec3(c));
    return out;
  }

  // Whether no root patch but ra and rb (the two ends' own) has its box inside the shaft between
  // the boxes of polygons a and b (core/shaft.hpp): walked down the cluster tree, a cluster whose
  // box lies outside skipped whole. A root flush with the shaft's boundary, within the plane
  // tolerance, is outside (a wall beside the floor under a floor-to-ceiling link). Without
  // clusters, never.
  // With `blocked_by` (a margin: blocking is looked for), a root in the shaft that cuts it whole
  // (core/shaft.hpp, blocks) sets `blocked` and ends the walk; the first kBlockerTries roots met
  // in the shaft are tried, no more. (Trying them all made a hall of 98 828 faces take 283 s
  // instead of 15 s: a large shaft holds thousands of roots, which the walk for an empty shaft
  // never visits, as it stops at the first.)
  template <class PolygonA, class PolygonB>
  bool shaft_clear(const PolygonA& a, std::uint32_t ra, const PolygonB& b, std::uint32_t rb,
                   double blocked_by = -1.0, bool* blocked = nullptr) const {
    if (clusters_.empty()) return false;
    Bounds ba, bb;
    for (const glm::vec3& c : a.vertices()) ba.extend(c);
    for (const glm::vec3& c : b.vertices()) bb.extend(c);
    const Shaft shaft(ba, bb);
    std::array<std::uint32_t, kAllLevels + 2> stack;
    int top = 0;
    stack[top++] = cluster_id(0);
    int tries = 0;
    while (top > 0) {
      const std::uint32_t x = stack[--top];
      if (!is_cluster_id(x)) {
        if (x != ra && x != rb && !shaft.misses(clusters_.root_bounds(x), plane_tolerance_)) {
          if (!(blocked_by >= 0.0)) return false;
          if (blocks(forest_.node(x).polygon(), ba, bb, blocked_by)) {
            *blocked = true;
            return false;
          }
          if (++tries == kBlockerTries) return false;
        }
        continue;
      }
      const ClusterNode& c = cluster_of(x);
      if (shaft.misses(c.bounds, plane_tolerance_)) continue;
      HRAD_CHECK_LE(top + 2, int(stack.size()));
      stack[top++] = c.child[0];
      stack[top++] = c.child[1];
    }
    return tries == 0;
  }
  static constexpr int kBlockerTries = 4;

  // Samples the visibility of the links `which` marks among the first n, whose rays were all
  // blocked, again before they are dropped (HierarchicalOptions::hidden_link_samples): a link
  // whose new pairs see something takes their estimate. Dropping a link because its rays saw
  // nothing, where a link whose rays saw something is refined and sampled anew, is a biased
  // stopping rule: it loses, on average, the light those rays missed (the light through a hole,
  // test_hidden_links.cpp). A second, independent estimate for every such link, whose mean is
  // its visibility, takes most of that loss away: through the test's hole 46 % lost becomes 3.7 %
  // with 64 pairs and 1.6 % with 1 024 (what remains is not this rule's).
  void resample_hidden(std::vector<Link>& links, const std::vector<std::uint8_t>& which,
                       std::size_t n) {
    if (options_.hidden_link_samples <= 0) return;
    std::vector<std::uint32_t> rays(n, 0);
    exec_.for_each(n, [&](std::size_t i) {
      if (!which[i]) return;
      Link& l = links[i];
      const PatchNode& nr = forest_.node(l.receiver);
      const PatchNode& ns = forest_.node(l.source);
      const FrontPolygon front_r = front_of(nr, ns, normal_of(l.source));
      const FrontPolygon front_s = front_of(ns, nr, normal_of(l.receiver));
      const VisibilityEstimate v =
          vis_.fraction(front_r.vertices(), front_s.vertices(), options_.hidden_link_samples,
                        pair_seed(nr.key, ns.key, 0x68696464656e21ull));
      rays[i] = v.shadow_rays;
      if (v.visible_pairs > 0) l.visibility = typename Traits::Real(v.transfer_fraction());
    });
    for (std::size_t i = 0; i < n; ++i) {
      counts_.shadow_rays += rays[i];
      counts_.hidden_sampled += which[i];
      counts_.hidden_kept += which[i] && links[i].visibility > 0.0f;
    }
  }

  // Undoes refinement the move made needless (the coarsening of Drettakis and Sillion 1997):
  // four links of one node's children with one source (or of one receiver with one source's four
  // children), all among `dirty` (indices into links_: the links a move made again), become the
  // parent's link when all five see the whole source and the oracle keeps the parent's as it is
  // (judged on its own, nothing taken as cancelled), or when all four are settled and the
  // parent's is hidden too: a shadow the children see and the parent's rays miss stays.
  // Repeated up the tree while links merge. Returns how many links went; links_ is left
  // unsorted.
  std::size_t coarsen(std::vector<std::uint32_t> dirty) {
    struct Key {
      std::uint32_t parent, other, index;
      std::uint8_t side;  // 0: the receivers are the children, 1: the sources
    };
    std::size_t gone = 0;
    std::vector<std::uint8_t> removed(links_.size(), 0);
    std::vector<Key> keys;
    const std::vector<std::uint32_t> first_dirty = dirty;
    const std::size_t first_merged = links_.size();
    std::vector<std::uint8_t> claimed(links_.size(), 0);  // per link: in a group this pass
    for (int pass = 0; pass < 2 * PatchForest<Traits>::max_depth && !dirty.empty(); ++pass) {
      keys.clear();
      for (const std::uint32_t i : dirty) {
        if (removed[i]) continue;
        const Link& l = links_[i];
        for (std::uint8_t side = 0; side < 2; ++side) {
          const std::uint32_t end = side == 0 ? l.receiver : l.source;
          if (is_cluster_id(end)) continue;
          const std::uint32_t p = forest_.node(end).parent;
          if (p != PatchNode::none) keys.push_back({p, side == 0 ? l.source : l.receiver, i, side});
        }
      }
      std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
        return std::tie(a.side, a.parent, a.other, a.index) <
               std::tie(b.side, b.parent, b.other, b.index);
      });
      // A node pair has one link at most, so four keys alike are the four children's links.
      struct Group {
        std::uint32_t first;  // into keys
        Link parent;
        std::uint8_t merge = 0;
      };
      std::vector<Group> groups;
      claimed.resize(links_.size(), 0);
      for (std::size_t a = 0, b; a < keys.size(); a = b) {
        for (b = a + 1; b < keys.size() && keys[b].side == keys[a].side &&
                        keys[b].parent == keys[a].parent && keys[b].other == keys[a].other;)
          ++b;
        if (b - a != 4) continue;
        bool free = true;
        for (std::size_t k = a; k < b; ++k) free = free && !claimed[keys[k].index];
        if (!free) continue;  // each link merges once a pass (receiver groups first)
        for (std::size_t k = a; k < b; ++k) claimed[keys[k].index] = 1;
        groups.push_back({std::uint32_t(a), Link{}, 0});
      }
      std::vector<std::uint32_t> rays(groups.size(), 0);
      exec_.for_each(groups.size(), [&](std::size_t g) {
        Group& x = groups[g];
        const Key& k = keys[x.first];
        const std::uint32_t r = k.side == 0 ? k.parent : k.other;
        const std::uint32_t s = k.side == 0 ? k.other : k.parent;
        std::uint8_t culled = 0;
        if (!make_link_or_nothing(r, s, x.parent, rays[g], culled)) return;
        bool all_settled = true, all_seen = true;
        for (std::uint32_t j = 0; j < 4; ++j) {
          const Link& c = links_[keys[x.first + j].index];
          all_settled = all_settled && settled(c);
          all_seen = all_seen && c.visibility >= 1.0f;
        }
        if (!(x.parent.visibility > 0.0f)) {
          if (all_settled) {
            settle(x.parent);
            x.merge = 1;
          }
          return;
        }
        // A shadow the children see and the parent's rays may miss: not merged.
        x.merge = all_seen && x.parent.visibility >= 1.0f &&
                  oracle_(state_of(x.parent, 1.0), context_) == Refine::keep;
      });
      dirty.clear();
      for (const Key& k : keys) claimed[k.index] = 0;
      for (std::size_t g = 0; g < groups.size(); ++g) {
        counts_.shadow_rays += rays[g];
        if (!groups[g].merge) continue;
        for (std::uint32_t j = 0; j < 4; ++j) removed[keys[groups[g].first + j].index] = 1;
        dirty.push_back(std::uint32_t(links_.size()));
        links_.push_back(groups[g].parent);
        removed.push_back(0);
        gone += 3;
      }
    }
    // The links the move changed (those of `dirty` at first, and the merged), as they stand
    // after the compaction.
    std::vector<std::uint8_t> changed(links_.size(), 0);
    for (const std::uint32_t i : first_dirty) changed[i] = 1;
    for (std::size_t i = first_merged; i < links_.size(); ++i) changed[i] = 1;
    changed_links_.clear();
    std::size_t stay = 0;
    for (std::size_t i = 0; i < links_.size(); ++i)
      if (!removed[i]) {
        if (changed[i]) changed_links_.push_back(std::uint32_t(stay));
        links_[stay++] = links_[i];
      }
    links_.resize(stay);
    return gone;
  }

  // Dynamic: a link whose rays were all blocked, and whose children's were too, is kept carrying
  // nothing (HierarchicalOptions::dynamic), marked by its visibility's sign (−0), so that
  // refinement leaves it be until set_transform traces it again.
  static bool settled(const Link& l) { return std::signbit(l.visibility); }
  static void settle(Link& l) { l.visibility = -typename Traits::Real(0); }

  // The root patches of surface `surface`, or InputError when the faces have none.
  const std::vector<std::uint32_t>& roots_of_surface(std::uint32_t surface) {
    if (roots_of_surface_.empty()) {
      std::uint32_t n = 0;
      for (const InputFace& f : faces_) n = std::max(n, f.surface + 1);
      roots_of_surface_.resize(n);
      surface_transform_.assign(n, glm::mat4(1.0f));
      for (std::uint32_t r = 0; r < forest_.roots().size(); ++r)
        roots_of_surface_[faces_[forest_.roots()[r].face].surface].push_back(r);
    }
    if (surface >= roots_of_surface_.size() || roots_of_surface_[surface].empty())
      HRAD_THROW(InputError("set_transform", "surface " + std::to_string(surface) +
                                                 ": no face of the scene is on it (" +
                                                 std::to_string(roots_of_surface_.size()) +
                                                 " surfaces)"));
    return roots_of_surface_[surface];
  }

  void check_transform(std::uint32_t surface, const glm::mat4& m,
                       std::span<const std::uint32_t> roots) const {
    const std::string what = "surface " + std::to_string(surface) + ": the transform ";
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(m[c][r]))
          HRAD_THROW(InputError("set_transform", what + "has a non-finite entry"));
    if (m[0][3] != 0.0f || m[1][3] != 0.0f || m[2][3] != 0.0f || m[3][3] != 1.0f)
      HRAD_THROW(InputError("set_transform", what + "is not affine (its last row is not 0 0 0 1)"));
    double scale = 0.0;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) scale = std::max(scale, std::abs(double(m[c][r])));
    const double det = glm::determinant(glm::dmat3(glm::mat3(m)));
    const double tiny = 1e-9 * scale * scale * scale;
    if (!(std::abs(det) > tiny) || !(scale > 0.0)) {
      std::ostringstream d;
      d << what << "is not invertible (determinant " << det << ")";
      HRAD_THROW(InputError("set_transform", d.str()));
    }
    if (det < 0.0)
      HRAD_THROW(InputError("set_transform", what + "mirrors (negative determinant): its "
                                                    "faces would turn inside out"));
    for (const std::uint32_t r : roots)
      for (const glm::vec3& c : forest_.rest_corners(r)) {
        const glm::vec3 p(m * glm::vec4(c, 1.0f));
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
          HRAD_THROW(InputError("set_transform", what + "puts a corner at a non-finite place"));
      }
  }

  Bounds bounds_of(std::uint32_t id) const {
    if (is_cluster_id(id)) return cluster_of(id).bounds;
    Bounds b;
    for (const glm::vec3& c : forest_.node(id).polygon()) b.extend(c);
    return b;
  }

  // make_link, but with HierarchicalOptions::dynamic a pair that carries nothing for now (not
  // facing, a cluster behind a patch's plane: expand lets those through then) is still a link,
  // of factor 0, settled, so that a move can make it carry light; only a root's pair with itself,
  // which never can, is none.
  bool make_link_or_nothing(std::uint32_t r, std::uint32_t s, Link& out, std::uint32_t& rays,
                            std::uint8_t& culled) const {
    rays = 0;
    culled = 0;
    if (!options_.dynamic) return make_link(r, s, out, rays, culled);
    const bool same_root =
        !is_cluster_id(r) && !is_cluster_id(s) && forest_.node(r).root == forest_.node(s).root;
    if (same_root) return false;
    if ((is_cluster_id(r) || is_cluster_id(s)) && classify(r, s) == Pair::drop) {
      out = {r, s, typename Traits::Real(0), typename Traits::Real(0)};
    } else if (!make_link(r, s, out, rays, culled)) {
      out = {r, s, typename Traits::Real(0), typename Traits::Real(0)};
    } else {
      return true;
    }
    out.set_deviation(FormFactorEstimate{});
    settle(out);
    return true;
  }

  // The link receiver ← source with its form factor and visibility, or false when it carries
  // nothing (not facing, zero factor, wholly hidden). `rays` receives the shadow rays traced,
  // `culled` 1 when its shaft was empty (shaft_clear), so that it needed none, 2 when a surface
  // cut its whole shaft (HierarchicalOptions::shaft_blocking), so that it carries nothing.
  bool make_link(std::uint32_t r, std::uint32_t s, Link& out, std::uint32_t& rays,
                 std::uint8_t& culled) const {
    rays = 0;
    culled = 0;
    if (is_cluster_id(r) || is_cluster_id(s)) return make_cluster_link(r, s, out, rays);
    const PatchNode& nr = forest_.node(r);
    const PatchNode& ns = forest_.node(s);
    const glm::vec3 normal_r = forest_.roots()[nr.root].normal;
    const glm::vec3 normal_s = forest_.roots()[ns.root].normal;
    if (nr.root == ns.root || !facing(nr, normal_r, ns, normal_s)) return false;
    const FormFactorEstimate f = estimator_(nr, normal_r, ns, normal_s);
    if (!(f.value > 0.0)) return false;
    const FrontPolygon front_r = front_of(nr, ns, normal_s), front_s = front_of(ns, nr, normal_r);
    VisibilityEstimate v;
    bool blocked = false;
    double blocked_by = -1.0;  // no blocking looked for
    if constexpr (requires { requires Vis::faces_occlude; })
      if (options_.shaft_blocking)
        blocked_by = std::max(plane_tolerance_, 2.0 * double(vis_.ray_offset()));
    if (options_.shaft_culling &&
        shaft_clear(front_r, nr.root, front_s, ns.root, blocked_by, &blocked)) {
      // No other surface enters the shaft: every ray would get through.
      v.fraction = v.weighted = 1.0f;
      v.visible_pairs = std::uint32_t(options_.visibility_samples);
      culled = 1;
    } else if (blocked) {
      culled = 2;
      if (!options_.dynamic) return false;
      out = {r, s, typename Traits::Real(f.value), typename Traits::Real(0)};
      out.set_deviation(f);
      settle(out);
      return true;
    } else {
      v = vis_.fraction(front_r.vertices(), front_s.vertices(), options_.visibility_samples,
                        pair_seed(nr.key, ns.key));
    }
    rays = v.shadow_rays;
    // A link none of whose sample rays got through is kept while refining: it may be mostly, not
    // wholly, hidden, and its children can see what its samples missed. Refinement drops it if
    // the oracle keeps it as it is (refine_all). The link carries the kernel-weighted
    // visibility (VisibilityEstimate::transfer_fraction): a small patch beside a large one sees
    // most of its light from the large one's near part, and the area average misses that.
    out = {r, s, typename Traits::Real(f.value), typename Traits::Real(v.transfer_fraction())};
    if (options_.linear_irradiance && options_.visibility_gradient) {
      FormFactorEstimate fv = f;
      with_visibility(r, v, fv);
      out.set_deviation(fv);
    } else {
      out.set_deviation(f);
    }
    return true;
  }

  // Makes a link's deviations those of F·V rather than F (HierarchicalOptions::
  // visibility_gradient): at each of the receiver's sample points q_k, the transport is
  // (F + d_k)·V_k with V_k the visibility's plane fit there (clamped to [0, 1]), and the gather
  // weighs the deviation by V, so d_k becomes (F + d_k)·V_k / V − F.
  void with_visibility(std::uint32_t r, const VisibilityEstimate& v, FormFactorEstimate& f) const {
    const double vis = v.transfer_fraction();
    if (!(vis > 0.0 && vis < 1.0) || v.gradient == glm::vec3(0.0f)) return;
    const glm::dvec3 g(v.gradient), o(v.centre);
    const ReceiverPoints q = receiver_points(r);
    f.variation = 0.0;
    for (std::uint32_t k = 0; k < q.count; ++k) {
      const double vk = std::clamp(vis + glm::dot(g, glm::dvec3(q.point[k]) - o), 0.0, 1.0);
      f.deviation[k] = (f.value + f.deviation[k]) * vk / vis - f.value;
      f.variation += f.deviation[k] * f.deviation[k];
    }
    f.variation = std::sqrt(f.variation);
  }

  // The link receiver ← source where either is a cluster (the solver's comment, "Cluster links"),
  // or false when it carries nothing. The pair has passed expand (the ends are clear of each
  // other, and a cluster is wholly in front of a patch end).
  bool make_cluster_link(std::uint32_t r, std::uint32_t s, Link& out, std::uint32_t& rays) const {
    // A near pair that expand let through has an even kernel: the sampled model, from the same
    // samples.
    if (options_.sampled_cluster_links && lie_of(r, s) == Lie::near)
      return make_sampled_link(r, s, sample_kernel(r, s), out, rays);
    const glm::dvec3 cr(centre_of(r)), cs(centre_of(s));
    const double d = glm::length(cs - cr);
    if (!(d > 0.0)) return false;
    const glm::vec3 u = glm::vec3((cs - cr) / d);
    const double as = projected_area(s, -u);
    if (!(as > 0.0)) return false;
    const bool cluster_r = is_cluster_id(r);
    // The receiver's share: its projected area over its area (a cluster), or its cosine (a
    // patch), at the centre and at the four sample points.
    const double area_r = area_of(r);
    const double share = cluster_r ? projected_area(r, u) / area_r
                                   : double(std::max(0.0f, glm::dot(normal_of(r), u)));
    if (!(share > 0.0)) return false;
    // The point model between the centres, g·share, refined into the sum over pairs of pieces:
    // each end cut kPieceLevels levels down (up to 8 pieces a cluster; a patch is one), each pair
    // joined by its own centres, projected areas and distance. That takes the point model's bias
    // (it ignores how the cosines fall off over an extended end) down by about the square of the
    // pieces' extent over the ends'.
    const double g_point = as / (std::numbers::pi * d * d);
    const double transfer = piecewise_transfer(r, s);
    if (!(transfer > 0.0)) return false;
    const double factor = transfer / area_r;
    const double g = factor / share;
    // The kernel's variation over the ends: at four pairs of points (eight with eight samples),
    // each end's centre moved by 3/4 of its bounding radius along a tetrahedron's directions
    // (and their opposites), the source's the opposite way (a patch receiver takes its own
    // sample points, as the patch estimators do).
    static constexpr std::array<glm::dvec3, 4> tetra = {
        glm::dvec3(0.57735026918962584, 0.57735026918962584, 0.57735026918962584),
        glm::dvec3(0.57735026918962584, -0.57735026918962584, -0.57735026918962584),
        glm::dvec3(-0.57735026918962584, 0.57735026918962584, -0.57735026918962584),
        glm::dvec3(-0.57735026918962584, -0.57735026918962584, 0.57735026918962584)};
    const double rr = 0.75 * radius_of(r), rs = 0.75 * radius_of(s);
    FormFactorEstimate e(factor);
    for (int k = 0; k < kSamples; ++k) {
      // Eight samples: the cube's corners, the tetrahedron's and their opposites.
      const glm::dvec3 dir = k < 4 ? tetra[std::size_t(k)] : -tetra[std::size_t(k - 4)];
      glm::dvec3 q;
      if (cluster_r) {
        q = cr + rr * dir;
      } else {
        const PatchNode& n = forest_.node(r);
        if (std::uint32_t(k) >= samples_of(n)) continue;
        q = detail::sample_point(n, std::uint32_t(k));
      }
      const glm::dvec3 p = cs - rs * dir;
      const double dk = glm::length(p - q);
      double fk = 0.0;
      if (dk > 0.0) {
        const double share_k =
            cluster_r ? share
                      : std::max(0.0, glm::dot(glm::dvec3(normal_of(r)), (p - q) / dk));
        fk = as * share_k / (std::numbers::pi * dk * dk);
      }
      // The point model's relative change, applied to the piecewise factor.
      e.deviation[k] = factor * (fk / (g_point * share) - 1.0);
      e.variation += e.deviation[k] * e.deviation[k];
    }
    e.variation = std::sqrt(e.variation);
    const VisibilityEstimate v = cluster_visibility(r, s, u);
    rays = v.shadow_rays;
    // A cluster receiver's link stores G, what a member facing the source squarely gathers per
    // unit B_s (the push weighs it by each member's cosine); a patch receiver's, its factor.
    const double stored = cluster_r ? g : factor;
    out = {r, s, typename Traits::Real(stored), typename Traits::Real(v.fraction)};
    out.set_deviation(e);
    return true;
  }

  // The pieces of node id for piecewise_transfer: a patch itself; a cluster's descendants
  // kPieceLevels levels down (or root patches above that).
  static constexpr int kPieceLevels = 3;
  struct Pieces {
    std::array<std::uint32_t, 1 << kPieceLevels> id{};
    std::uint32_t count = 0;
  };
  Pieces pieces_of(std::uint32_t id) const {
    Pieces p;
    p.id[p.count++] = id;
    for (int level = 0; level < kPieceLevels; ++level) {
      Pieces next;
      for (std::uint32_t k = 0; k < p.count; ++k) {
        if (is_cluster_id(p.id[k])) {
          next.id[next.count++] = cluster_of(p.id[k]).child[0];
          next.id[next.count++] = cluster_of(p.id[k]).child[1];
        } else {
          next.id[next.count++] = p.id[k];
        }
      }
      p = next;
    }
    return p;
  }
  // The projected area of a piece towards w: summed over its members two levels down (the
  // estimate from area and vector area alone is poor for a piece of mixed orientations: three
  // squares facing +x, −x, +x get 1.5 A of their 2 A towards +x).
  double piece_projected_area(std::uint32_t id, const glm::vec3& w) const {
    return projected_area(id, w, kPieceExactLevels);
  }
  static constexpr int kPieceExactLevels = 2;
  // The unoccluded transfer between r and s, F_rs·A_r, as the sum over pairs of their pieces of
  // A_i(u)·A_j(−u) / (π d² + A_i(u) + A_j(−u)): two facing discs' transfer to second order
  // (between coaxial discs of areas A and B it is A·B/(π d² + A + B) less terms in (A·B)/d⁴; the
  // point-to-disc factor of Wallace, Elmquist and Haines 1989 with both ends extended), where the
  // point model A·B/(π d²) overestimates by (A + B)/(π d²).
  double piecewise_transfer(std::uint32_t r, std::uint32_t s) const {
    const Pieces pr = pieces_of(r), ps = pieces_of(s);
    double t = 0.0;
    for (std::uint32_t i = 0; i < pr.count; ++i) {
      const glm::dvec3 ci(centre_of(pr.id[i]));
      for (std::uint32_t j = 0; j < ps.count; ++j) {
        const glm::dvec3 dj = glm::dvec3(centre_of(ps.id[j])) - ci;
        const double d2 = glm::dot(dj, dj);
        if (!(d2 > 0.0)) continue;
        const glm::vec3 u(dj / std::sqrt(d2));
        const double a = piece_projected_area(pr.id[i], u), b = piece_projected_area(ps.id[j], -u);
        t += a * b / (std::numbers::pi * d2 + a + b);
      }
    }
    return t;
  }

  // A patch on node `id`'s surface: the node itself (a patch), or a member root patch drawn by
  // descending from the cluster, each child taken with probability in proportion to its projected
  // area towards w, times its B when `by_power` (its area where none has any). A source end is
  // drawn by power: the link carries the members' visible power, and where bright and dark
  // members are seen differently (a lamp below its ceiling hides the ceiling above it) a fraction
  // of rays drawn by area would take the dark members' shadow for the lamp's.
  std::uint32_t draw_surface(std::uint32_t id, const glm::vec3& w, Pcg32& rng,
                             bool by_power) const {
    while (is_cluster_id(id)) {
      const ClusterNode& c = cluster_of(id);
      std::array<double, 2> weight{};
      for (int k = 0; k < 2; ++k) {
        const std::uint32_t x = c.child[k];
        if (options_.cluster_transfer == ClusterTransfer::isotropic)
          weight[k] = area_of(x);
        else if (is_cluster_id(x))
          weight[k] = estimated_projected_area(cluster_of(x), w);
        else
          weight[k] = projected_area(x, w);
        if (by_power) weight[k] *= double(ColorTraits<Color>::max_channel(b_of(x)));
      }
      if (!(weight[0] + weight[1] > 0.0)) weight = {area_of(c.child[0]), area_of(c.child[1])};
      const double t = double(rng.uniform_float()) * (weight[0] + weight[1]);
      id = t < weight[0] ? c.child[0] : c.child[1];
    }
    return id;
  }

  // The visibility of a link with a cluster end: visibility_samples ray pairs, each between a
  // point on a surface drawn from each end (draw_surface: the receiver's by projected area, the
  // source's by power, from the B of the time). Seeded from the two keys, the end of the smaller
  // key drawn first. A pair of surfaces that do not face each other (by their centres) carries
  // nothing and is drawn again, up to four times the samples in all: counted, such a pair's ray
  // would run into its own object (a block's side seen past its edge) and pass for a shadow. That
  // took the Cornell box cut 16 × 16 per face from 2.02 % to 1.34 % of its power lost, the blocks'
  // faces' light most (docs/decisions.md, "Clusters"). The fraction is of the pairs that face.
  VisibilityEstimate cluster_visibility(std::uint32_t r, std::uint32_t s, const glm::vec3& u) const {
    const std::uint64_t kr = key_of(r), ks = key_of(s);
    Pcg32 rng(pair_seed(kr, ks, 0x636c7573746572ull));
    VisibilityEstimate out;
    const int n = options_.visibility_samples;
    int facing_pairs = 0;
    for (int j = 0; j < 4 * n && facing_pairs < n; ++j) {
      std::uint32_t ir, is;
      if (kr < ks) {
        ir = draw_surface(r, u, rng, false);
        is = draw_surface(s, -u, rng, true);
      } else {
        is = draw_surface(s, -u, rng, true);
        ir = draw_surface(r, u, rng, false);
      }
      const PatchNode &nr = forest_.node(ir), &ns = forest_.node(is);
      if (!(glm::dot(normal_of(is), nr.centre - ns.centre) > 0.0f) ||
          !(glm::dot(normal_of(ir), ns.centre - nr.centre) > 0.0f))
        continue;
      ++facing_pairs;
      const VisibilityEstimate v =
          vis_.fraction(nr.polygon(), ns.polygon(), 1, rng.next_u32() | (std::uint64_t(j) << 32));
      out.visible_pairs += v.visible_pairs;
      out.shadow_rays += v.shadow_rays;
    }
    out.fraction = facing_pairs > 0 ? float(out.visible_pairs) / float(facing_pairs) : 0.0f;
    return out;
  }

  // How a pair with a cluster end lies: `clear` when the point model may link it (two clusters
  // cluster_separation times their radii apart; a patch and a cluster as far, the cluster's box
  // wholly in front of the patch's plane), `behind` when a cluster's box is wholly behind a patch
  // end's plane (or in it: nothing passes), `straddles` when the box reaches both sides of it
  // (opened: the members behind would take the patch's light), `near` otherwise.
  enum class Lie { clear, near, straddles, behind };
  Lie lie_of(std::uint32_t r, std::uint32_t s) const {
    const bool cr = is_cluster_id(r), cs = is_cluster_id(s);
    const double d = glm::distance(glm::dvec3(centre_of(r)), glm::dvec3(centre_of(s)));
    const double clear = options_.cluster_separation * (radius_of(r) + radius_of(s));
    if (cr && cs) return d > clear ? Lie::clear : Lie::near;
    const std::uint32_t patch = cr ? s : r;
    const ClusterNode& c = cluster_of(cr ? r : s);
    const glm::dvec3 n(normal_of(patch)), o(forest_.node(patch).centre);
    bool front = false, behind = false;
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 corner((k & 1) ? c.bounds.hi.x : c.bounds.lo.x,
                              (k & 2) ? c.bounds.hi.y : c.bounds.lo.y,
                              (k & 4) ? c.bounds.hi.z : c.bounds.lo.z);
      const double h = glm::dot(n, corner - o);
      front = front || h > plane_tolerance_;
      behind = behind || h < -plane_tolerance_;
    }
    if (!front) return Lie::behind;
    if (behind) return Lie::straddles;
    return d > clear ? Lie::clear : Lie::near;
  }

  // The sampled model's samples of the pair r ← s (the solver's comment, "Sampled cluster links"):
  // kKernelSamples pairs of points, each on a member surface of each end drawn by area (the end of
  // the smaller key drawn first), seeded from the two keys, and the kernel of each pair. `even`
  // when every pair faces and the largest kernel is within kKernelSpread of the smallest; the
  // sampling stops at the first pair that says it is not.
  static constexpr int kKernelSamples = 16;
  static constexpr double kKernelSpread = 4.0;
  struct KernelSamples {
    std::array<glm::vec3, kKernelSamples> y{}, y_normal{};  // the source's points, for the
                                                            // deviations (receiver_points)
    std::array<double, kKernelSamples> kernel{};
    bool even = false;
  };
  // A member surface of node id: each child drawn in proportion to its area, times its B (largest
  // channel) when `by_power` (by area where neither child has any).
  std::uint32_t draw_member(std::uint32_t id, Pcg32& rng, bool by_power = false) const {
    while (is_cluster_id(id)) {
      const ClusterNode& c = cluster_of(id);
      double a0 = area_of(c.child[0]), a1 = area_of(c.child[1]);
      if (by_power) {
        const double p0 = a0 * double(ColorTraits<Color>::max_channel(b_of(c.child[0])));
        const double p1 = a1 * double(ColorTraits<Color>::max_channel(b_of(c.child[1])));
        if (p0 + p1 > 0.0) {
          a0 = p0;
          a1 = p1;
        }
      }
      const double t = double(rng.uniform_float()) * (a0 + a1);
      id = t < a0 ? c.child[0] : c.child[1];
    }
    return id;
  }
  // cos θ_x·cos θ_y / (π d²) between point x (normal nx) and point y (normal ny); 0 unless they
  // face each other.
  static double point_kernel(const glm::vec3& x, const glm::vec3& nx, const glm::vec3& y,
                             const glm::vec3& ny) {
    const glm::dvec3 w = glm::dvec3(y) - glm::dvec3(x);
    const double d2 = glm::dot(w, w);
    if (!(d2 > 0.0)) return 0.0;
    const double d = std::sqrt(d2);
    const double ca = glm::dot(glm::dvec3(nx), w) / d, cb = -glm::dot(glm::dvec3(ny), w) / d;
    if (!(ca > 0.0) || !(cb > 0.0)) return 0.0;
    return ca * cb / (std::numbers::pi * d2);
  }
  // The points of receiver r at which a sampled link gives its deviations, the same for all of
  // r's sampled links (so that the oracle's sum over r's links can cancel them as it does a
  // patch's): a patch's own sample points, three quarters of the way from its centre to each
  // corner (and with eight samples to each edge's midpoint); for a cluster, four (eight) points
  // drawn by area on its members from its key alone.
  struct ReceiverPoints {
    std::array<glm::vec3, kSamples> point{}, normal{};
    std::uint32_t count = 0;
  };
  ReceiverPoints receiver_points(std::uint32_t r) const {
    ReceiverPoints out;
    if (!is_cluster_id(r)) {
      const PatchNode& n = forest_.node(r);
      for (std::uint32_t k = 0; k < samples_of(n); ++k) {
        out.point[k] = k < n.count ? n.centre + 0.75f * (n.corner[k] - n.centre)
                                   : glm::vec3(detail::sample_point(n, k));
        out.normal[k] = normal_of(r);
        ++out.count;
      }
      return out;
    }
    Pcg32 rng(pair_seed(key_of(r), key_of(r), 0x7265636569766572ull));
    // One point in each of its four grandchildren (or children, where a child is a patch), so
    // that the points spread over the cluster: random ones may all miss the part where the light
    // changes (the members by a box's edge).
    std::array<std::uint32_t, kSamples> part{};
    const ClusterNode& c = cluster_of(r);
    for (int k = 0; k < kSamples; ++k) {
      const std::uint32_t child = c.child[(k % 4) / 2];
      part[k] = is_cluster_id(child) ? cluster_of(child).child[k % 2] : child;
    }
    for (int k = 0; k < kSamples; ++k) {
      const std::uint32_t id = draw_member(part[k], rng);
      const glm::vec2 u(rng.uniform_float(), rng.uniform_float());
      out.point[k] = RegionSampler(forest_.node(id).polygon()).map(u);
      out.normal[k] = normal_of(id);
      ++out.count;
    }
    return out;
  }
  KernelSamples sample_kernel(std::uint32_t r, std::uint32_t s) const {
    const std::uint64_t kr = key_of(r), ks = key_of(s);
    Pcg32 rng(pair_seed(kr, ks, 0x6e6561726b65726eull));
    KernelSamples out;
    double lo = DBL_MAX, hi = 0.0;
    for (int j = 0; j < kKernelSamples; ++j) {
      std::uint32_t ir, is;
      if (kr < ks) {
        ir = draw_member(r, rng);
        is = draw_member(s, rng);
      } else {
        is = draw_member(s, rng);
        ir = draw_member(r, rng);
      }
      const PatchNode &nr = forest_.node(ir), &ns = forest_.node(is);
      const glm::vec2 ur(rng.uniform_float(), rng.uniform_float());
      const glm::vec2 us(rng.uniform_float(), rng.uniform_float());
      const glm::vec3 x = RegionSampler(nr.polygon()).map(ur);
      const glm::vec3 y = RegionSampler(ns.polygon()).map(us);
      const double k = point_kernel(x, normal_of(ir), y, normal_of(is));
      if (!(k > 0.0)) return out;
      lo = std::min(lo, k);
      hi = std::max(hi, k);
      if (hi > kKernelSpread * lo) return out;
      out.y[j] = y;
      out.y_normal[j] = normal_of(is);
      out.kernel[j] = k;
    }
    out.even = true;
    return out;
  }

  // The sampled model's link r ← s (the solver's comment, "Sampled cluster links"), from the
  // even samples n that let expand take it: F = A_s·mean K (F·A_r = ∫∫K by the samples),
  // V = Σ K·v / Σ K over pairs of its own (one shadow ray each), and as deviations how the
  // factor at each of the receiver's points (receiver_points; A_s·mean K over the source's
  // samples) departs from F: how the irradiance varies over the receiver, which its members,
  // each taking F·V·B_s alike, do not see. Stored as F for either receiver.
  bool make_sampled_link(std::uint32_t r, std::uint32_t s, const KernelSamples& n, Link& out,
                         std::uint32_t& rays) const {
    // The samples are a function of the two keys and the geometry: the same that classify found
    // even. Otherwise the link's light would be lost without a word.
    HRAD_CHECK_MSG(n.even, "a near cluster pair taken as even is not on evaluation");
    double sum = 0.0;
    for (int j = 0; j < kKernelSamples; ++j) sum += n.kernel[j];
    if (!(sum > 0.0)) return false;
    // The visibility from pairs of its own, the source's point drawn by power (B of the time):
    // where bright and dark members are seen differently (a lamp below its ceiling hides the
    // ceiling above it), pairs drawn by area take the dark members' shadow for the lamp's. By
    // area, the Cornell box cut into 115 322 unmerged triangles lost 22 % of its light.
    double weight = 0.0, seen = 0.0;
    if constexpr (requires(glm::vec3 p) { vis_.visible(p, p); }) {
      Pcg32 rng(pair_seed(key_of(r), key_of(s), 0x76697369626c65ull));
      for (int j = 0; j < kKernelSamples; ++j) {
        const std::uint32_t ir = draw_member(r, rng), is = draw_member(s, rng, true);
        const glm::vec2 ur(rng.uniform_float(), rng.uniform_float());
        const glm::vec2 us(rng.uniform_float(), rng.uniform_float());
        const glm::vec3 x = RegionSampler(forest_.node(ir).polygon()).map(ur);
        const glm::vec3 y = RegionSampler(forest_.node(is).polygon()).map(us);
        const double k = point_kernel(x, normal_of(ir), y, normal_of(is));
        if (!(k > 0.0)) continue;
        weight += k;
        ++rays;
        if (vis_.visible(x, y)) seen += k;
      }
    }
    // No pair drawn by power facing (the bright members turned from the receiver, the dark ones,
    // whose area pairs all faced, towards it): taken as seen, the power pairs saying nothing.
    const double visibility = weight > 0.0 ? seen / weight : 1.0;
    const double factor = area_of(s) * sum / kKernelSamples;
    FormFactorEstimate e(factor);
    const ReceiverPoints q = receiver_points(r);
    for (std::uint32_t k = 0; k < q.count; ++k) {
      double at = 0.0;
      for (int j = 0; j < kKernelSamples; ++j)
        at += point_kernel(q.point[k], q.normal[k], n.y[j], n.y_normal[j]);
      e.deviation[k] = area_of(s) * at / kKernelSamples - factor;
      e.variation += e.deviation[k] * e.deviation[k];
    }
    e.variation = std::sqrt(e.variation);
    out = {r, s, typename Traits::Real(factor), typename Traits::Real(visibility)};
    out.set_deviation(e);
    out.set_sampled();
    return true;
  }

  // What to do with a candidate pair before it is evaluated.
  enum class Pair { evaluate, drop, open_receiver, open_source };
  Pair classify(std::uint32_t r, std::uint32_t s) const {
    const bool cr = is_cluster_id(r), cs = is_cluster_id(s);
    if (!cr && !cs) return Pair::evaluate;  // two patches: make_link decides
    if (r == s) return Pair::open_receiver;  // a cluster's light to itself: its children's pairs
    // Two clusters: the larger opened when they are near (unless the sampled model takes them). A
    // patch and a cluster: nothing when the cluster's box is wholly behind the patch's plane (or
    // in it), the cluster opened when the box straddles the plane or the two are not clear of
    // each other (a patch is never split here: only the oracle splits patches).
    const Lie lie = lie_of(r, s);
    if (lie == Lie::clear) return Pair::evaluate;
    if (lie == Lie::behind) return Pair::drop;
    if (lie == Lie::near && options_.sampled_cluster_links && sample_kernel(r, s).even)
      return Pair::evaluate;
    if (cr && cs) return radius_of(r) >= radius_of(s) ? Pair::open_receiver : Pair::open_source;
    return cr ? Pair::open_receiver : Pair::open_source;
  }

  // A candidate link: the pair, and the refined link it comes from (an index into the
  // hidden-parent flags of evaluate; none for the first linking).
  struct Candidate {
    std::uint32_t receiver, source, group;
  };
  static constexpr std::uint32_t no_group = PatchNode::none;

  // The pairs that replace candidate c when classify says to open one of its ends, in order.
  struct Opened {
    std::array<Candidate, 4> pair{};  // a cluster's self pair: its children's 2 · 2
    std::uint32_t count = 0;
  };
  Opened open(const Candidate& c, Pair p) const {
    Opened o;
    if (p == Pair::open_receiver) {
      const Children k = children_of(c.receiver);
      if (c.receiver == c.source) {
        for (std::uint32_t i = 0; i < k.count; ++i)
          for (std::uint32_t j = 0; j < k.count; ++j)
            if (i != j || is_cluster_id(k.id[i])) o.pair[o.count++] = {k.id[i], k.id[j], c.group};
      } else {
        for (std::uint32_t i = 0; i < k.count; ++i)
          o.pair[o.count++] = {k.id[i], c.source, c.group};
      }
    } else if (p == Pair::open_source) {
      const Children k = children_of(c.source);
      for (std::uint32_t i = 0; i < k.count; ++i)
        o.pair[o.count++] = {c.receiver, k.id[i], c.group};
    }
    return o;
  }

  // Replaces every candidate that classify says to open by its children's pairs, recursively, and
  // drops those it says carry nothing; the order (and so each group's contiguity) is kept. The
  // candidates are independent, so they are expanded in parallel, in chunks joined in order; a
  // short list (the first linking's one pair) is first widened breadth first, each opened
  // candidate replaced in place by its children's pairs, which keeps the order of the depth-first
  // walk. (Serial, the near pairs' samples (sample_kernel) held the linking of the hall of
  // 98 828 faces 0.9 s longer, 9.5 s against 8.6.)
  static constexpr std::size_t kWideCandidates = 4096;
  std::vector<Candidate> expand(std::vector<Candidate> in) const {
    std::vector<std::uint8_t> final_pair(in.size(), 0);  // classified: to be evaluated
    while (in.size() < kWideCandidates) {
      std::vector<Candidate> next;
      std::vector<std::uint8_t> next_final;
      bool opened = false;
      for (std::size_t i = 0; i < in.size(); ++i) {
        if (final_pair[i]) {
          next.push_back(in[i]);
          next_final.push_back(1);
          continue;
        }
        const Pair p = classify(in[i].receiver, in[i].source);
        if (p == Pair::evaluate || (p == Pair::drop && options_.dynamic)) {
          next.push_back(in[i]);
          next_final.push_back(1);
        } else if (p != Pair::drop) {
          const Opened o = open(in[i], p);
          next.insert(next.end(), o.pair.begin(), o.pair.begin() + o.count);
          next_final.insert(next_final.end(), o.count, 0);
          opened = true;
        }
      }
      in.swap(next);
      final_pair.swap(next_final);
      if (!opened) break;
    }
    const std::size_t chunks = std::min<std::size_t>(in.size(), 256);
    std::vector<std::vector<Candidate>> part(chunks);
    exec_.for_each(chunks, [&](std::size_t c) {
      std::vector<Candidate>& out = part[c];
      std::vector<Candidate> stack;
      for (std::size_t i = in.size() * c / chunks; i < in.size() * (c + 1) / chunks; ++i) {
        if (final_pair[i]) {
          out.push_back(in[i]);
          continue;
        }
        stack.push_back(in[i]);
        while (!stack.empty()) {
          const Candidate x = stack.back();
          stack.pop_back();
          const Pair p = classify(x.receiver, x.source);
          if (p == Pair::evaluate || (p == Pair::drop && options_.dynamic)) {
            out.push_back(x);
          } else if (p != Pair::drop) {
            const Opened o = open(x, p);
            for (std::uint32_t k = o.count; k-- > 0;) stack.push_back(o.pair[k]);
          }
        }
      }
    });
    std::size_t total = 0;
    for (const auto& x : part) total += x.size();
    std::vector<Candidate> out;
    out.reserve(total);
    for (auto& x : part) {
      out.insert(out.end(), x.begin(), x.end());
      std::vector<Candidate>().swap(x);
    }
    return out;
  }

  // Evaluates candidate pairs in parallel (after expand); appends the links that carry energy, in
  // candidate order. `hidden_parent`, when given, says per group (the candidates that replace one
  // refined link) whether that link's rays were all blocked: if every candidate's are too, the
  // rays between them say the link is hidden, and they are dropped rather than refined again
  // (a wholly hidden region, the floor under a block, say, would otherwise be refined to the
  // minimum area, each level's 16 blocked rays as inconclusive as the last's).
  void evaluate(std::span<const Candidate> pairs, std::vector<Link>& out,
                const std::vector<std::uint8_t>* hidden_parent = nullptr) {
    std::vector<Link> made(pairs.size());
    std::vector<std::uint32_t> rays(pairs.size());
    std::vector<std::uint8_t> ok(pairs.size()), culled(pairs.size());
    exec_.for_each(pairs.size(), [&](std::size_t i) {
      ok[i] = make_link_or_nothing(pairs[i].receiver, pairs[i].source, made[i], rays[i],
                                   culled[i]);
    });
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      counts_.shadow_rays += rays[i];
      counts_.shaft_culled += culled[i] == 1;
      counts_.shaft_blocked += culled[i] == 2;
    }
    if (hidden_parent) {
      // The children of a hidden link, all hidden too, are sampled again before they are dropped
      // (resample_hidden): had one of them seen light, the hidden ones would have been judged and
      // sampled again, so dropping them unseen when none did loses light on average.
      std::vector<std::uint8_t> again(pairs.size(), 0);
      for (std::size_t i = 0, j = 0; i < pairs.size(); i = j) {
        const std::uint32_t g = pairs[i].group;
        for (j = i + 1; j < pairs.size() && pairs[j].group == g;) ++j;
        if (g == no_group || !(*hidden_parent)[g]) continue;
        bool all_hidden = true;
        for (std::size_t k = i; k < j; ++k)
          all_hidden = all_hidden && (!ok[k] || !(made[k].visibility > 0.0f));
        if (all_hidden)
          for (std::size_t k = i; k < j; ++k) again[k] = ok[k];
      }
      // Links with a cluster end take their visibility from pairs across the clusters
      // (cluster_visibility), not from the two polygons: dropped as they were.
      // Dynamic, they are kept, settled (`settle`), rather than dropped.
      for (std::size_t i = 0; i < pairs.size(); ++i)
        if (again[i] && is_cluster_link(made[i])) {
          again[i] = 0;
          if (options_.dynamic) settle(made[i]); else ok[i] = 0;
        }
      resample_hidden(made, again, pairs.size());
      for (std::size_t i = 0; i < pairs.size(); ++i)
        if (again[i] && !(made[i].visibility > 0.0f)) {
          if (options_.dynamic) settle(made[i]); else ok[i] = 0;
        }
    }
    for (std::size_t i = 0; i < pairs.size(); ++i)
      if (ok[i]) out.push_back(made[i]);
  }

  // Links the roots; `progress(done)` is told the share of the candidates evaluated after each
  // slice of a large set (none for a small one) and returning false stops (returns false).
  template <class Progress>
  bool link_roots(Progress&& progress) {
    std::vector<Candidate> pairs;
    if (!clusters_.empty()) {
      pairs.push_back({cluster_id(0), cluster_id(0), no_group});  // the root cluster to itself
    } else {
      // Without clusters: every pair of root patches, O(k²).
      const auto n = static_cast<std::uint32_t>(forest_.roots().size());
      for (std::uint32_t r = 0; r < n; ++r)
        for (std::uint32_t s = 0; s < n; ++s)
          if (r != s) pairs.push_back({r, s, no_group});
    }
    links_.clear();
    const std::vector<Candidate> candidates = expand(std::move(pairs));
    // Every candidate may become a link: without clusters the root pairs can be far more than
    // the limit allows (92 M of them, 2.6 GB, for a box of 9 600 faces).
    const std::size_t wanted = held_bytes() + candidates.size() * sizeof(Link);
    if (options_.max_memory_bytes > 0 && wanted > options_.max_memory_bytes) {
      std::ostringstream m;
      m << "hierarchical solver: linking " << forest_.roots().size() << " root patches ("
        << candidates.size() << " candidate links) needs about " << double(wanted) / 1e6
        << " MB, more than the limit of " << double(options_.max_memory_bytes) / 1e6
        << " MB; allow more memory" << (clusters_.empty() ? " or turn clusters on" : "");
      HRAD_THROW(OutOfMemoryError(m.str(), wanted));
    }
    // Slices of at least 16 384 candidates (the Cornell box's few hundred are one) and at most
    // 64 of them; links_ comes out in the same order as from one slice.
    const std::size_t slice = std::max<std::size_t>(16384, (candidates.size() + 63) / 64);
    for (std::size_t begin = 0; begin < candidates.size(); begin += slice) {
      const std::size_t end = std::min(candidates.size(), begin + slice);
      evaluate(std::span<const Candidate>(candidates).subspan(begin, end - begin), links_);
      if (end < candidates.size() && !progress(double(end) / double(candidates.size())))
        return false;
    }
    return true;
  }

  // A link's factor: what it stores, but for a cluster receiver, which stores G: G·A_r(u)/A_r.
  double factor_of(const Link& l) const {
    if (!is_cluster_id(l.receiver) || l.sampled()) return l.form_factor;
    const glm::vec3 d = centre_of(l.source) - centre_of(l.receiver);
    const float len = glm::length(d);
    if (!(len > 0.0f)) return 0.0;
    return double(l.form_factor) * projected_area(l.receiver, d / len) / area_of(l.receiver);
  }

  // A cluster can always be opened; a patch while a quarter of it is no smaller than the minimum
  // area.
  bool splittable(std::uint32_t id) const {
    if (is_cluster_id(id)) return true;
    const PatchNode& n = forest_.node(id);
    return n.depth < PatchForest<Traits>::max_depth && double(n.area) / 4.0 >= context_.min_area;
  }

  LinkState state_of(const Link& l, double uncancelled) const {
    LinkState st;
    st.form_factor = factor_of(l);
    {
      // Scaled to four samples, as the estimators' and Link::variation are.
      double v2 = 0.0;
      for (double d : error_deviation(l)) v2 += d * d;
      st.variation = std::sqrt(v2 * double(kVariationSamples) / double(kSamples));
    }
    st.uncancelled = uncancelled;
    // A cluster link errs also by what is left of the point model's bias after the pieces
    // (piecewise_transfer), which no other link cancels: the model overestimates a near transfer,
    // as the cosines fall off over extended ends (two facing squares their side apart: 1/π
    // against 0.1998), by a share growing as the square of the ends' extent over their distance;
    // the pieces' extent is about half the ends' (three binary cuts halve a cluster's size).
    // Passed to the oracle as the share of the variation it may not take as cancelled.
    if (is_cluster_link(l) && st.variation > 0.0 && !l.sampled()) {
      const double d = glm::distance(glm::dvec3(centre_of(l.receiver)),
                                     glm::dvec3(centre_of(l.source)));
      const double extent = 0.5 * (radius_of(l.receiver) + radius_of(l.source)) / d;
      const double bias = st.form_factor * extent * extent;
      st.uncancelled = std::min(1.0, uncancelled + bias / st.variation);
    }
    st.visibility = l.visibility;
    st.receiver_area = area_of(l.receiver);
    st.source_area = area_of(l.source);
    const Color bs = b_of(l.source);
    st.source_radiosity = ColorTraits<Color>::max_channel(bs);
    if (!is_cluster_id(l.source) && l.source < spread_.size()) {
      st.source_radiosity_variation = spread_[l.source];
    } else {
      // A cluster, or a leaf made in this pass (0): its children's means.
      const Children kids = children_of(l.source);
      for (std::uint32_t k = 0; k < kids.count; ++k)
        st.source_radiosity_variation =
            std::max(st.source_radiosity_variation,
                     double(ColorTraits<Color>::max_channel(glm::abs(b_of(kids.id[k]) - bs))));
    }
    st.receiver_reflectance = reflectance_of(l.receiver);
    st.receiver_splittable = splittable(l.receiver);
    st.source_splittable = splittable(l.source);
    return st;
  }

  // What a receiver's links add up to, for LinkState::uncancelled: Σ c_l, where c_l is link l's
  // deviations at the receiver's sample points weighted by V·B_s (per channel; B_s = 1 for an
  // oracle that does not use radiosities, as if every source were equally bright); Σ |c_l|; and
  // how far the links' 16-bit deviations may have rounded the sum (Link::deviation).
  struct Group {
    std::array<Accum, kSamples> sum{};
    double norms = 0.0;
    double rounding = 0.0;
  };
  struct Weighted {
    std::array<Accum, kSamples> c{};
    double norm = 0.0;      // |c| = |w| · |d|
    double rounding = 0.0;
  };
  Weighted weighted_deviation(const Link& l) const {
    const Accum w = double(l.visibility) * (Oracle::uses_radiosity ? Accum(b_of(l.source))
                                                                    : Accum(1.0));
    const double w_norm = std::sqrt(double(glm::dot(w, w)));
    Weighted out;
    double d2 = 0.0;
    const std::array<double, kSamples> e = error_deviation(l);
    for (int k = 0; k < kSamples; ++k) {
      const double d = e[std::size_t(k)];
      out.c[k] = d * w;
      d2 += d * d;
    }
    out.norm = w_norm * std::sqrt(d2);
    // Half a step of 1/32767 of the scale per sample and channel: √(K·channels)/2 steps, bounded
    // by √K/2 · |w| (|w| is the channels' norm).
    out.rounding = std::sqrt(double(kSamples)) * 0.5 * w_norm *
                   double(std::abs(l.deviation_scale)) / 32767.0;
    return out;
  }
  static double norm(const std::array<Accum, kSamples>& c) {
    double s = 0.0;
    for (const Accum& x : c) s += glm::dot(x, x);
    return std::sqrt(s);
  }
  static void add(Group& g, const Weighted& w) {
    for (int k = 0; k < kSamples; ++k) g.sum[k] += w.c[k];
    g.norms += w.norm;
    g.rounding += w.rounding;
  }
  static void subtract(Group& g, const Weighted& w) {
    for (int k = 0; k < kSamples; ++k) g.sum[k] -= w.c[k];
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
    for (int k = 0; k < kSamples; ++k) dot += glm::dot(w.c[k], g.sum[k]);
    return std::clamp(dot / (own * total), 0.0, 1.0) * std::min(1.0, surviving / g.norms);
  }

  // Something per node: patches by index, clusters by cluster index.
  template <class T>
  struct PerNode {
    std::vector<T> patch, cluster;
    T& operator[](std::uint32_t id) {
      return is_cluster_id(id) ? cluster[cluster_of_id(id)] : patch[id];
    }
    const T& operator[](std::uint32_t id) const {
      return is_cluster_id(id) ? cluster[cluster_of_id(id)] : patch[id];
    }
    void resize(std::size_t patches, std::size_t clusters) {
      patch.resize(patches, T{});
      cluster.resize(clusters, T{});
    }
  };

  // Keeps a pass within options_.max_memory_bytes. What the pass would add is, for each refined
  // link, its children's links (four, or two for a cluster) and, where it splits a leaf patch,
  // four nodes with their per-node refinement sums (an upper bound: two links may split the same
  // leaf; the children's links counted as candidates, before expand opens cluster pairs). When
  // the whole pass does not fit, the refinements that mend the most error per byte (the
  // oracle's error(), on the scale of its threshold; an oracle without one, the most power
  // B_s·F·V·A_r per byte) are made while they fit and the others kept, and memory_limited_ says
  // so: the light's largest errors are mended first, and a cluster (opened for two links, no
  // nodes) before a patch. By power per byte, a bright link whose error was small came before a
  // dim one far off (a source's spread ΔB_s, a shadow's edge). Held to a quarter and a half of
  // the unlimited solve's memory (bench_tradeoff --run SCENE hierarchical-memory ε MB; 2 × 2
  // blocks, smooth display), by power → by error: Cornell box ε 1e-5 4.54 → 3.93 %, 3.14 →
  // 2.73 %; ε 3e-6 3.47 → 3.24 %, 2.07 → 1.65 %; furnished room ε 1e-5 diverged (status
  // iteration_limit) → 4.53 %, 3.97 → 3.00 %; ε 3e-6 4.90 → 3.32 %, 3.09 → 2.65 %.
  template <class Sums>
  void limit_pass(std::span<Refine> decision, std::span<const Link> pending, std::size_t kept,
                  const Sums& sums) {
    const std::size_t per_node =
        forest_.memory_bytes() / std::max<std::size_t>(1, forest_.nodes().size());
    const std::size_t refining = sizeof(Group) + sizeof(std::uint32_t) + sizeof(std::uint8_t);
    auto cost = [&](std::size_t i) {
      const Link& l = pending[i];
      const std::uint32_t split = decision[i] == Refine::receiver ? l.receiver : l.source;
      if (is_cluster_id(split)) return 2 * (sizeof(Link) + sizeof(Candidate));
      return 4 * (sizeof(Link) + sizeof(Candidate)) +
             (forest_.node(split).is_leaf() ? 4 * (per_node + refining) : 0);
    };
    // What is held: links_ is empty while a round runs (its links are `pending` and the kept).
    const std::size_t base = held_bytes() + forest_.nodes().size() * refining +
                             (kept + pending.size()) * sizeof(Link);
    std::size_t total = 0;
    std::vector<std::uint32_t> refined;
    std::vector<std::size_t> bytes(decision.size(), 0);
    for (std::size_t i = 0; i < decision.size(); ++i)
      if (decision[i] != Refine::keep) {
        bytes[i] = cost(i);
        total += bytes[i];
        refined.push_back(std::uint32_t(i));
      }
    // The first round refines by the emitters' light alone (B = E): it may take half, so that
    // the rounds after it, which refine for the light the surfaces send on, still find room
    // (without it the Cornell box held to a quarter of its memory at eps 1e-6 left the blocks'
    // sides 50 % too dark).
    const std::size_t limit = rounds_done_ == 0 ? options_.max_memory_bytes / 2
                                                 : options_.max_memory_bytes;
    if (base + total <= limit) return;
    memory_limited_ = true;
    std::vector<double> priority(decision.size(), 0.0);
    exec_.for_each(refined.size(), [&](std::size_t x) {
      const std::uint32_t i = refined[x];
      const Link& l = pending[i];
      if constexpr (requires { oracle_.error(LinkState{}, context_); })
        priority[i] = oracle_.error(state_of(l, uncancelled(l, sums[l.receiver])), context_) /
                      double(bytes[i]);
      else
        priority[i] = double(ColorTraits<Color>::max_channel(b_of(l.source))) * factor_of(l) *
                      double(l.visibility) * area_of(l.receiver) / double(bytes[i]);
    });
    // Ties (a scene lit by E alone gives many equal priorities) go by link order, so the choice
    // does not depend on the sort.
    std::sort(refined.begin(), refined.end(), [&](std::uint32_t a, std::uint32_t b) {
      return priority[a] != priority[b] ? priority[a] > priority[b] : a < b;
    });
    std::size_t budget = limit > base ? limit - base : 0;
    for (const std::uint32_t i : refined) {
      if (bytes[i] <= budget)
        budget -= bytes[i];
      else
        decision[i] = Refine::keep;
    }
  }

  // Per patch node, how far B strays from the node's mean over the leaves below it (the largest
  // channel of max |B_leaf − B|; 0 for a leaf), for LinkState::source_radiosity_variation: a
  // link carries its source's mean, and the part of the source its receiver sees best may be any
  // part, so the mean errs by as much as any leaf below differs from it. The children's means
  // hide a strip narrower than a child (the dark foot of a wall along the floor, the bright spot
  // under a lamp); with the leaves, the pictures' mean bias at the default ε fell from −0.39 % to
  // −0.28 % (Cornell box) and from −1.09 % to −0.88 % (furnished room; docs/decisions.md, "The
  // source's spread"). One pass over the nodes before each round's refinement (children come
  // after their parents in the forest), released after it.
  void compute_spread() {
    const auto nodes = forest_.nodes();
    std::vector<Accum> lo(nodes.size()), hi(nodes.size());
    spread_.assign(nodes.size(), 0.0f);
    for (std::size_t i = nodes.size(); i-- > 0;) {
      const PatchNode& n = nodes[i];
      const Accum b(b_of(std::uint32_t(i)));
      if (n.is_leaf()) {
        lo[i] = hi[i] = b;
        continue;
      }
      lo[i] = lo[n.first_child];
      hi[i] = hi[n.first_child];
      for (std::uint32_t k = 1; k < 4; ++k) {
        lo[i] = glm::min(lo[i], lo[n.first_child + k]);
        hi[i] = glm::max(hi[i], hi[n.first_child + k]);
      }
      const Accum d = glm::max(hi[i] - b, b - lo[i]);
      for (int c = 0; c < Accum::length(); ++c) spread_[i] = std::max(spread_[i], float(d[c]));
    }
  }

  // One refinement round over all links, in passes: decide (in parallel), make the children the
  // decisions need (serially, in link order), link the children (in parallel). A link is judged
  // with the links its receiver has at the time, and later passes can give the receiver more (the
  // children of a source split), so the round sweeps again over the links of those receivers until
  // a sweep refines none: the result is a fixed point, and refining again without new radiosities
  // changes nothing. Returns whether any link was refined. `cancel(-1)` is called after each
  // pass, and `cancel(share)` within a large pass (true: stop, keeping every link as it is
  // then; within the decisions, the links not yet judged; within the children's links, at the
  // pass's end). No pass is made that its estimate puts past options_.max_memory_bytes
  // (limit_pass).
  template <class Cancel>
  bool refine_all(Cancel&& cancel) {
    if (Oracle::uses_radiosity) compute_spread();
    bool stopped = false;  // cancel said so within a pass
    // The links as the last round left them: sorted by receiver, offsets_ indexing them.
    bool sorted = !links_.empty() && offsets_.size() == forest_.nodes().size() + 1 &&
                  cluster_offsets_.size() == clusters_.clusters().size() + 1 &&
                  cluster_offsets_.back() == links_.size();
    std::vector<Link> pending = std::move(links_), done;
    links_.clear();
    refining_links_ = pending.size();
    bool changed = false;
    std::vector<Candidate> pairs;
    std::vector<std::uint8_t> hidden_parent;  // per refined link: see evaluate
    // Per node: what its links add up to (those kept so far in this round, and while
    // a pass decides, its pending ones), how many it has kept, and whether it got new links after
    // some were kept.
    PerNode<Group> kept;
    PerNode<std::uint32_t> kept_count;
    PerNode<std::uint8_t> revisit;
    const std::size_t nc = clusters_.clusters().size();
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
        for (std::size_t i = 0; i < revisit.patch.size(); ++i)
          if (revisit.patch[i]) {
            kept.patch[i] = Group{};
            kept_count.patch[i] = 0;
            revisit.patch[i] = 0;
          }
        for (std::size_t i = 0; i < revisit.cluster.size(); ++i)
          if (revisit.cluster[i]) {
            kept.cluster[i] = Group{};
            kept_count.cluster[i] = 0;
            revisit.cluster[i] = 0;
          }
      }
      // Each pending link is judged with all the links its receiver has now: the kept ones and
      // the pending ones.
      kept.resize(forest_.nodes().size(), nc);
      kept_count.resize(forest_.nodes().size(), nc);
      revisit.resize(forest_.nodes().size(), nc);
      // (Added to `kept` now, and taken out again below for the links that do not stay.) A
      // round's first pass holds the last round's links, still sorted by receiver with their
      // offsets: each receiver's sum is then made on its own, in parallel, in the same order.
      if (sorted) {
        exec_.for_each(offsets_.size() - 1, [&](std::size_t r) {
          for (std::uint32_t k = offsets_[r]; k < offsets_[r + 1]; ++k)
            add(kept.patch[r], weighted_deviation(pending[k]));
        });
        exec_.for_each(nc, [&](std::size_t c) {
          for (std::uint32_t k = cluster_offsets_[c]; k < cluster_offsets_[c + 1]; ++k)
            add(kept.cluster[c], weighted_deviation(pending[k]));
        });
        sorted = false;
      } else {
        for (const Link& l : pending) add(kept[l.receiver], weighted_deviation(l));
      }
      // The oracle's decisions, in slices of a large pass (at 10⁶ faces a pass over 5.9·10⁷
      // links takes seconds), with the pass's share done (decisions its first half, the
      // children's links its second) reported after each; a cancel there keeps the links not
      // yet judged as they are, and the pass ends as any other.
      std::vector<Refine> decision(pending.size(), Refine::keep);
      const std::size_t slice = std::max<std::size_t>(65536, (pending.size() + 63) / 64);
      std::size_t judged = 0;  // the links decided; those after it stay, hidden ones too
      for (std::size_t begin = 0; begin < pending.size() && !stopped; begin += slice) {
        const std::size_t end = std::min(pending.size(), begin + slice);
        judged = end;
        exec_.for_each(end - begin, [&](std::size_t offset) {
          const Link& l = pending[begin + offset];
          const bool judged_now =
              !settled(l) && (!restrict_refinement_ || moved_receivers_[l.receiver]);
          decision[begin + offset] =
              judged_now ? oracle_(state_of(l, uncancelled(l, kept[l.receiver])), context_)
                         : Refine::keep;
        });
        if (end < pending.size()) stopped = cancel(0.5 * double(end) / double(pending.size()));
      }
      if (options_.max_memory_bytes > 0) limit_pass(decision, pending, done.size(), kept);
      if (options_.hidden_link_samples > 0) {
        // A hidden link the oracle keeps would be dropped: sampled again first.
        std::vector<std::uint8_t> again(judged, 0);
        for (std::size_t i = 0; i < judged; ++i)
          again[i] = decision[i] == Refine::keep && !(pending[i].visibility > 0.0f) &&
                     !settled(pending[i]) &&
                     !is_cluster_link(pending[i]);
        resample_hidden(pending, again, judged);
      }
      pairs.clear();
      hidden_parent.clear();
      // The kept links close up at the front of `pending` (a round's first pass holds every
      // link: moving them to `done` one by one would hold them twice).
      std::size_t stay = 0;
      for (std::size_t i = 0; i < pending.size(); ++i) {
        const Link l = pending[i];
        if (decision[i] == Refine::keep &&
            (l.visibility > 0.0f || i >= judged || options_.dynamic)) {
          pending[stay] = l;
          if (i < judged && !(l.visibility > 0.0f)) settle(pending[stay]);  // dynamic only
          ++stay;
          ++kept_count[l.receiver];
          continue;
        }
        subtract(kept[l.receiver], weighted_deviation(l));
        if (decision[i] == Refine::keep) continue;  // a wholly hidden link carries nothing
        changed = true;
        revisit[l.receiver] = 1;  // its receiver's group loses this link: judge the rest again
        const auto group = static_cast<std::uint32_t>(hidden_parent.size());
        hidden_parent.push_back(!(l.visibility > 0.0f));
        std::uint32_t split = decision[i] == Refine::receiver ? l.receiver : l.source;
        // A cluster link errs by the extent of its ends next to their distance: when the oracle
        // names a patch end and the other end is a larger cluster, the cluster is opened instead
        // (Barnes and Hut's rule: a cluster lit by a small lamp; splitting the lamp would leave
        // the cluster's error in every child link). A cluster the oracle names is opened as
        // named: its radiosity may vary (a lamp in its ceiling), which only opening it mends.
        if (is_cluster_link(l) && !is_cluster_id(split)) {
          const std::uint32_t other = split == l.receiver ? l.source : l.receiver;
          if (is_cluster_id(other) && radius_of(other) > radius_of(split)) split = other;
          decision[i] = split == l.receiver ? Refine::receiver : Refine::source;
        }
        if (!is_cluster_id(split) && forest_.node(split).is_leaf()) forest_.subdivide(split);
        const Children kids = children_of(split);
        if (restrict_refinement_) {
          moved_receivers_.resize(forest_.nodes().size(), nc);
          if (decision[i] == Refine::receiver)
            for (std::uint32_t k = 0; k < kids.count; ++k) moved_receivers_[kids.id[k]] = 1;
        }
        for (std::uint32_t k = 0; k < kids.count; ++k) {
          if (decision[i] == Refine::receiver)
            pairs.push_back({kids.id[k], l.source, group});
          else
            pairs.push_back({l.receiver, kids.id[k], group});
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
      // The children's links, in slices of a large pass (whole groups each: evaluate judges a
      // refined link's children together), the pass's share reported after each. The pass
      // completes whatever the answer (its parents are gone); a stop takes effect at its end.
      const std::vector<Candidate> children = expand(std::move(pairs));
      const std::size_t step = std::max<std::size_t>(16384, (children.size() + 63) / 64);
      for (std::size_t begin = 0; begin < children.size();) {
        std::size_t end = std::min(children.size(), begin + step);
        while (end < children.size() && children[end].group == children[end - 1].group) ++end;
        evaluate(std::span<const Candidate>(children).subspan(begin, end - begin), pending,
                 &hidden_parent);
        if (end < children.size() && !stopped)
          stopped = cancel(0.5 + 0.5 * double(end) / double(children.size()));
        begin = end;
      }
      pairs.clear();
      kept_count.resize(forest_.nodes().size(), nc);
      revisit.resize(forest_.nodes().size(), nc);
      for (const Link& l : pending)
        if (kept_count[l.receiver] > 0) revisit[l.receiver] = 1;
      refining_links_ = done.size() + pending.size();  // what progress reports meanwhile
      if (stopped || cancel(-1.0)) {
        // The new links join the kept ones unjudged; no receiver is judged again.
        done.insert(done.end(), pending.begin(), pending.end());
        pending = std::vector<Link>();
        break;
      }
    }
    links_ = std::move(done);
    // Gathering walks links grouped by receiver, in memory order, each receiver's by source (a
    // node pair has one link at most), so sums are made in the same order for any thread count.
    // In place: std::stable_sort would take a buffer as large as the links.
    std::sort(links_.begin(), links_.end(), [](const Link& a, const Link& b) {
      return a.receiver != b.receiver ? a.receiver < b.receiver : a.source < b.source;
    });
    links_.shrink_to_fit();
    // Patch receivers first (cluster ids have the top bit set), then cluster receivers.
    offsets_.assign(forest_.nodes().size() + 1, 0);
    cluster_offsets_.assign(nc + 1, 0);
    std::uint32_t patch_links = 0;
    for (const Link& l : links_) {
      if (is_cluster_id(l.receiver)) {
        ++cluster_offsets_[cluster_of_id(l.receiver) + 1];
      } else {
        ++offsets_[l.receiver + 1];
        ++patch_links;
      }
    }
    for (std::size_t i = 1; i < offsets_.size(); ++i) offsets_[i] += offsets_[i - 1];
    cluster_offsets_[0] = patch_links;
    for (std::size_t i = 1; i < cluster_offsets_.size(); ++i)
      cluster_offsets_[i] += cluster_offsets_[i - 1];
    return changed;
  }

  // For each link of a cluster receiver: its members' exact projected area towards the link's
  // direction, Σ A_m·max(0, n_m·u), over the projected_area that made its G (summed five levels
  // down and estimated beneath, which for a large cluster of mixed orientations can be a third
  // off). The push scales by it, so that what the members take adds up to the transfer the link
  // was made with, F·V·A_r·B_s: light is neither made nor lost by the estimate.
  void normalise_cluster_links() {
    const std::uint32_t first = cluster_offsets_.empty() ? 0 : cluster_offsets_[0];
    cluster_scale_.assign(links_.size() - first, 1.0f);
    if (options_.cluster_transfer == ClusterTransfer::isotropic) return;
    exec_.for_each(cluster_scale_.size(), [&](std::size_t k) {
      const Link& l = links_[first + k];
      if (l.sampled()) return;  // stored as F, taken alike by every member
      const ClusterNode& c = cluster_of(l.receiver);
      const glm::vec3 d = centre_of(l.source) - c.centre;
      const float len = glm::length(d);
      if (!(len > 0.0f)) return;
      const glm::vec3 u = d / len;
      const double exact = projected_sum<false>(l.receiver, u, kAllLevels).area;
      cluster_scale_[k] = exact > 0.0 ? float(projected_area(l.receiver, u) / exact) : 0.0f;
    });
  }

  // One Jacobi iteration: gather over every link from the current B, then push-pull. Returns the
  // largest change of a leaf's B relative to the brightest emitter.
  double iterate() {
    const std::size_t n = forest_.nodes().size();
    auto g = forest_.gathered();
    if (options_.linear_irradiance) gathered_slope_.resize(n);
    if (options_.quadratic_irradiance) gathered_curvature_.resize(n);
    exec_.for_each(n, [&](std::size_t i) {
      Accum sum{};
      std::array<Accum, kSamples> dev{};
      bool any_slope = false;
      for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
        const Link& l = links_[k];
        const Accum b = source_radiosity(l);
        sum += double(l.transport()) * b;
        // The point model's deviations of a cluster source move both ends (make_cluster_link):
        // a bound on the variation, not the factor's gradient over the receiver.
        if (!gathers_gradient(l)) continue;
        const Accum w = double(l.visibility) * b;
        for (int q = 0; q < kSamples; ++q) dev[std::size_t(q)] += l.deviation_at(q) * w;
        any_slope = true;
      }
      g[i] = Color(sum);
      if (options_.quadratic_irradiance) {
        gathered_slope_[i] = Slope{};
        gathered_curvature_[i] = Curvature{};
        if (any_slope) quadratic_of(std::uint32_t(i), dev, gathered_slope_[i],
                                    gathered_curvature_[i]);
      } else if (options_.linear_irradiance) {
        gathered_slope_[i] = any_slope ? slope_of(std::uint32_t(i), dev) : Slope{};
      }
    });
    // A cluster's links, each as the irradiance B_s·V·G that a member facing the source squarely
    // gathers, and the direction u it comes from (from the same B as the patches' gather).
    const std::uint32_t first_cluster_link = cluster_offsets_.empty() ? 0 : cluster_offsets_[0];
    const std::size_t cluster_links = links_.size() - first_cluster_link;
    std::vector<Color> arriving(cluster_links);
    std::vector<glm::vec3> from(cluster_links);
    exec_.for_each(cluster_links, [&](std::size_t k) {
      const Link& l = links_[first_cluster_link + k];
      arriving[k] = Color(double(l.transport()) * double(cluster_scale_[k]) *
                          source_radiosity(l));
      const glm::vec3 d = centre_of(l.source) - centre_of(l.receiver);
      const float len = glm::length(d);
      from[k] = len > 0.0f ? d / len : glm::vec3(0.0f);
    });
    const std::size_t roots = forest_.roots().size();
    std::vector<double> change(roots, 0.0);
    exec_.for_each(roots, [&](std::size_t r) {
      // What the clusters above root r bring it: each of their links' irradiance by the root's
      // cosine to the link's direction (isotropic clusters: a quarter, whatever the orientation).
      Accum down{};
      const glm::vec3 normal = forest_.roots()[r].normal;
      for (std::uint32_t c = clusters_.empty() ? PatchNode::none : clusters_.parent_of_root(
                                                                       std::uint32_t(r));
           c != PatchNode::none; c = clusters_.cluster(c).parent)
        for (std::uint32_t k = cluster_offsets_[c]; k < cluster_offsets_[c + 1]; ++k) {
          const std::size_t j = k - first_cluster_link;
          const double w = links_[k].sampled() ? 1.0
                           : options_.cluster_transfer == ClusterTransfer::isotropic
                               ? 0.25
                               : double(std::max(0.0f, glm::dot(normal, from[j])));
          down += w * Accum(arriving[j]);
        }
      push_pull(static_cast<std::uint32_t>(r), Accum(Color(down)), AccumSlope{},
                AccumCurvature{}, change[r]);
    });
    pull_clusters();
    const double biggest = *std::max_element(change.begin(), change.end());
    return brightest_ > 0.0 ? biggest / brightest_ : biggest;
  }

  // The sample points a link of node i's holds departures at (the estimator's: its corners',
  // then with eight samples its edges'; detail::sample_point).
  static std::uint32_t samples_of(const PatchNode& n) {
    return kSamples == kVariationSamples ? n.count : 2u * n.count;
  }

  // The offsets of node i's sample points (the estimator's, 0.75·(corner_k − centre), then
  // towards the edges' midpoints) from its centre, in its root's tangent frame: where a link's
  // deviations are.
  std::array<glm::dvec2, kSamples> sample_offsets(std::uint32_t i) const {
    const PatchNode& n = forest_.node(i);
    const auto t = tangent_frame(glm::dvec3(forest_.roots()[n.root].normal));
    std::array<glm::dvec2, kSamples> out{};
    for (std::uint32_t k = 0; k < samples_of(n); ++k) {
      const glm::dvec3 o = 0.75 * (detail::sample_target(n, k) - glm::dvec3(n.centre));
      out[k] = {glm::dot(o, t[0]), glm::dot(o, t[1])};
    }
    return out;
  }

  // The least-squares plane [1 x y] through values d_k at node i's sample points
  // (sample_offsets): its gradient, the constant term left out. Three points (a triangle) fit
  // it exactly. V is a double (one link's deviations) or an Accum (a receiver's, weighted by
  // V·B_s, per channel).
  template <class V>
  std::array<V, 2> plane_gradient(std::uint32_t i,
                                  const std::array<V, kSamples>& d) const {
    const std::array<glm::dvec2, kSamples> o = sample_offsets(i);
    // Normal equations of [1 x y].
    double m[3][3] = {};
    V r[3] = {};
    for (std::uint32_t k = 0; k < samples_of(forest_.node(i)); ++k) {
      const double row[3] = {1.0, o[k].x, o[k].y};
      for (int a = 0; a < 3; ++a) {
        for (int c = 0; c < 3; ++c) m[a][c] += row[a] * row[c];
        r[a] += row[a] * d[k];
      }
    }
    const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    const double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    const double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    const double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    if (!(std::abs(det) > 1e-12 * m[0][0] * m[1][1] * m[2][2])) return {};
    // Rows 1 and 2 of det · m⁻¹, the adjugate: the cofactors of m's columns 1 and 2.
    const double inv[2][3] = {
        {c01, m[0][0] * m[2][2] - m[0][2] * m[2][0], m[0][2] * m[1][0] - m[0][0] * m[1][2]},
        {c02, m[0][1] * m[2][0] - m[0][0] * m[2][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]}};
    std::array<V, 2> g{};
    for (int a = 0; a < 2; ++a)
      g[std::size_t(a)] = (inv[a][0] * r[0] + inv[a][1] * r[1] + inv[a][2] * r[2]) / det;
    return g;
  }

  // The gradient of a receiver's gathered irradiance, from its links' deviations weighted by
  // V·B_s and added up at each sample point (`dev`): plane_gradient, in the root's tangent frame
  // (the mean stays the links' F·V·B_s, whose factors from the centre sum to 1 in a closed
  // scene).
  Slope slope_of(std::uint32_t i, const std::array<Accum, kSamples>& dev) const {
    const std::array<Accum, 2> g = plane_gradient(i, dev);
    return Slope{Color(g[0]), Color(g[1])};
  }

  // The quadratic field of a receiver's gathered irradiance (quadratic_irradiance) as a linear
  // operator on the deviations at node i's sample points: rows g_u, g_v (the gradient) and
  // h_uu, h_uv, h_vv (the Hessian), in the root's tangent frame. With L the samples' offsets
  // [u v] and Q their quadratic terms [u²/2, uv/√2, v²/2] (so that the unknowns {h_uu, √2·h_uv,
  // h_vv} have the Hessian's Frobenius norm as their length, and the rule does not depend on
  // the frame): z is the least-squares, least-norm solution of P·Q·z = P·d, P = I − L(LᵀL)⁻¹Lᵀ
  // the projector off the planes through 0, that is z = (QᵀPQ)⁺·QᵀP·d, and the gradient L's
  // least squares of d − Q·z: together the least squares of [L Q] over the samples, the
  // centre's value exact. A linear field gives P·d = 0, so z = 0 and the plane's gradient. Eight
  // samples (Traits::link_samples) fix all five on a quad or a triangle, with three and one to
  // spare; four fix the Hessian's part along a parallelogram's two diagonals only (its least-norm
  // completion), three (a triangle) one combination.
  struct QuadraticOperator {
    std::array<std::array<double, kSamples>, 5> row{};
    bool ok = false;
  };
  QuadraticOperator quadratic_operator(std::uint32_t i) const {
    QuadraticOperator out;
    const std::array<glm::dvec2, kSamples> o = sample_offsets(i);
    const std::uint32_t n = samples_of(forest_.node(i));
    double a = 0.0, b = 0.0, c = 0.0;  // LᵀL
    for (std::uint32_t k = 0; k < n; ++k) {
      a += o[k].x * o[k].x;
      b += o[k].x * o[k].y;
      c += o[k].y * o[k].y;
    }
    const double det = a * c - b * b;
    if (!(det > 1e-12 * a * c)) return out;
    const double li[2][2] = {{c / det, -b / det}, {-b / det, a / det}};
    std::array<std::array<double, kSamples>, kSamples> p{};
    for (std::uint32_t r = 0; r < n; ++r)
      for (std::uint32_t s = 0; s < n; ++s) {
        const double lr[2] = {o[r].x, o[r].y}, ls[2] = {o[s].x, o[s].y};
        double q = 0.0;
        for (int x = 0; x < 2; ++x)
          for (int y = 0; y < 2; ++y) q += lr[x] * li[x][y] * ls[y];
        p[r][s] = (r == s ? 1.0 : 0.0) - q;
      }
    std::array<std::array<double, 3>, kSamples> q{};
    for (std::uint32_t k = 0; k < n; ++k)
      q[k] = {0.5 * o[k].x * o[k].x, o[k].x * o[k].y / std::numbers::sqrt2,
              0.5 * o[k].y * o[k].y};
    // B = QᵀP (3 × n), A = B·Q (3 × 3, symmetric).
    std::array<std::array<double, kSamples>, 3> bq{};
    for (int x = 0; x < 3; ++x)
      for (std::uint32_t s = 0; s < n; ++s)
        for (std::uint32_t r = 0; r < n; ++r) bq[x][s] += q[r][std::size_t(x)] * p[r][s];
    Matrix3 am{};
    for (int x = 0; x < 3; ++x)
      for (int y = 0; y < 3; ++y)
        for (std::uint32_t k = 0; k < n; ++k) am[x][y] += bq[x][k] * q[k][std::size_t(y)];
    const Matrix3 ai = pseudo_inverse(am);
    std::array<std::array<double, kSamples>, 3> z{};  // A⁺B
    for (int x = 0; x < 3; ++x)
      for (std::uint32_t k = 0; k < n; ++k)
        for (int y = 0; y < 3; ++y) z[x][k] += ai[x][y] * bq[y][k];
    // The gradient: (LᵀL)⁻¹Lᵀ(I − Q·Z).
    for (std::uint32_t k = 0; k < n; ++k) {
      double lt[2] = {0.0, 0.0};  // column k of Lᵀ(I − QZ)
      for (std::uint32_t r = 0; r < n; ++r) {
        double m = (r == k ? 1.0 : 0.0);
        for (int x = 0; x < 3; ++x) m -= q[r][std::size_t(x)] * z[x][k];
        lt[0] += o[r].x * m;
        lt[1] += o[r].y * m;
      }
      out.row[0][k] = li[0][0] * lt[0] + li[0][1] * lt[1];
      out.row[1][k] = li[1][0] * lt[0] + li[1][1] * lt[1];
      out.row[2][k] = z[0][k];
      out.row[3][k] = z[1][k] / std::numbers::sqrt2;
      out.row[4][k] = z[2][k];
    }
    out.ok = true;
    return out;
  }

  // The pseudo-inverse of a symmetric positive semi-definite 3 × 3 matrix, by Jacobi's
  // eigenvalue iteration; eigenvalues under 1e-10 of the largest count as 0.
  using Matrix3 = std::array<std::array<double, 3>, 3>;
  static Matrix3 pseudo_inverse(Matrix3 a) {
    Matrix3 v{};
    for (int x = 0; x < 3; ++x) v[x][x] = 1.0;
    for (int sweep = 0; sweep < 30; ++sweep) {
      const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
      const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
      if (!(off > 1e-30 * diag)) break;
      for (int p = 0; p < 2; ++p)
        for (int r = p + 1; r < 3; ++r) {
          if (a[p][r] == 0.0) continue;
          const double theta = (a[r][r] - a[p][p]) / (2.0 * a[p][r]);
          const double t = (theta >= 0.0 ? 1.0 : -1.0) /
                           (std::abs(theta) + std::sqrt(theta * theta + 1.0));
          const double cs = 1.0 / std::sqrt(t * t + 1.0), sn = t * cs;
          for (int k = 0; k < 3; ++k) {  // A ← A·J
            const double akp = a[k][p], akr = a[k][r];
            a[k][p] = cs * akp - sn * akr;
            a[k][r] = sn * akp + cs * akr;
          }
          for (int k = 0; k < 3; ++k) {  // A ← Jᵀ·A
            const double apk = a[p][k], ark = a[r][k];
            a[p][k] = cs * apk - sn * ark;
            a[r][k] = sn * apk + cs * ark;
          }
          for (int k = 0; k < 3; ++k) {  // V ← V·J
            const double vkp = v[k][p], vkr = v[k][r];
            v[k][p] = cs * vkp - sn * vkr;
            v[k][r] = sn * vkp + cs * vkr;
          }
        }
    }
    const double top = std::max({a[0][0], a[1][1], a[2][2]});
    Matrix3 out{};
    if (!(top > 0.0)) return out;
    for (int e = 0; e < 3; ++e) {
      if (!(a[e][e] > 1e-10 * top)) continue;
      for (int x = 0; x < 3; ++x)
        for (int y = 0; y < 3; ++y) out[x][y] += v[x][e] * v[y][e] / a[e][e];
    }
    return out;
  }

  // The gradient and Hessian of a receiver's gathered irradiance (quadratic_irradiance), from
  // its links' deviations weighted by V·B_s at each sample point (`dev`): quadratic_operator.
  // The mean stays the links' F·V·B_s (push_pull keeps it).
  void quadratic_of(std::uint32_t i, const std::array<Accum, kSamples>& dev, Slope& slope,
                    Curvature& curvature) const {
    if constexpr (kSamples != kVariationSamples) {
      // Eight samples determine all five: the plain least squares, by the normal equations of
      // [L Q] in offsets scaled to unit size (a fifth of quadratic_operator's work, which runs
      // every iteration for every node).
      if (quadratic_by_normal_equations(i, dev, slope, curvature)) return;
    }
    const QuadraticOperator op = quadratic_operator(i);
    if (!op.ok) return;
    std::array<Accum, 5> c{};
    for (int x = 0; x < 5; ++x)
      for (int k = 0; k < kSamples; ++k)
        c[std::size_t(x)] += op.row[std::size_t(x)][std::size_t(k)] * dev[std::size_t(k)];
    slope = {Color(c[0]), Color(c[1])};
    curvature = {Color(c[2]), Color(c[3]), Color(c[4])};
  }

  // quadratic_of's least squares where [L Q] has full rank; false where it has not (the
  // Cholesky factor's pivot falls under 1e-9 of the diagonal).
  bool quadratic_by_normal_equations(std::uint32_t i, const std::array<Accum, kSamples>& dev,
                                     Slope& slope, Curvature& curvature) const {
    const std::array<glm::dvec2, kSamples> o = sample_offsets(i);
    const std::uint32_t n = samples_of(forest_.node(i));
    double size2 = 0.0;
    for (std::uint32_t k = 0; k < n; ++k) size2 += glm::dot(o[k], o[k]);
    size2 /= double(n);
    if (!(size2 > 0.0)) return false;
    const double inv = 1.0 / std::sqrt(size2);
    double a[5][5] = {};
    std::array<Accum, 5> r{};
    for (std::uint32_t k = 0; k < n; ++k) {
      const double u = o[k].x * inv, v = o[k].y * inv;
      const double row[5] = {u, v, 0.5 * u * u, u * v, 0.5 * v * v};
      for (int x = 0; x < 5; ++x) {
        for (int y = 0; y <= x; ++y) a[x][y] += row[x] * row[y];
        r[std::size_t(x)] += row[x] * dev[k];
      }
    }
    // Cholesky, A = C·Cᵀ, in the lower triangle.
    for (int x = 0; x < 5; ++x) {
      const double diag = a[x][x];
      for (int y = 0; y < x; ++y) a[x][x] -= a[x][y] * a[x][y];
      if (!(a[x][x] > 1e-9 * diag)) return false;
      a[x][x] = std::sqrt(a[x][x]);
      for (int z = x + 1; z < 5; ++z) {
        for (int y = 0; y < x; ++y) a[z][x] -= a[z][y] * a[x][y];
        a[z][x] /= a[x][x];
      }
    }
    for (int x = 0; x < 5; ++x) {  // C·w = r
      for (int y = 0; y < x; ++y) r[std::size_t(x)] -= a[x][y] * r[std::size_t(y)];
      r[std::size_t(x)] /= a[x][x];
    }
    for (int x = 4; x >= 0; --x) {  // Cᵀ·c = w
      for (int y = x + 1; y < 5; ++y) r[std::size_t(x)] -= a[y][x] * r[std::size_t(y)];
      r[std::size_t(x)] /= a[x][x];
    }
    const double inv2 = inv * inv;
    slope = {Color(r[0] * inv), Color(r[1] * inv)};
    curvature = {Color(r[2] * inv2), Color(r[3] * inv2), Color(r[4] * inv2)};
    return true;
  }

  // Whether the receiver's gather takes link l's deviations as a gradient (iterate): with linear
  // irradiance, for a patch receiver, but for the point model of a cluster source, whose
  // deviations bound the variation rather than give the factor's gradient.
  bool gathers_gradient(const Link& l) const {
    return options_.linear_irradiance && !is_cluster_id(l.receiver) &&
           !(is_cluster_id(l.source) && !l.sampled());
  }

  // Link l's error at the receiver's sample points (HierarchicalOptions::basis_error): what its
  // receiver's basis leaves of its deviations. A linear field carries their plane's gradient, so
  // the error is the deviations less it: its constant term (the kernel's curvature, which the
  // centre's factor misses on average) and the rest (a twist). One value carries nothing of them.
  std::array<double, kSamples> error_deviation(const Link& l) const {
    std::array<double, kSamples> d{};
    for (int k = 0; k < kSamples; ++k) d[std::size_t(k)] = l.deviation_at(k);
    if (!options_.basis_error || !gathers_gradient(l)) return d;
    const std::array<glm::dvec2, kSamples> o = sample_offsets(l.receiver);
    const std::uint32_t n = samples_of(forest_.node(l.receiver));
    if (options_.quadratic_irradiance) {
      // What the quadratic leaves: eight samples, three numbers on a quad, one on a triangle.
      const QuadraticOperator op = quadratic_operator(l.receiver);
      if (!op.ok) return d;
      double c[5] = {};
      for (int x = 0; x < 5; ++x)
        for (std::uint32_t k = 0; k < n; ++k) c[x] += op.row[std::size_t(x)][k] * d[k];
      std::array<double, kSamples> rest = d;
      for (std::uint32_t k = 0; k < n; ++k)
        rest[k] -= c[0] * o[k].x + c[1] * o[k].y + 0.5 * c[2] * o[k].x * o[k].x +
                   c[3] * o[k].x * o[k].y + 0.5 * c[4] * o[k].y * o[k].y;
      return rest;
    }
    const std::array<double, 2> g = plane_gradient(l.receiver, d);
    for (std::uint32_t k = 0; k < n; ++k)
      d[k] -= g[0] * o[k].x + g[1] * o[k].y;
    return d;
  }

  // Pushes the irradiance gathered by the ancestors to the leaves below node i (`down` at i's
  // centre, with gradient `down_slope`; 0 without linear irradiance), sets B there to E + ρ·H
  // (and the slope to ρ times H's), and pulls area-weighted means back up; returns node i's new B.
  // Only the nodes of one root are touched, so roots run in parallel.
  using AccumSlope = std::array<Accum, 2>;
  using AccumCurvature = std::array<Accum, 3>;
  // With quadratic irradiance `known_moments` is node i's second moments when its parent has
  // them already (nullptr: computed here).
  Color push_pull(std::uint32_t i, const Accum& down, const AccumSlope& down_slope,
                  const AccumCurvature& down_curvature, double& change,
                  const std::array<double, 3>* known_moments = nullptr) {
    const PatchNode& n = forest_.node(i);
    const RootPatch<Color>& root = forest_.roots()[n.root];
    Accum h;
    AccumSlope hs{};
    AccumCurvature hc{};
    std::array<double, 3> moments{};
    const auto frame = tangent_frame(glm::dvec3(root.normal));
    if (options_.quadratic_irradiance) {
      h = down + Accum(forest_.gathered()[i]);
      hs = {down_slope[0] + Accum(gathered_slope_[i][0]),
            down_slope[1] + Accum(gathered_slope_[i][1])};
      for (int x = 0; x < 3; ++x)
        hc[std::size_t(x)] = down_curvature[std::size_t(x)] +
                             Accum(gathered_curvature_[i][std::size_t(x)]);
      moments = known_moments ? *known_moments : forest_.second_moments(i);
      limit_quadratic(n, frame, moments, h, hs, hc);
    } else if (options_.linear_irradiance) {
      h = down + Accum(forest_.gathered()[i]);
      hs = {down_slope[0] + Accum(gathered_slope_[i][0]),
            down_slope[1] + Accum(gathered_slope_[i][1])};
      limit_slope(n, frame, h, hs);
    } else {
      h = Accum(Color(down) + forest_.gathered()[i]);  // in Color, as the constant basis always was
    }
    Color b;
    if (n.is_leaf()) {
      forest_.irradiance()[i] = Color(h);
      b = root.emission + root.reflectance * Color(h);
      if (options_.linear_irradiance)
        forest_.slope()[i] = {Color(Accum(root.reflectance) * hs[0]),
                              Color(Accum(root.reflectance) * hs[1])};
      if (options_.quadratic_irradiance)
        forest_.curvature()[i] = {Color(Accum(root.reflectance) * hc[0]),
                                  Color(Accum(root.reflectance) * hc[1]),
                                  Color(Accum(root.reflectance) * hc[2])};
      change = std::max(change, double(ColorTraits<Color>::max_channel(
                                    glm::abs(b - forest_.radiosity()[i]))));
    } else {
      Accum sum{};
      double area = 0.0;
      for (std::uint32_t k = 0; k < 4; ++k) {
        const std::uint32_t c = n.first_child + k;
        const double a = forest_.node(c).area;
        // The field at the child's centre is its mean over the child (a plane's); a quadratic's
        // mean over the child is its value at the centre plus ½⟨yᵀHy⟩ over the child, less
        // the parent's ½⟨xᵀHx⟩, and its gradient there is g + H·d.
        const glm::dvec3 d3 = glm::dvec3(forest_.node(c).centre) - glm::dvec3(n.centre);
        const double du = glm::dot(d3, frame[0]), dv = glm::dot(d3, frame[1]);
        Accum child = h + hs[0] * du + hs[1] * dv;
        AccumSlope child_slope = hs;
        std::array<double, 3> mc{};
        if (options_.quadratic_irradiance) {
          mc = forest_.second_moments(c);
          child += hc[0] * (0.5 * (du * du + mc[0] - moments[0])) +
                   hc[1] * (du * dv + mc[1] - moments[1]) +
                   hc[2] * (0.5 * (dv * dv + mc[2] - moments[2]));
          child_slope = {hs[0] + hc[0] * du + hc[1] * dv, hs[1] + hc[1] * du + hc[2] * dv};
        }
        sum += a * Accum(push_pull(c, child, child_slope, hc, change,
                                   options_.quadratic_irradiance ? &mc : nullptr));
        area += a;
      }
      b = Color(sum / area);
    }
    forest_.radiosity()[i] = b;
    return b;
  }

  // Scales a channel's gradient down where the field h + g·(x − c) would fall below 0 at a corner
  // of node n (a steep fit from the sample points, or a sample behind a source's plane): it then
  // just reaches 0 there. The mean over the node, h, is kept, and so is the energy.
  // `t`: the root's tangent_frame, the slopes' axes.
  static void limit_slope(const PatchNode& n, const std::array<glm::dvec3, 2>& t, const Accum& h,
                          AccumSlope& g) {
    Accum lowest(0.0);
    for (std::uint32_t k = 0; k < n.count; ++k) {
      const glm::dvec3 d = glm::dvec3(n.corner[k]) - glm::dvec3(n.centre);
      lowest = glm::min(lowest, g[0] * glm::dot(d, t[0]) + g[1] * glm::dot(d, t[1]));
    }
    for (int ch = 0; ch < Accum::length(); ++ch)
      if (h[ch] + lowest[ch] < 0.0) {
        const double scale = h[ch] > 0.0 ? h[ch] / -lowest[ch] : 0.0;
        g[0][ch] *= scale;
        g[1][ch] *= scale;
      }
  }

  // limit_slope for a quadratic field h + g·x + ½xᵀHx − ½⟨xᵀHx⟩ (`m`: the node's second
  // moments): g and H are scaled together, per channel, so that the field is at or above 0 at
  // the corners, the edges' midpoints and the centre (a quadratic's least can lie inside).
  static void limit_quadratic(const PatchNode& n, const std::array<glm::dvec3, 2>& t,
                              const std::array<double, 3>& m, const Accum& h, AccumSlope& g,
                              AccumCurvature& hc) {
    Accum lowest(0.0);
    auto at = [&](const glm::dvec3& p) {
      const glm::dvec3 d = p - glm::dvec3(n.centre);
      const double du = glm::dot(d, t[0]), dv = glm::dot(d, t[1]);
      lowest = glm::min(lowest, g[0] * du + g[1] * dv + hc[0] * (0.5 * (du * du - m[0])) +
                                    hc[1] * (du * dv - m[1]) + hc[2] * (0.5 * (dv * dv - m[2])));
    };
    at(glm::dvec3(n.centre));
    for (std::uint32_t k = 0; k < n.count; ++k) {
      at(glm::dvec3(n.corner[k]));
      at(0.5 * (glm::dvec3(n.corner[k]) + glm::dvec3(n.corner[(k + 1) % n.count])));
    }
    for (int ch = 0; ch < Accum::length(); ++ch)
      if (h[ch] + lowest[ch] < 0.0) {
        const double scale = h[ch] > 0.0 ? h[ch] / -lowest[ch] : 0.0;
        for (auto& x : g) x[ch] *= scale;
        for (auto& x : hc) x[ch] *= scale;
      }
  }

  std::span<const InputFace> faces_;
  FaceMerge merge_;  ///< its counts, once the forest is built (core/coplanar_merge.hpp)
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
  bool memory_limited_ = false;  ///< the last refinement stopped at options_.max_memory_bytes
  int rounds_done_ = 0;          ///< refinement rounds before the current one, this solve
  std::size_t refining_links_ = 0;  ///< links after the last refinement pass (links_ is empty then)
  const char* phase_ = "constructing";  ///< for OutOfMemoryError's message
  std::vector<Link> links_;
  std::vector<float> spread_;  // compute_spread: during a round's refinement only
  std::vector<std::uint32_t> offsets_;          ///< per patch node, into links_
  std::vector<std::uint32_t> cluster_offsets_;  ///< per cluster, into links_ (after the patches')
  ClusterTree clusters_;
  std::vector<Color> cluster_b_;
  std::vector<Power> cluster_power_;  ///< per cluster, Σ B_m·A_m·n_m per channel (pull_clusters)
  std::vector<float> cluster_scale_;  ///< per link of a cluster receiver (normalise_cluster_links)
  std::vector<Slope> gathered_slope_;  ///< per patch node, the gradient of its gathered irradiance
  std::vector<Curvature> gathered_curvature_;  ///< per patch node, its Hessian (quadratic only)
  HierarchicalCounts counts_;
  Vis* movable_vis_ = nullptr;  ///< the visibility, when given non-const (set_transform)
  std::vector<std::vector<std::uint32_t>> roots_of_surface_;  ///< set_transform's, made lazily
  std::vector<glm::mat4> surface_transform_;                  ///< per surface, where it is
  MotionUpdate last_motion_;
  std::vector<std::uint32_t> changed_links_;  ///< set_transform: the links it made or traced
  /// After set_transform, until a solve ends: refinement judges only these receivers' links.
  PerNode<std::uint8_t> moved_receivers_;
  bool restrict_refinement_ = false;
};

}  // namespace hrad
