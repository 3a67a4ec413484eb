// hrad/core/shaft.hpp: the shaft between two boxes holds every segment between them, and a box it
// misses meets none of them, and a polygon that blocks it meets every one (brute force over
// random boxes and polygons).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>
#include <cmath>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/shaft.hpp"

using glm::vec3;

namespace {
hrad::Bounds box(vec3 lo, vec3 hi) {
  hrad::Bounds b;
  b.extend(lo);
  b.extend(hi);
  return b;
}
// Whether the segment p → q meets box o (the slab test, closed box).
bool segment_meets(const vec3& p, const vec3& q, const hrad::Bounds& o) {
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double d = double(q[i]) - double(p[i]);
    if (d == 0.0) {
      if (p[i] < o.lo[i] || p[i] > o.hi[i]) return false;
      continue;
    }
    double a = (double(o.lo[i]) - p[i]) / d, b = (double(o.hi[i]) - p[i]) / d;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}
}  // namespace

TEST_CASE("Shaft: two boxes side by side, what lies between them and what lies beside",
          "[shaft]") {
  // Unit cubes at x in [0, 1] and [3, 4]: the shaft is the box [0, 4] × [0, 1] × [0, 1] (no box
  // alone reaches a face but in x, so no plane cuts it).
  const hrad::Shaft s(box({0, 0, 0}, {1, 1, 1}), box({3, 0, 0}, {4, 1, 1}));
  CHECK(s.plane_count() == 0);
  CHECK_FALSE(s.misses(box({1.5f, 0.4f, 0.4f}, {2.5f, 0.6f, 0.6f}), 0.0));  // between them
  CHECK(s.misses(box({1.5f, 1.2f, 0.4f}, {2.5f, 2.0f, 0.6f}), 0.0));        // above
  // Flush with its top face: outside (within the tolerance, touching is outside).
  CHECK(s.misses(box({1.5f, 1.0f, 0.4f}, {2.5f, 2.0f, 0.6f}), 0.0));
  CHECK_FALSE(s.misses(box({1.5f, 0.999f, 0.4f}, {2.5f, 2.0f, 0.6f}), 0.0));
  // A small cube and a large one further along x and higher: the planes cut off the corner
  // of the joint box below the large cube's near edge and above the small one.
  const hrad::Shaft t(box({0, 0, 0}, {1, 1, 1}), box({4, 2, 0}, {6, 4, 1}));
  CHECK(t.plane_count() > 0);
  CHECK(t.misses(box({0.0f, 3.0f, 0.2f}, {0.5f, 3.5f, 0.8f}), 0.0));  // the joint box's far corner
  CHECK_FALSE(t.misses(box({2.4f, 1.4f, 0.2f}, {2.6f, 1.6f, 0.8f}), 0.0));  // on the way
}

TEST_CASE("Shaft: every segment between the boxes lies inside, and a missed box meets none",
          "[shaft]") {
  std::mt19937 gen(20261224);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f), size(0.05f, 1.5f), t01(0.01f, 0.99f);
  auto random_box = [&] {
    const vec3 lo(u(gen), u(gen), u(gen));
    vec3 ext(size(gen), size(gen), size(gen));
    if (gen() % 4 == 0) ext[gen() % 3] = 0.0f;  // flat, as a wall's patch is
    return box(lo, lo + ext);
  };
  auto inside = [&](const hrad::Bounds& b) {
    return vec3(b.lo.x + t01(gen) * (b.hi.x - b.lo.x), b.lo.y + t01(gen) * (b.hi.y - b.lo.y),
                b.lo.z + t01(gen) * (b.hi.z - b.lo.z));
  };
  int missed = 0, held = 0, wrong_miss = 0, outside = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const hrad::Bounds a = random_box(), b = random_box();
    const hrad::Shaft s(a, b);
    // A point of a segment strictly inside both boxes' hull is not missed (a box of one point).
    for (int k = 0; k < 20; ++k) {
      const vec3 p = inside(a), q = inside(b);
      const float t = t01(gen);
      const vec3 x = p + t * (q - p);
      hrad::Bounds point;
      point.extend(x);
      // Flat boxes put the points on the shaft's boundary: a tolerance of a hair inward.
      outside += s.misses(point, -1e-5);
      ++held;
    }
    for (int k = 0; k < 20; ++k) {
      const hrad::Bounds o = random_box();
      if (!s.misses(o, 0.0)) continue;
      ++missed;
      for (int j = 0; j < 50; ++j) wrong_miss += segment_meets(inside(a), inside(b), o);
    }
  }
  CAPTURE(missed, held);
  CHECK(missed > 1000);  // the check below was put to the test
  CHECK(outside == 0);
  CHECK(wrong_miss == 0);
}

