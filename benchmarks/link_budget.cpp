// bench_link_budget: where a solution's light goes wrong, link by link. For the study scenes at a
// few eps, every link between two patches carries A_r·F·V·B_s (B_s the source node's mean); this
// sums that against brute force, so that the darkness the pictures show (bench_tradeoff's bias)
// can be split into its causes:
//   - the factor: F against the area mean of the point-to-polygon factor over the receiver
//     (Gauss-Legendre order 8), and against the 2 × 2 Gauss cubature mean (the Galerkin
//     coefficient of the constant basis, with the source's side exact), both times the link's V;
//   - the visibility: ∫∫K·v by Monte Carlo over both ends (256 pairs a link), with B_s;
//   - the source's mean: the same pairs with B of the leaf each source point lies in, which is
//     what the receiver really gathers when B varies over the source;
//   - light between pairs no link joins (a hidden link dropped, say): cosine-distributed rays
//     from every leaf, the hit leaf's B counted where no link joins an ancestor-or-self of the
//     one to an ancestor-or-self of the other.
// Links with a cluster end are counted, not measured. Never asserts; prints and saves CSV.
//
//   bench_link_budget [--quick] [--out FILE]
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <unordered_set>
#include <vector>

#include <tbb/parallel_for.h>

#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/openmesh.hpp>

#include "../tests/support/scenes.hpp"
#include "bench_options.hpp"

namespace {

// A receiver's cubature points and weights: a quadrilateral's 2 × 2 Gauss-Legendre points through
// its bilinear map (weights by the map's Jacobian), a triangle's three points at (2/3, 1/6, 1/6);
// exact for fields of degree 3 and 2.
struct Cubature {
  std::array<glm::dvec3, 4> point{};
  std::array<double, 4> weight{};
  std::uint32_t count = 0;
};
Cubature cubature_of(const hrad::PatchNode& n) {
  Cubature out;
  out.count = n.count;
  const glm::dvec3 c0(n.corner[0]), c1(n.corner[1]), c2(n.corner[2]), c3(n.corner[3]);
  if (n.count == 3) {
    const glm::dvec3 v[3] = {c0, c1, c2};
    for (int k = 0; k < 3; ++k) {
      out.point[k] = (4.0 * v[k] + v[(k + 1) % 3] + v[(k + 2) % 3]) / 6.0;
      out.weight[k] = 1.0 / 3.0;
    }
    return out;
  }
  const double lo = 0.5 - 0.5 / std::sqrt(3.0), hi = 1.0 - lo;
  const double uv[4][2] = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
  const glm::dvec3 du = c1 - c0, dv = c3 - c0, twist = c0 - c1 + c2 - c3;
  double total = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double u = uv[k][0], v = uv[k][1];
    out.point[k] = c0 + u * du + v * dv + u * v * twist;
    out.weight[k] = glm::length(glm::cross(du + v * twist, dv + u * twist));
    total += out.weight[k];
  }
  for (int k = 0; k < 4; ++k) out.weight[k] /= total;
  return out;
}

double luminance(const glm::vec3& c) { return (double(c.x) + double(c.y) + double(c.z)) / 3.0; }

struct Budget {
  std::string scene;
  double eps = 0;
  std::size_t leaves = 0, links = 0, patch_links = 0, partial_links = 0, cluster_links = 0;
  // Sums of A_r·(factor)·B over the patch links, all and V < 1 apart.
  double carried = 0, area_mean = 0, cubature = 0, visible_mc = 0, leaf_b_mc = 0;
  double carried_partial = 0, visible_mc_partial = 0, leaf_b_mc_partial = 0;
  double unlinked = 0;   // Σ A·B/rays of the rays between unlinked pairs
  double arriving = 0;   // Σ A·H over the leaves
};

