// Tests of hrad::render (hrad/embree/render.hpp). Every check compares with a number found
// independently: a brute-force ray-triangle test in double with the camera's rays written out
// here from the conventions (+x is the Cornell camera's left, row 0 the top), the projected area of
// a square, the exact share of a pixel that an edge leaves on each side.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <tbb/global_control.h>

#include "hrad/core/polygon.hpp"
#include "hrad/embree.hpp"
#include "hrad/openmesh/cornell_box.hpp"

namespace {

using glm::dvec3;
using glm::vec3;

/// The axis-aligned rectangle [x0, x1] × [y0, y1] at depth z, wound so that its normal is −z
/// (facing a camera at the origin looking along +z), or +z when `away`.
hrad::InputFace rect_at(double x0, double x1, double y0, double y1, double z, bool away = false) {
  const auto at = [z](double x, double y) { return vec3(float(x), float(y), float(z)); };
  const vec3 a = at(x0, y0), b = at(x1, y0), c = at(x1, y1), d = at(x0, y1);
  // (b − a) × (d − a) = +x × +y = +z: a, b, c, d is counter-clockwise about +z.
  return away ? hrad::make_input_face({a, b, c, d}) : hrad::make_input_face({a, d, c, b});
}

/// A camera at the origin looking along +z with +y up, tan(yfov / 2) = `tan_half`.
hrad::Camera forward_camera(double tan_half) {
  hrad::Camera cam;
  cam.name = "test";
  cam.position = vec3(0.0f);
  cam.direction = {0.0f, 0.0f, 1.0f};
  cam.up = {0.0f, 1.0f, 0.0f};
  cam.yfov = float(2.0 * std::atan(tan_half));
  return cam;
}

/// The ray through image point (u, v) (u from the left edge, v from the top, both in [0, 1]) of a
/// camera looking along +z with +y up, written from the conventions alone: the camera's right is
/// direction × up = −x, so +x is the image's left, and v = 0 is the top (+y).
dvec3 ray_direction_plus_z(double u, double v, double tan_half_y, double aspect) {
  const double sx = (2.0 * u - 1.0) * tan_half_y * aspect;  // towards the image's right
  const double sy = (1.0 - 2.0 * v) * tan_half_y;           // towards the image's top
  return glm::normalize(dvec3(-sx, sy, 1.0));
}

/// The nearest of `soup`'s triangles that the ray o + t·d (t > 0) meets, in double (Möller and
/// Trumbore 1997), with how far inside it the hit is (its smallest barycentric coordinate).
struct BruteHit {
  std::uint32_t face = 0;
  double t = 0.0, margin = 0.0;
};
std::optional<BruteHit> brute_force(const hrad::TriangleSoup& soup, dvec3 o, dvec3 d) {
  std::optional<BruteHit> best;
  for (std::size_t i = 0; i < soup.triangle_count(); ++i) {
    const dvec3 a(soup.positions[soup.indices[3 * i]]), b(soup.positions[soup.indices[3 * i + 1]]),
        c(soup.positions[soup.indices[3 * i + 2]]);
    const dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-300) continue;
    const dvec3 s = o - a;
    const double u = glm::dot(s, p) / det;
    const dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) / det;
    const double t = glm::dot(e2, q) / det;
    if (u < 0.0 || v < 0.0 || u + v > 1.0 || t <= 0.0) continue;
    if (!best || t < best->t)
      best = BruteHit{soup.face_of_triangle[i], t, std::min({u, v, 1.0 - u - v})};
  }
  return best;
}

/// The faces of the Cornell box by the role the tests need.
struct CornellFaces {
  std::vector<std::uint32_t> red, green, light, floor;
};
CornellFaces cornell_roles(const hrad::Scene& scene) {
  CornellFaces r;
  const auto faces = scene.faces();
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    const std::string& m = scene.materials()[faces[f].material].name;
    if (m == "red") r.red.push_back(f);
    if (m == "green") r.green.push_back(f);
    if (m == "light") r.light.push_back(f);
    if (m == "white" && faces[f].normal.y > 0.99f && faces[f].vertex[0].y == 0.0f)
      r.floor.push_back(f);
  }
  return r;
}