TEST_CASE("Shaft blocking: a polygon that blocks the shaft meets every segment between the boxes",
          "[shaft]") {
  // Random boxes below and above the plane z = 0 and random convex quads and triangles in it (a
  // regular polygon of random size, centre and turn): when blocks() says the polygon cuts the
  // shaft, every sampled segment from a point of one box to a point of the other crosses the plane
  // inside the polygon (an independent point-in-polygon test by angle sums); and it says so
  // often enough for that to be a test, and never for a polygon missing a segment's crossing.
  std::mt19937 gen(20261225);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), size(0.01f, 0.6f), t01(0.0f, 1.0f),
      up(0.05f, 2.0f), turn(0.0f, 6.2831853f), radius(0.2f, 3.0f);
  auto random_box = [&](float sign) {
    const vec3 lo(u(gen), u(gen), sign * up(gen));
    vec3 ext(size(gen), size(gen), size(gen));
    if (gen() % 4 == 0) ext[gen() % 3] = 0.0f;  // flat, as a patch's box is
    return box(glm::min(lo, lo + vec3(0, 0, sign) * ext), glm::max(lo, lo + vec3(0, 0, sign) * ext));
  };
  auto inside = [&](const hrad::Bounds& b) {
    return vec3(b.lo.x + t01(gen) * (b.hi.x - b.lo.x), b.lo.y + t01(gen) * (b.hi.y - b.lo.y),
                b.lo.z + t01(gen) * (b.hi.z - b.lo.z));
  };
  // Whether (x, y) lies inside the polygon (on z = 0): the angles its edges subtend sum to 2π.
  auto in_polygon = [](const std::vector<vec3>& poly, double x, double y) {
    double sum = 0.0;
    for (std::size_t e = 0; e < poly.size(); ++e) {
      const vec3& a = poly[e];
      const vec3& b = poly[(e + 1) % poly.size()];
      const double ax = a.x - x, ay = a.y - y, bx = b.x - x, by = b.y - y;
      sum += std::atan2(ax * by - ay * bx, ax * bx + ay * by);
    }
    return std::abs(sum) > 3.14159;
  };
  int blocked = 0, open = 0, leaked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const hrad::Bounds a = random_box(-1.0f), b = random_box(1.0f);
    const int corners = gen() % 2 ? 4 : 3;
    const float r = radius(gen), phase = turn(gen), cx = 0.5f * u(gen), cy = 0.5f * u(gen);
    std::vector<vec3> poly;
    for (int k = 0; k < corners; ++k) {
      const float angle = phase + 6.2831853f * float(k) / float(corners);
      poly.push_back({cx + r * std::cos(angle), cy + r * std::sin(angle), 0.0f});
    }
    if (gen() % 2) std::reverse(poly.begin(), poly.end());  // either winding
    if (!hrad::blocks(poly, a, b, 1e-6)) {
      ++open;
      continue;
    }
    ++blocked;
    for (int k = 0; k < 200; ++k) {
      const vec3 p = inside(a), q = inside(b);
      const double t = -double(p.z) / (double(q.z) - double(p.z));
      leaked += !in_polygon(poly, p.x + t * (q.x - p.x), p.y + t * (q.y - p.y));
    }
  }
  CAPTURE(blocked, open);
  CHECK(blocked > 300);
  CHECK(open > 300);
  CHECK(leaked == 0);
  // Boxes that touch the plane, or on its same side, are never blocked.
  const std::vector<vec3> big = {{-9, -9, 0}, {9, -9, 0}, {9, 9, 0}, {-9, 9, 0}};
  CHECK(hrad::blocks(big, box({0, 0, -1}, {1, 1, -0.5f}), box({0, 0, 0.5f}, {1, 1, 1}), 1e-6));
  CHECK_FALSE(hrad::blocks(big, box({0, 0, -1}, {1, 1, 0}), box({0, 0, 0.5f}, {1, 1, 1}), 1e-6));
  CHECK_FALSE(hrad::blocks(big, box({0, 0, 0.2f}, {1, 1, 0.4f}), box({0, 0, 0.5f}, {1, 1, 1}), 1e-6));
}