template <class Solver>
Budget measure(const std::string& name, const hrad::Scene& scene,
               const hrad::EmbreeVisibility& vis, const Solver& solver, double eps, int pairs,
               int rays_per_leaf) {
  Budget b;
  b.scene = name;
  b.eps = eps;
  const auto& f = solver.forest();
  const auto links = solver.links();
  b.links = links.size();
  b.cluster_links = solver.counts().cluster_links;
  b.arriving = luminance(glm::vec3(solver.energy().arriving));
  struct Per {
    double carried = 0, area_mean = 0, cubature = 0, visible_mc = 0, leaf_b_mc = 0;
    bool patch = false, partial = false;
  };
  std::vector<Per> per(links.size());
  const std::size_t nodes = f.nodes().size();
  tbb::parallel_for(std::size_t(0), links.size(), [&](std::size_t k) {
    const hrad::Link& l = links[k];
    if (l.receiver >= nodes || l.source >= nodes) return;  // a cluster end
    const hrad::PatchNode& r = f.node(l.receiver);
    const hrad::PatchNode& s = f.node(l.source);
    const glm::vec3 nr = f.roots()[r.root].normal, ns = f.roots()[s.root].normal;
    const double bs = luminance(f.radiosity()[l.source]);
    const double ar = r.area, as = s.area, v = l.visibility;
    Per& p = per[k];
    p.patch = true;
    p.partial = l.visibility < 1.0f;
    p.carried = ar * double(l.transport()) * bs;
    p.area_mean = ar * hrad::area_form_factor<double>(r.polygon(), s.polygon(), 8) * v * bs;
    const Cubature q = cubature_of(r);
    double cub = 0.0;
    for (std::uint32_t j = 0; j < q.count; ++j)
      if (glm::dot(glm::dvec3(ns), q.point[j] - glm::dvec3(s.centre)) > 0.0)
        cub += q.weight[j] *
               hrad::point_polygon_form_factor<double>(q.point[j], glm::dvec3(nr), s.polygon());
    p.cubature = ar * cub * v * bs;
    const hrad::RegionSampler sr(r.polygon()), ss(s.polygon());
    hrad::Pcg32 rng(hrad::pair_seed(r.key, s.key, 0x6275646765740000ull));
    double kv = 0.0, kvb = 0.0;
    for (int i = 0; i < pairs; ++i) {
      const glm::vec3 x = sr.map({rng.uniform_float(), rng.uniform_float()});
      const glm::vec3 y = ss.map({rng.uniform_float(), rng.uniform_float()});
      const glm::dvec3 d = glm::dvec3(y) - glm::dvec3(x);
      const double d2 = glm::dot(d, d);
      const double c1 = glm::dot(glm::dvec3(nr), d), c2 = -glm::dot(glm::dvec3(ns), d);
      if (!(d2 > 0.0) || c1 <= 0.0 || c2 <= 0.0 || !vis.visible(x, y)) continue;
      const double kernel = c1 * c2 / (std::numbers::pi * d2 * d2);
      kv += kernel;
      kvb += kernel * luminance(f.radiosity()[f.locate(hrad::RootIndex(s.root), y)]);
    }
    p.visible_mc = ar * as * kv / pairs * bs;
    p.leaf_b_mc = ar * as * kvb / pairs;
  });
  for (const Per& p : per) {
    if (!p.patch) continue;
    ++b.patch_links;
    b.carried += p.carried;
    b.area_mean += p.area_mean;
    b.cubature += p.cubature;
    b.visible_mc += p.visible_mc;
    b.leaf_b_mc += p.leaf_b_mc;
    if (!p.partial) continue;
    ++b.partial_links;
    b.carried_partial += p.carried;
    b.visible_mc_partial += p.visible_mc;
    b.leaf_b_mc_partial += p.leaf_b_mc;
  }

  // Light between pairs that no link joins.
  std::unordered_set<std::uint64_t> linked;
  linked.reserve(links.size());
  for (const hrad::Link& l : links) linked.insert((std::uint64_t(l.receiver) << 32) | l.source);
  std::vector<std::uint32_t> leaves;
  f.for_each_leaf([&](std::uint32_t i) { leaves.push_back(i); });
  const auto soup = hrad::triangulate(scene.faces());
  const float offset = vis.ray_offset();
  const int m = int(std::sqrt(double(rays_per_leaf)));
  std::vector<double> lost(leaves.size(), 0.0);
  tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t k) {
    const hrad::PatchNode& n = f.node(leaves[k]);
    const glm::vec3 normal = f.roots()[n.root].normal;
    const auto frame = hrad::tangent_frame(normal);
    const hrad::RegionSampler region(n.polygon());
    hrad::Pcg32 rng(hrad::pair_seed(n.key, n.key, 0x756e6c696e6b6564ull));
    double sum = 0.0;
    for (int i = 0; i < m * m; ++i) {
      const glm::vec3 p = region.map({rng.uniform_float(), rng.uniform_float()});
      const float u1 = std::min((float(i / m) + rng.uniform_float()) / float(m), 0x1.fffffep-1f);
      const float u2 = std::min((float(i % m) + rng.uniform_float()) / float(m), 0x1.fffffep-1f);
      const glm::vec3 d = hrad::cosine_direction(normal, frame, u1, u2);
      const glm::vec3 o = p + offset * normal;
      const auto hit = vis.nearest_hit(o, d);
      if (!hit) continue;
      const std::uint32_t face = soup.face_of_triangle[hit->triangle];
      const hrad::InputFace& input = scene.faces()[face];
      const bool back = glm::dot(input.normal, d) > 0.0f;
      if (back && !scene.materials()[input.material].double_sided) continue;
      const std::uint32_t leaf =
          f.locate(f.root_of_face(hrad::FaceIndex(face), back), o + hit->t * d);
      bool found = false;
      for (std::uint32_t a = leaves[k]; a != hrad::PatchNode::none && !found; a = f.node(a).parent)
        for (std::uint32_t c = leaf; c != hrad::PatchNode::none && !found; c = f.node(c).parent)
          found = linked.count((std::uint64_t(a) << 32) | c) > 0;
      if (!found) sum += luminance(f.radiosity()[leaf]);
    }
    lost[k] = double(n.area) * sum / double(m * m);
  });
  for (double x : lost) b.unlinked += x;
  b.leaves = leaves.size();
  return b;
}