bool contains(const std::vector<std::uint32_t>& v, std::uint32_t x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

/// The rectangle of the edge tests, seen by forward_camera(0.5) in a 20 × 20 image: its image
/// edges at u = 0.265 (0.7 of column 5 covered) and u = 0.725 (half of column 14), rows 4..15.
std::vector<hrad::InputFace> edge_rectangle() {
  auto world_x = [](double u) { return -(2.0 * u - 1.0) * 0.5; };  // at depth 1
  return {rect_at(world_x(0.725), world_x(0.265), -0.3, 0.3, 1.0)};
}

}  // namespace

TEST_CASE("render: the Cornell box from its official camera, against brute force", "[render]") {
  const hrad::Scene scene = hrad::cornell_box();
  const auto faces = scene.faces();
  const hrad::EmbreeVisibility vis(faces);
  const hrad::Camera& cam = scene.cameras()[0];
  const CornellFaces roles = cornell_roles(scene);
  REQUIRE(roles.red.size() == 2);  // the non-planar red wall is two triangles
  REQUIRE(roles.green.size() == 1);
  REQUIRE(roles.light.size() == 1);
  REQUIRE(roles.floor.size() == 1);

  // Each pixel's value: (face id, 1 if the front side was hit, the hit point's distance from the
  // face's plane). One ray per pixel, through its centre.
  const int W = 96, H = 96;
  const auto shade = [&](std::uint32_t face, vec3 point, bool front) {
    const float dist = std::abs(glm::dot(point - faces[face].vertex[0], faces[face].normal));
    return vec3(float(face), front ? 1.0f : 0.0f, dist);
  };
  hrad::RenderOptions opt;
  opt.width = W;
  opt.spp = 1;
  opt.jitter = false;
  opt.background = {-1.0f, 0.0f, 0.0f};
  const hrad::Image im = hrad::render(vis, faces, cam, shade, opt);
  REQUIRE(im.width() == W);
  REQUIRE(im.height() == H);  // from the camera's aspect, 1

  auto face_at = [&](int x, int y) { return int(im(x, y).r); };

  // Brute force in double, rays from the conventions: the same face at every pixel centre (a
  // centre within 1e-6 of an edge may go either way; none is, at this resolution).
  const hrad::TriangleSoup soup = hrad::triangulate(faces);
  const double t = std::tan(0.5 * double(cam.yfov));
  int mismatches = 0, near_edge = 0, misses = 0, back = 0;
  float worst_plane = 0.0f;
  std::map<int, int> count_render, count_brute;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const dvec3 d = ray_direction_plus_z((x + 0.5) / W, (y + 0.5) / H, t, 1.0);
      const auto hit = brute_force(soup, dvec3(cam.position), d);
      const int expected = hit ? int(hit->face) : -1;
      ++count_brute[expected];
      ++count_render[face_at(x, y)];
      if (hit && hit->margin < 1e-6) ++near_edge;
      if (face_at(x, y) != expected) {
        ++mismatches;
        UNSCOPED_INFO("pixel (" << x << ", " << y << "): render " << face_at(x, y)
                                << ", brute force " << expected);
      }
      if (face_at(x, y) < 0) ++misses;
      else {
        if (im(x, y).g != 1.0f) ++back;
        worst_plane = std::max(worst_plane, im(x, y).b);
      }
    }
  std::ostringstream counts;
  for (const auto& [f, n] : count_render) counts << f << ":" << n << "/" << count_brute[f] << " ";
  WARN("Cornell " << W << "x" << H << ": pixels per face (render/brute force) " << counts.str()
                  << "; mismatches " << mismatches << ", centres near an edge " << near_edge
                  << ", misses " << misses << ", back-side hits " << back
                  << ", largest hit-to-plane distance " << worst_plane << " m");
  CHECK(mismatches == 0);
  CHECK(back == 0);  // seen from the open side, every wall, block and the light face the camera
  CHECK(worst_plane < 1e-5f);
  CHECK(misses > 0);  // around the box's front edges

  // The light: in the centre column, exactly the rows whose centre ray meets the light's plane
  // y = 0.5483 within its z range [0.227, 0.332] (and x range [0.213, 0.343]), all in the top
  // quarter.
  const int cx = W / 2;
  int light_rows = 0, light_expected = 0, light_lowest = -1;
  for (int y = 0; y < H; ++y) {
    const dvec3 d = ray_direction_plus_z((cx + 0.5) / W, (y + 0.5) / H, t, 1.0);
    const dvec3 o(cam.position);
    if (d.y > 0.0) {
      const double s = (0.5483 - o.y) / d.y;
      const dvec3 p = o + s * d;
      if (p.z >= 0.227 && p.z <= 0.332 && p.x >= 0.213 && p.x <= 0.343) ++light_expected;
    }
    if (contains(roles.light, std::uint32_t(face_at(cx, y)))) {
      ++light_rows;
      light_lowest = y;
    }
  }
  WARN("light: " << light_rows << " rows of the centre column (analytic " << light_expected
                 << "), the lowest row " << light_lowest << " of " << H);
  CHECK(light_rows == light_expected);
  CHECK(light_rows >= 3);
  CHECK(light_lowest < H / 4);

  // The middle row: red on the image's left, green on its right, and each wall's extent as the
  // wall's front (z = 0) and back (z = 0.5592) edges project, to within a pixel.
  const int my = H / 2;
  int red_left = 0, red_right = 0, green_left = 0, green_right = 0, red_min = W, red_max = -1,
      green_min = W, green_max = -1;
  for (int x = 0; x < W; ++x) {
    const auto f = std::uint32_t(face_at(x, my));
    if (contains(roles.red, f)) {
      (x < W / 2 ? red_left : red_right)++;
      red_min = std::min(red_min, x);
      red_max = std::max(red_max, x);
    }
    if (contains(roles.green, f)) {
      (x < W / 2 ? green_left : green_right)++;
      green_min = std::min(green_min, x);
      green_max = std::max(green_max, x);
    }
  }
  // Image u of a point at world (x, ·, z) seen from the camera: u = (1 − (x − cx)/((z − cz)·t))/2.
  auto u_of = [&](double x, double z) {
    return 0.5 * (1.0 - (x - double(cam.position.x)) / ((z - double(cam.position.z)) * t));
  };
  const double y_mid = double(cam.position.y);
  const double red_x_front = 0.5528 + (0.556 - 0.5528) * y_mid / 0.5488;  // the wall's x there
  const double red_x_back = 0.5496 + (0.556 - 0.5496) * y_mid / 0.5488;
  const double red_u0 = u_of(red_x_front, 0.0), red_u1 = u_of(red_x_back, 0.5592);
  const double green_u0 = u_of(0.0, 0.5592), green_u1 = u_of(0.0, 0.0);
  WARN("middle row: red columns " << red_min << ".." << red_max << " (analytic u " << red_u0
                                  << ".." << red_u1 << " = columns " << red_u0 * W << ".."
                                  << red_u1 * W << "), green " << green_min << ".." << green_max
                                  << " (analytic " << green_u0 * W << ".." << green_u1 * W
                                  << ")");
  CHECK(red_left > 0);
  CHECK(red_right == 0);
  CHECK(green_left == 0);
  CHECK(green_right > 0);
  CHECK(std::abs(red_min + 0.5 - red_u0 * W) <= 1.0);
  CHECK(std::abs(red_max + 0.5 - red_u1 * W) <= 1.0);
  CHECK(std::abs(green_min + 0.5 - green_u0 * W) <= 1.0);
  CHECK(std::abs(green_max + 0.5 - green_u1 * W) <= 1.0);

  // The floor at the bottom: in the centre column, the lowest row that hits anything is floor, and
  // every floor row lies in the bottom half.
  int lowest_hit = -1, floor_top = H;
  for (int y = 0; y < H; ++y) {
    if (face_at(cx, y) >= 0) lowest_hit = y;
    if (contains(roles.floor, std::uint32_t(face_at(cx, y)))) floor_top = std::min(floor_top, y);
  }
  WARN("centre column: floor from row " << floor_top << ", lowest hit row " << lowest_hit);
  REQUIRE(lowest_hit >= 0);
  CHECK(contains(roles.floor, std::uint32_t(face_at(cx, lowest_hit))));
  CHECK(floor_top >= H / 2);
}

TEST_CASE("render: a square's pixel count is its projected area", "[render]") {
  // A camera with tan(yfov/2) = 0.5 on a 160 × 120 image (tan of the half-width 2/3), and a
  // rectangle at depth 2 spanning x ∈ [−0.37, 0.23], y ∈ [−0.29, 0.41]: in the image plane at depth
  // 1 it is 0.3 of the 4/3 width and 0.35 of the 1.0 height.
  const int W = 160, H = 120;
  const double th = 0.5, aspect = double(W) / H;
  const double x0 = -0.37, x1 = 0.23, y0 = -0.29, y1 = 0.41, z = 2.0;
  const double fraction = ((x1 - x0) / z / (2.0 * th * aspect)) * ((y1 - y0) / z / (2.0 * th));
  const hrad::Camera cam = forward_camera(th);

  for (bool away : {false, true}) {
    const std::vector<hrad::InputFace> faces{rect_at(x0, x1, y0, y1, z, away)};
    const hrad::EmbreeVisibility vis(faces);
    const auto shade = [](std::uint32_t, vec3 p, bool front) {
      return vec3(1.0f, front ? 1.0f : 0.0f, p.z);
    };
    hrad::RenderOptions opt;
    opt.width = W;
    opt.height = H;
    opt.spp = 1;
    opt.jitter = false;
    const hrad::Image centres = hrad::render(vis, faces, cam, shade, opt);

    // The pixel centres inside, counted from the projection: column x is inside when its centre's
    // world x at depth z (the image's right is −x) lies in [x0, x1]; likewise rows.
    int cols = 0, rows = 0;
    for (int x = 0; x < W; ++x) {
      const double wx = -((2.0 * (x + 0.5) / W - 1.0) * th * aspect) * z;
      cols += wx >= x0 && wx <= x1;
    }
    for (int y = 0; y < H; ++y) {
      const double wy = (1.0 - 2.0 * (y + 0.5) / H) * th * z;
      rows += wy >= y0 && wy <= y1;
    }
    int hits = 0, front = 0;
    double sx = 0.0, sy = 0.0, worst_z = 0.0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        if (centres(x, y).r == 1.0f) {
          ++hits;
          front += centres(x, y).g == 1.0f;
          sx += x + 0.5;
          sy += y + 0.5;
          worst_z = std::max(worst_z, std::abs(double(centres(x, y).b) - z));
        }

    opt.spp = 16;
    opt.jitter = true;
    const hrad::Image area = hrad::render(vis, faces, cam, shade, opt);
    double covered = 0.0;
    for (const vec3& c : area.pixels()) covered += c.r;
    covered /= double(W) * H;

    WARN((away ? "facing away" : "facing the camera")
         << ": projected fraction " << fraction << "; pixel centres hit " << hits << " = "
         << double(hits) / (W * H) << " of the image (counted from the projection: " << cols
         << " x " << rows << " = " << cols * rows << "); 16 spp coverage " << covered
         << "; front hits " << front << "; centroid (" << sx / hits << ", " << sy / hits
         << "); largest |z - 2| " << worst_z);
    CHECK(hits == cols * rows);
    CHECK(std::abs(double(hits) / (W * H) - fraction) <= 1.0 / W);
    CHECK(std::abs(covered - fraction) <= 0.1 / W);
    CHECK(front == (away ? 0 : hits));
    CHECK(worst_z < 1e-6);
    // Orientation: the rectangle's centre (−0.07, 0.06) is towards −x (the image's right) and +y
    // (the top): its centroid column (W/2)(1 + 0.07/2/(2/3)) = 84.2, row
    // (H/2)(1 − 0.06/2/0.5) = 56.4.
    CHECK(sx / hits == Approx(0.5 * W * (1.0 + 0.07 / z / (th * aspect))).margin(0.6));
    CHECK(sy / hits == Approx(0.5 * H * (1.0 - 0.06 / z / th)).margin(0.6));
  }
}