double pct(double a, double ref) { return ref > 0.0 ? 100.0 * (a / ref - 1.0) : 0.0; }

}  // namespace

int main(int argc, char** argv) {
  const bench::Options o = bench::parse_options(argc, argv, std::string(HRAD_BENCH_RESULTS_DIR) +
                                                                "/link_budget.csv");
  if (!o.ok) return 2;
  const std::vector<double> eps = o.quick ? std::vector<double>{1e-5}
                                          : std::vector<double>{1e-5, 1e-6};
  const int pairs = o.quick ? 64 : 256, rays = o.quick ? 256 : 1024;
  std::vector<Budget> rows;
  try {
    for (const std::string name : {"cornell", "furnished_room"}) {
      const hrad::Scene scene = bench::scene_by_name(name);
      const hrad::EmbreeVisibility vis(scene.faces());
      for (const double e : eps) {
        hrad::BFOracle oracle;
        oracle.eps = e;
        hrad::EmbreeHierarchicalSolver<> solver(scene.faces(), scene.materials(), vis, oracle);
        solver.solve();
        const Budget b = measure(name, scene, vis, solver, e, pairs, rays);
        rows.push_back(b);
        std::printf(
            "%s eps %.0e: %zu leaves, %zu links (%zu between patches, %zu of them V < 1; %zu "
            "with a cluster end)\n"
            "  carried A·F·V·B %.5f; with F the area mean %+.3f %%, the 2x2 cubature mean "
            "%+.3f %%\n"
            "  against ∫∫K·v·B_s (Monte Carlo) %+.3f %% (V < 1: %+.3f %%); against ∫∫K·v·B(y) "
            "%+.3f %% (V < 1: %+.3f %%)\n"
            "  light between unlinked pairs %.3f %% of the arriving %.5f\n",
            name.c_str(), e, b.leaves, b.links, b.patch_links, b.partial_links, b.cluster_links,
            b.carried, pct(b.carried, b.area_mean), pct(b.cubature, b.area_mean),
            pct(b.carried, b.visible_mc), pct(b.carried_partial, b.visible_mc_partial),
            pct(b.carried, b.leaf_b_mc), pct(b.carried_partial, b.leaf_b_mc_partial),
            100.0 * b.unlinked / b.arriving, b.arriving);
      }
    }
    std::filesystem::create_directories(std::filesystem::path(o.out).parent_path());
    std::ofstream csv(o.out);
    csv << "scene,eps,leaves,links,patch_links,partial_links,cluster_links,carried,area_mean,"
           "cubature,visible_mc,leaf_b_mc,carried_partial,visible_mc_partial,leaf_b_mc_partial,"
           "unlinked,arriving\n";
    for (const Budget& b : rows)
      csv << b.scene << ',' << b.eps << ',' << b.leaves << ',' << b.links << ',' << b.patch_links
          << ',' << b.partial_links << ',' << b.cluster_links << ',' << b.carried << ','
          << b.area_mean << ',' << b.cubature << ',' << b.visible_mc << ',' << b.leaf_b_mc << ','
          << b.carried_partial << ',' << b.visible_mc_partial << ',' << b.leaf_b_mc_partial << ','
          << b.unlinked << ',' << b.arriving << '\n';
    std::printf("written %s\n", o.out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_link_budget: %s\n", e.what());
    return 1;
  }
  return 0;
}