TEST_CASE("render: supersampling averages a pixel that an edge crosses", "[render]") {
  // A 20 × 20 image, tan(yfov/2) = 0.5. The rectangle's left image edge at u = 0.265 crosses column
  // 5 (u ∈ [0.25, 0.30]) leaving 0.7 of it covered; its right edge at u = 0.725 halves column 14;
  // its top and bottom lie on pixel boundaries (rows 4..15 covered), and far from the
  // corners the covered share of a pixel is exactly what the edge leaves.
  const int W = 20, H = 20;
  const double th = 0.5;
  const std::vector<hrad::InputFace> faces = edge_rectangle();
  const hrad::EmbreeVisibility vis(faces);
  const hrad::Camera cam = forward_camera(th);
  const auto one = [](std::uint32_t, vec3, bool) { return vec3(1.0f); };
  hrad::RenderOptions opt;
  opt.width = W;
  opt.height = H;
  opt.spp = 64;

  opt.jitter = false;  // the 8 × 8 stratum centres: columns 2..7 of 8 lie past 0.3 → 0.75
  const hrad::Image grid = hrad::render(vis, faces, cam, one, opt);
  opt.jitter = true;
  const hrad::Image jit = hrad::render(vis, faces, cam, one, opt);

  double left_sum = 0.0, right_sum = 0.0, lo = 1.0, hi = 0.0;
  int inner_not_one = 0, outer_not_zero = 0, grid_wrong = 0;
  for (int y = 5; y <= 14; ++y) {
    const float l = jit(5, y).r, r = jit(14, y).r;
    left_sum += l;
    right_sum += r;
    lo = std::min(lo, double(l));
    hi = std::max(hi, double(l));
    if (jit(6, y).r != 1.0f || jit(13, y).r != 1.0f || jit(10, y).r != 1.0f) ++inner_not_one;
    if (jit(4, y).r != 0.0f || jit(15, y).r != 0.0f) ++outer_not_zero;
    if (grid(5, y).r != 0.75f || grid(14, y).r != 0.5f) ++grid_wrong;
  }
  WARN("edge pixels over rows 5..14: left column mean "
       << left_sum / 10 << " (exact 0.7), range " << lo << ".." << hi << "; right column mean "
       << right_sum / 10 << " (exact 0.5); grid " << grid(5, 9).r << ", " << grid(14, 9).r);
  CHECK(left_sum / 10 == Approx(0.7).margin(0.03));
  CHECK(lo > 0.55);
  CHECK(hi < 0.85);
  // The right edge falls on the boundary between stratum columns 4 and 5: exactly half, jittered.
  CHECK(right_sum / 10 == 0.5);
  CHECK(inner_not_one == 0);
  CHECK(outer_not_zero == 0);
  CHECK(grid_wrong == 0);
  // The rows along the top edge (row 3 above it, row 4 below it) are not straddled.
  CHECK(jit(10, 3).r == 0.0f);
  CHECK(jit(10, 4).r == 1.0f);
}

TEST_CASE("render: the same image for 1 and 2 threads, and the seed picks the jitter", "[render]") {
  const hrad::Scene scene = hrad::cornell_box();
  const auto faces = scene.faces();
  const hrad::EmbreeVisibility vis(faces);
  // A value that depends on the exact hit point, so any difference in the rays would show.
  const auto shade = [](std::uint32_t face, vec3 p, bool) {
    return vec3(p.x, p.y, p.z) + vec3(float(face));
  };
  hrad::RenderOptions opt;
  opt.width = 64;
  opt.spp = 4;
  auto render_with = [&](std::size_t threads) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return hrad::render(vis, faces, scene.cameras()[0], shade, opt);
  };
  const hrad::Image one = render_with(1), two = render_with(2), again = render_with(2);
  opt.seed = 1;
  const hrad::Image other_seed = render_with(2);
  int differ = 0, differ_seed = 0;
  for (int y = 0; y < one.height(); ++y)
    for (int x = 0; x < one.width(); ++x) {
      differ += one(x, y) != two(x, y) || two(x, y) != again(x, y);
      differ_seed += one(x, y) != other_seed(x, y);
    }
  WARN("pixels differing between 1 and 2 threads: " << differ << "; with another seed: "
                                                    << differ_seed << " of "
                                                    << one.pixel_count());
  CHECK(differ == 0);
  CHECK(one == two);
  CHECK(differ_seed > int(one.pixel_count()) / 2);
}

TEST_CASE("render: progress, cancellation, the default height and bad cameras", "[render]") {
  const std::vector<hrad::InputFace> faces{rect_at(-1, 1, -1, 1, 3.0)};
  const hrad::EmbreeVisibility vis(faces);
  hrad::Camera cam = forward_camera(0.5);
  cam.aspect = 2.0f;
  const auto shade = [](std::uint32_t, vec3, bool) { return vec3(1.0f); };

  hrad::RenderOptions opt;
  opt.width = 40;  // height from the aspect: 20
  opt.spp = 1;
  // The callback runs on TBB's threads (one at a time): it only records, the checks come after.
  std::vector<int> calls, totals;
  opt.progress = [&](int done, int total) {
    calls.push_back(done);
    totals.push_back(total);
    return true;
  };
  const hrad::Image im = hrad::render(vis, faces, cam, shade, opt);
  CHECK(im.width() == 40);
  CHECK(im.height() == 20);
  REQUIRE(calls.size() == 20);
  int out_of_order = 0;
  for (std::size_t i = 0; i < calls.size(); ++i) out_of_order += calls[i] != int(i) + 1;
  CHECK(out_of_order == 0);
  CHECK(std::count(totals.begin(), totals.end(), 20) == 20);

  calls.clear();
  opt.progress = [&](int done, int) {
    calls.push_back(done);
    return done < 3;
  };
  const hrad::Image cancelled = hrad::render(vis, faces, cam, shade, opt);
  WARN("progress calls until cancelled: " << calls.size());
  CHECK(cancelled.empty());
  CHECK(calls.size() == 3);

  opt.progress = nullptr;
  hrad::Camera bad = cam;
  bad.up = bad.direction;
  CHECK_THROWS_AS(hrad::render(vis, faces, bad, shade, opt), hrad::InputError);
  bad = cam;
  bad.yfov = 0.0f;
  CHECK_THROWS_AS(hrad::render(vis, faces, bad, shade, opt), hrad::InputError);
  bad = cam;
  bad.aspect = 0.0f;
  CHECK_THROWS_WITH(hrad::render(vis, faces, bad, shade, opt), Catch::Contains("aspect"));

  // A background colour for the misses: the square covers the middle only.
  opt.background = {0.25f, 0.5f, 0.75f};
  const hrad::Image bg = hrad::render(vis, faces, cam, shade, opt);
  CHECK(bg(0, 0) == vec3(0.25f, 0.5f, 0.75f));
  CHECK(bg(20, 10) == vec3(1.0f));
}

TEST_CASE("render: sample_limit clamps each sample before the pixel's mean", "[render]") {
  // A face of radiance 1000 covering half of column 14 (its edge at u = 0.725, as above),
  // nothing beyond it (background 0.1): with the limit 1 the pixel is the mean of its clamped
  // samples, 0.5 · 1 + 0.5 · 0.1 exactly on the 8 × 8 stratum centres; without it, 500.05.
  const int W = 20, H = 20;
  const double th = 0.5;
  const std::vector<hrad::InputFace> faces = edge_rectangle();
  const hrad::EmbreeVisibility vis(faces);
  const hrad::Camera cam = forward_camera(th);
  const auto bright = [](std::uint32_t, vec3, bool) { return vec3(1000.0f); };
  hrad::RenderOptions opt;
  opt.width = W;
  opt.height = H;
  opt.spp = 64;
  opt.jitter = false;
  opt.background = vec3(0.1f);
  const hrad::Image plain = hrad::render(vis, faces, cam, bright, opt);
  opt.sample_limit = 1.0f;
  const hrad::Image limited = hrad::render(vis, faces, cam, bright, opt);
  CHECK(plain(14, 9).r == Approx(500.05).epsilon(1e-5));
  CHECK(limited(14, 9).r == Approx(0.55).epsilon(1e-5));
  CHECK(limited(10, 9).r == 1.0f);   // inside: every sample clamped to 1
  CHECK(limited(2, 9).r == 0.1f);    // outside: the background, below the limit, as it was
  CHECK(plain(2, 9).r == 0.1f);
}
