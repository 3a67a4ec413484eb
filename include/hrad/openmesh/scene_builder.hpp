// Builds a Scene from a user's own arrays (a lightmapper's meshes), and is what the glTF loader and
// the built-in Cornell box use too, so every scene passes the same validation.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/coplanar_overlap.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/floating_origin.hpp"
#include "hrad/core/polygon.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/openmesh/scene.hpp"

namespace hrad {

/// The tolerances of scene building, relative (docs/design.md: no absolute thresholds).
struct SceneTolerances {
  /// A quad stays one quad when no vertex lies further than this times its longer diagonal from
  /// its mean plane. The Cornell box's red wall (0.8 mm over 0.78 m, about 1e-3) is split;
  /// float rounding of a planar quad (about 1e-7) is not.
  double planarity = 1e-5;
  /// A polygon whose area is below this times its longest edge squared is degenerate and dropped
  /// (a collinear triangle). A 1:10⁴ sliver (5e-5) is kept.
  double degenerate_area = 1e-7;
};

/// One mesh of a user's, as views of their arrays (nothing is copied until add_mesh).
/// - `positions`: in the input's coordinates (a level's world space), float (MeshInput) or double
///   (MeshInputDouble, for a scene far from the origin: see SceneBuilder);
/// - `indices`: the vertex indices of every face, one face after another;
/// - `face_sizes`: how many vertices each face has (3, 4 or more); empty means all triangles;
/// - `materials`: a material index per face, or a single one for the whole mesh;
/// - `uv1`: optional lightmap coordinates, one per position.
/// Faces are wound counter-clockwise about the side that emits, reflects and receives.
template <class Vec>
struct BasicMeshInput {
  std::string name;
  std::span<const Vec> positions;
  std::span<const std::uint32_t> indices;
  std::span<const std::uint32_t> face_sizes;
  std::span<const std::uint32_t> materials;
  std::span<const glm::vec2> uv1;
};
using MeshInput = BasicMeshInput<glm::vec3>;
using MeshInputDouble = BasicMeshInput<glm::dvec3>;

/// Makes a Scene. Add materials first, then meshes that refer to them, and cameras; build() checks
/// what is left (an empty scene) and hands the scene over. Every error is an InputError whose
/// source is the `source` given here (a file path, or a name for arrays) and whose message names
/// the mesh, face or material; add_mesh, add_material and add_camera check what they are given
/// at once.
///
/// Faces: a triangle is kept; a quad is kept as one quad when it is planar (SceneTolerances) and
/// strictly convex, so that its quadtree is regular; anything else (more sides, a non-planar or
/// non-convex quad) is split into triangles, a non-planar quad along its shorter diagonal.
/// Degenerate faces are dropped with a warning that counts them. Faces that would make the
/// OpenMesh mesh non-manifold get vertices of their own (the geometry is unchanged).
///
/// The floating origin: the scene's faces, meshes, bounds and cameras are float, measured from
/// Scene::origin(), a point in the input's coordinates (double). build() chooses it from the
/// bounds of the faces' corners (floating_origin: 0 for a scene near the origin, else a round
/// point near its centre), unless set_origin() fixed it; positions given in double (add_mesh of a
/// MeshInputDouble, add_camera with a double position) are rounded to float only after it is
/// subtracted, so a level 10⁴ km out keeps the detail it has at the origin. Float input is taken
/// as it is (the difference is exact), and a scene near the origin keeps its coordinates. That is
/// why the faces are made in build(): the origin depends on every mesh.
///
/// Not thread-safe; one builder per thread (builders on different threads are fine).
class SceneBuilder {
 public:
  explicit SceneBuilder(std::string source, SceneTolerances tol = {})
      : source_(std::move(source)), tol_(tol) {}

  const std::string& source() const { return source_; }

  /// Adds a line to the scene's report().warnings, prefixed with the source.
  void add_warning(const std::string& what) { scene_.report_.warnings.push_back(source_ + ": " + what); }

  /// Adds a material after validating it; returns its index.
  std::uint32_t add_material(const Material& m) {
    validate(m, source_);
    scene_.materials_.push_back(m);
    return static_cast<std::uint32_t>(scene_.materials_.size() - 1);
  }

  /// Adds a camera at c.position in the input's coordinates; its direction and up are
  /// normalised (up made orthogonal to direction).
  void add_camera(const Camera& c) { add_camera(c, glm::dvec3(c.position)); }

  /// Adds a camera at `position` (the input's coordinates, in double; c.position is not used),
  /// as add_camera(c) does otherwise.
  void add_camera(Camera c, const glm::dvec3& position) {
    auto bad = [&](const std::string& what) {
      throw InputError(source_, "camera '" + c.name + "': " + what);
    };
    const glm::vec3 vals[] = {c.direction, c.up};
    for (const glm::vec3& v : vals)
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        bad("non-finite position or orientation");
    if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(position.z))
      bad("non-finite position or orientation");
    if (!(c.yfov > 0.0f && c.yfov < std::numbers::pi_v<float>))
      bad("vertical field of view " + std::to_string(c.yfov) + " rad is not in (0, pi)");
    if (!(c.aspect > 0.0f) || !std::isfinite(c.aspect))
      bad("aspect ratio " + std::to_string(c.aspect) + " is not positive");
    if (glm::length(c.direction) == 0.0f) bad("zero view direction");
    c.direction = glm::normalize(c.direction);
    glm::vec3 up = c.up - glm::dot(c.up, c.direction) * c.direction;
    if (glm::length(up) < 1e-6f * glm::length(c.up) || glm::length(c.up) == 0.0f)
      bad("up vector is zero or parallel to the view direction");
    c.up = glm::normalize(up);
    cameras_.push_back({std::move(c), position});
  }

  /// Fixes the scene's origin (Scene::origin(), in the input's coordinates) instead of letting
  /// build() choose it: an engine's own floating origin, or a tile's corner. Throws InputError
  /// when it is not finite.
  void set_origin(const glm::dvec3& origin) {
    if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.z))
      throw InputError(source_, "the scene's origin is not finite");
    origin_ = origin;
  }

  /// Adds one mesh as a Surface, after checking its arrays; returns its surface index. Its faces
  /// are made in build(), once the origin is known.
  std::uint32_t add_mesh(const MeshInput& in) { return add(in); }
  /// The same with positions in double (MeshInput says what the arrays hold).
  std::uint32_t add_mesh(const MeshInputDouble& in) { return add(in); }
  /// The same with a flag per face (empty: none): 1 for a face that must stay a root of its own
  /// (InputFace::keep_apart: the pieces of a discontinuity mesh), 0 otherwise.
  std::uint32_t add_mesh(const MeshInputDouble& in, std::span<const std::uint8_t> keep_apart) {
    return add(in, keep_apart);
  }

  /// Finishes the scene: chooses its origin, makes the faces of every mesh, checks the scene is
  /// not empty, reports a scene without emitters, and collects the faces and bounds. The builder
  /// is spent afterwards.
  Scene build(std::string name) && { return *std::move(*this).build(std::move(name), {}); }

  /// As build(name), telling `progress` the share done: phase "faces" while the faces are made
  /// (after each slice of at least 65 536 input faces, at most 64, and at the end; 10⁶ take
  /// 0.7 s), then "overlaps" around the coplanar-overlap search (SolveProgress::done 0, then 1;
  /// 0.6 s at 10⁶). Returns nothing when progress returns false (the builder is spent either
  /// way).
  std::optional<Scene> build(std::string name, const ProgressCallback& progress) && {
    Scene& sc = scene_;
    sc.name_ = std::move(name);
    sc.source_ = source_;
    sc.origin_ = origin_ ? *origin_ : automatic_origin();
    // The faces, and the warnings making them gives, each in the place of its add_mesh call
    // among the other warnings.
    std::vector<std::string> earlier = std::move(sc.report_.warnings);
    sc.report_.warnings.clear();
    std::size_t next = 0;
    std::vector<glm::vec3> local;
    FaceProgress tick{progress};
    for (const PendingMesh& m : meshes_)
      tick.total += m.face_sizes.empty() ? m.indices.size() / 3 : m.face_sizes.size();
    tick.next = std::max<std::size_t>(65536, tick.total / 64);
    for (PendingMesh& m : meshes_) {
      for (; next < m.warnings_before; ++next)
        sc.report_.warnings.push_back(std::move(earlier[next]));
      local.resize(m.positions.size());
      for (std::size_t v = 0; v < local.size(); ++v)
        local[v] = glm::vec3(m.positions[v] - sc.origin_);
      if (!make_surface({m.name, local, m.indices, m.face_sizes, m.materials, m.uv1}, m.keep_apart,
                        tick))
        return std::nullopt;
      m = PendingMesh();  // its memory is not needed any more
    }
    if (tick.total > 0 && !tick.report("faces", 1.0)) return std::nullopt;
    for (; next < earlier.size(); ++next) sc.report_.warnings.push_back(std::move(earlier[next]));
    for (auto& [camera, position] : cameras_) {
      camera.position = glm::vec3(position - sc.origin_);
      sc.cameras_.push_back(std::move(camera));
    }
    for (std::uint32_t si = 0; si < sc.surfaces_.size(); ++si) {
      const Surface& s = sc.surfaces_[si];
      for (Mesh::FaceHandle fh : s.mesh.faces()) {
        InputFace f;
        f.vertex_count = 0;
        for (Mesh::VertexHandle v : s.mesh.fv_range(fh)) {
          const auto& p = s.mesh.point(v);
          f.vertex[f.vertex_count++] = glm::vec3(p[0], p[1], p[2]);
        }
        const auto& n = s.mesh.normal(fh);
        f.normal = glm::vec3(n[0], n[1], n[2]);
        f.area = float(polygon_area(f.vertices()));
        f.material = s.face_material(fh);
        f.surface = si;
        f.face = static_cast<std::uint32_t>(fh.idx());
        f.keep_apart = s.has_keep_apart && s.mesh.property(s.keep_apart, fh) != 0;
        for (const glm::vec3& p : f.vertices()) sc.bounds_.extend(p);
        if (sc.materials_[f.material].emits()) ++sc.report_.emitting_faces;
        sc.faces_.push_back(f);
      }
    }
    if (sc.faces_.empty())
      throw InputError(source_, sc.report_.input_polygons == 0
                                    ? std::string("the scene has no faces")
                                    : "the scene has no faces left: all " +
                                          std::to_string(sc.report_.input_polygons) +
                                          " were degenerate");
    if (sc.report_.emitting_faces == 0)
      add_warning("the scene has no emitter (every radiosity will be zero)");
    if (!tick.report("overlaps", 0.0)) return std::nullopt;
    const std::vector<CoplanarOverlap> overlaps = coplanar_overlaps(sc.faces_);
    if (!tick.report("overlaps", 1.0)) return std::nullopt;
    sc.report_.coplanar_overlaps = overlaps.size();
    if (!overlaps.empty()) {
      const InputFace &a = sc.faces_[overlaps[0].a], &b = sc.faces_[overlaps[0].b];
      std::ostringstream w;
      w << overlaps.size() << " pair" << (overlaps.size() > 1 ? "s" : "")
        << " of faces overlap in one plane, facing the same way (the first: face " << a.face
        << " of '" << sc.surfaces_[a.surface].name << "' and face " << b.face << " of '"
        << sc.surfaces_[b.surface].name << "', sharing " << overlaps[0].area
        << " square units): the light falling there is counted on both";
      add_warning(w.str());
    }
    return std::move(scene_);
  }

 private:
  // add_mesh: the arrays checked, then kept (in double) until build() makes the faces.
  template <class Vec>
  std::uint32_t add(const BasicMeshInput<Vec>& in, std::span<const std::uint8_t> keep_apart = {}) {
    const std::string where = "mesh '" + in.name + "'";
    auto bad = [&](const std::string& what) { throw InputError(source_, where + ": " + what); };

    // The arrays' shapes first, so nothing below reads out of bounds.
    const std::size_t nv = in.positions.size();
    std::size_t nf = 0;
    if (in.face_sizes.empty()) {
      if (in.indices.size() % 3 != 0)
        bad(std::to_string(in.indices.size()) + " indices is not a whole number of triangles");
      nf = in.indices.size() / 3;
    } else {
      std::size_t total = 0;
      for (std::size_t f = 0; f < in.face_sizes.size(); ++f) {
        if (in.face_sizes[f] < 3)
          bad("face " + std::to_string(f) + " has " + std::to_string(in.face_sizes[f]) +
              " vertices (at least 3 are needed)");
        total += in.face_sizes[f];
      }
      if (total != in.indices.size())
        bad("face sizes add up to " + std::to_string(total) + " indices but " +
            std::to_string(in.indices.size()) + " are given");
      nf = in.face_sizes.size();
    }
    if (in.materials.size() != 1 && in.materials.size() != nf)
      bad(std::to_string(in.materials.size()) + " material indices for " + std::to_string(nf) +
          " faces (give one per face, or one for the whole mesh)");
    for (std::uint32_t m : in.materials)
      if (m >= scene_.materials_.size())
        bad("material index " + std::to_string(m) + " but the scene has " +
            std::to_string(scene_.materials_.size()) + " materials");
    if (!keep_apart.empty() && keep_apart.size() != nf)
      bad(std::to_string(keep_apart.size()) + " keep-apart flags for " + std::to_string(nf) +
          " faces (give one per face, or none)");
    if (!in.uv1.empty() && in.uv1.size() != nv)
      bad(std::to_string(in.uv1.size()) + " lightmap coordinates for " + std::to_string(nv) +
          " vertices");
    for (std::size_t i = 0; i < in.indices.size(); ++i)
      if (in.indices[i] >= nv)
        bad("index " + std::to_string(i) + " is " + std::to_string(in.indices[i]) +
            ", past the vertex count " + std::to_string(nv));
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec& p = in.positions[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        bad("vertex " + std::to_string(v) + " has a non-finite coordinate");
      // Beyond this, face areas and the scene's size could overflow float, and even a double
      // coordinate is known only to 128 units.
      if (std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) > max_coordinate)
        bad("vertex " + std::to_string(v) + " has a coordinate beyond ±1e18 scene units");
    }
    for (std::size_t v = 0; v < in.uv1.size(); ++v)
      if (!std::isfinite(in.uv1[v].x) || !std::isfinite(in.uv1[v].y))
        bad("lightmap coordinate " + std::to_string(v) + " is not finite");

    PendingMesh m;
    m.name = in.name;
    m.positions.assign(in.positions.begin(), in.positions.end());
    m.indices.assign(in.indices.begin(), in.indices.end());
    m.face_sizes.assign(in.face_sizes.begin(), in.face_sizes.end());
    m.materials.assign(in.materials.begin(), in.materials.end());
    m.uv1.assign(in.uv1.begin(), in.uv1.end());
    m.keep_apart.assign(keep_apart.begin(), keep_apart.end());
    m.warnings_before = scene_.report_.warnings.size();
    meshes_.push_back(std::move(m));
    return static_cast<std::uint32_t>(meshes_.size() - 1);
  }

  // build()'s progress: the input faces made so far, of `total`; reported when `done` passes
  // `next`, then every `next` more.
  struct FaceProgress {
    const ProgressCallback& callback;
    std::size_t total = 0, done = 0, next = 0, reported = 0;
    bool report(const char* phase, double share) const {
      if (!callback) return true;
      SolveProgress p;
      p.phase = phase;
      p.done = share;
      return callback(p);
    }
    bool add_one() {
      if (++done - reported < next) return true;
      reported = done;
      return report("faces", double(done) / double(total));
    }
  };

  // Makes mesh `in`'s faces (positions now float, from the origin) as its Surface; false when
  // the progress callback said to stop.
  bool make_surface(const MeshInput& in, std::span<const std::uint8_t> keep_apart,
                    FaceProgress& tick) {
    const std::string where = "mesh '" + in.name + "'";
    const std::size_t nv = in.positions.size();
    const std::size_t nf = in.face_sizes.empty() ? in.indices.size() / 3 : in.face_sizes.size();
    Surface s;
    s.name = in.name;
    s.mesh.add_property(s.material, "hrad:material");
    s.has_uv1 = !in.uv1.empty();
    if (s.has_uv1) s.mesh.add_property(s.uv1, "hrad:uv1");
    s.has_keep_apart = !keep_apart.empty();
    if (s.has_keep_apart) s.mesh.add_property(s.keep_apart, "hrad:keep_apart");
    // Mesh vertices are made on first use, so unused input vertices do not enter the scene.
    std::vector<Mesh::VertexHandle> vh(nv);
    auto vertex = [&](std::uint32_t i) {
      if (!vh[i].is_valid()) vh[i] = new_vertex(s, in, i);
      return vh[i];
    };

    std::size_t first = 0;
    std::vector<std::uint32_t> poly;
    std::vector<glm::vec3> pts;
    const std::size_t dropped_before = scene_.report_.degenerate_dropped;
    for (std::size_t f = 0; f < nf; ++f) {
      if (!tick.add_one()) return false;
      const std::size_t k = in.face_sizes.empty() ? 3 : in.face_sizes[f];
      const std::uint32_t material = in.materials.size() == 1 ? in.materials[0] : in.materials[f];
      const bool apart = !keep_apart.empty() && keep_apart[f] != 0;
      ++scene_.report_.input_polygons;
      // Repeated corners (the same index or position twice in a row) carry no area.
      poly.clear();
      for (std::size_t j = 0; j < k; ++j) {
        const std::uint32_t idx = in.indices[first + j];
        if (poly.empty() || in.positions[poly.back()] != in.positions[idx]) poly.push_back(idx);
      }
      while (poly.size() > 1 && in.positions[poly.front()] == in.positions[poly.back()])
        poly.pop_back();
      first += k;
      pts.clear();
      for (std::uint32_t idx : poly) pts.push_back(in.positions[idx]);
      if (degenerate(pts)) {
        ++scene_.report_.degenerate_dropped;
        continue;
      }
      const glm::dvec3 n = newell_normal(std::span<const glm::vec3>(pts));
      if (pts.size() == 3 || (pts.size() == 4 && keep_quad(pts, n))) {
        add_face(s, poly, material, apart, vertex);
        continue;
      }
      ++scene_.report_.triangulated;
      std::vector<std::array<std::uint32_t, 3>> tris;
      if (pts.size() == 4 && is_strictly_convex(std::span<const glm::vec3>(pts), n)) {
        // A convex non-planar quad: the shorter diagonal makes the flatter pair of triangles.
        if (glm::distance(pts[0], pts[2]) <= glm::distance(pts[1], pts[3]))
          tris = {{0, 1, 2}, {0, 2, 3}};
        else
          tris = {{0, 1, 3}, {1, 2, 3}};
      } else {
        tris = triangulate_polygon(std::span<const glm::vec3>(pts), n);
      }
      std::size_t backwards = 0;
      for (const auto& t : tris) {
        const std::vector<glm::vec3> tp = {pts[t[0]], pts[t[1]], pts[t[2]]};
        if (degenerate(tp)) continue;  // a straight corner of the polygon, not lost area
        // A polygon that crosses or touches itself has no consistent inside: the triangles that
        // face against its mean normal would be surfaces that are not in the input.
        if (glm::dot(newell_normal(std::span<const glm::vec3>(tp)), n) <= 0.0) {
          ++backwards;
          continue;
        }
        add_face(s, {poly[t[0]], poly[t[1]], poly[t[2]]}, material, apart, vertex);
      }
      if (backwards > 0) {
        ++scene_.report_.nonsimple;
        add_warning(where + ": face " + std::to_string(f) +
                    " is not a simple polygon (it crosses or touches itself); " +
                    std::to_string(backwards) + " of its triangles faced backwards and were dropped");
      }
    }
    const std::size_t dropped = scene_.report_.degenerate_dropped - dropped_before;
    if (dropped > 0)
      add_warning(where + ": dropped " + std::to_string(dropped) + " degenerate face" +
                  (dropped == 1 ? "" : "s") + " (zero area, or no net area)");
    scene_.surfaces_.push_back(std::move(s));
    return true;
  }

  // Degenerate: fewer than three corners, an area below the relative tolerance, or one too small
  // for a normal float (InputFace::area is a float, and the solver divides by it).
  bool degenerate(const std::vector<glm::vec3>& pts) const {
    if (pts.size() < 3) return true;
    const std::span<const glm::vec3> s(pts);
    const double l = longest_edge(s), a = polygon_area(s);
    return l == 0.0 || !(a > tol_.degenerate_area * l * l) ||
           !(a >= double(std::numeric_limits<float>::min()));
  }

  static constexpr float max_coordinate = 1e18f;

  bool keep_quad(const std::vector<glm::vec3>& q, const glm::dvec3& n) const {
    const std::span<const glm::vec3> s(q);
    const double diag = std::max(glm::distance(q[0], q[2]), glm::distance(q[1], q[3]));
    return planarity_deviation(s) <= tol_.planarity * diag && is_strictly_convex(s, n);
  }

  static Mesh::VertexHandle new_vertex(Surface& s, const MeshInput& in, std::uint32_t i) {
    const glm::vec3& p = in.positions[i];
    Mesh::VertexHandle v = s.mesh.add_vertex(Mesh::Point(p.x, p.y, p.z));
    if (s.has_uv1) s.mesh.property(s.uv1, v) = OpenMesh::Vec2f(in.uv1[i].x, in.uv1[i].y);
    return v;
  }

  template <class VertexOf>
  void add_face(Surface& s, const std::vector<std::uint32_t>& idx, std::uint32_t material,
                bool keep_apart, VertexOf& vertex_of) {
    std::vector<Mesh::VertexHandle> vs;
    for (std::uint32_t i : idx) vs.push_back(vertex_of(i));
    // OpenMesh refuses a face that would make an edge or vertex non-manifold (or that uses a
    // vertex twice); such a face gets copies of its vertices, which changes no geometry.
    Mesh::FaceHandle fh = unique(vs) ? add_face_quiet(s.mesh, vs) : Mesh::FaceHandle();
    if (!fh.is_valid()) {
      for (std::size_t j = 0; j < vs.size(); ++j) {
        const auto p = s.mesh.point(vs[j]);
        Mesh::VertexHandle c = s.mesh.add_vertex(p);
        if (s.has_uv1) s.mesh.property(s.uv1, c) = s.mesh.property(s.uv1, vs[j]);
        vs[j] = c;
      }
      fh = s.mesh.add_face(vs);
      ++scene_.report_.nonmanifold_detached;
    }
    HRAD_CHECK(fh.is_valid());
    s.mesh.property(s.material, fh) = material;
    if (s.has_keep_apart) s.mesh.property(s.keep_apart, fh) = keep_apart ? 1 : 0;
    std::vector<glm::vec3> pts;
    for (Mesh::VertexHandle v : vs) {
      const auto& p = s.mesh.point(v);
      pts.emplace_back(p[0], p[1], p[2]);
    }
    const glm::dvec3 n = glm::normalize(newell_normal(std::span<const glm::vec3>(pts)));
    s.mesh.set_normal(fh, Mesh::Normal(float(n.x), float(n.y), float(n.z)));
    if (vs.size() == 4) ++scene_.report_.quads; else ++scene_.report_.triangles;
  }

  static bool unique(const std::vector<Mesh::VertexHandle>& vs) {
    for (std::size_t a = 0; a < vs.size(); ++a)
      for (std::size_t b = a + 1; b < vs.size(); ++b)
        if (vs[a] == vs[b]) return false;
    return true;
  }

  // OpenMesh prints "PolyMeshT::add_face: complex edge" to its error log when it refuses a face;
  // we handle that case ourselves, so its log is silenced for the call.
  // The log is one global stream, so builders on several threads take turns at the switch.
  static Mesh::FaceHandle add_face_quiet(Mesh& m, const std::vector<Mesh::VertexHandle>& vs) {
    static std::mutex log_switch;
    const std::lock_guard<std::mutex> lock(log_switch);
    const bool was = ::omerr().is_enabled();
    ::omerr().disable();
    Mesh::FaceHandle fh = m.add_face(vs);
    if (was) ::omerr().enable();
    return fh;
  }

  // The origin from the corners the faces use (the unused input vertices do not enter the scene).
  glm::dvec3 automatic_origin() const {
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (const PendingMesh& m : meshes_)
      for (const std::uint32_t i : m.indices) {
        lo = glm::min(lo, m.positions[i]);
        hi = glm::max(hi, m.positions[i]);
      }
    return floating_origin(lo, hi);
  }

  // A mesh as add_mesh was given it (checked), its positions in the input's coordinates.
  struct PendingMesh {
    std::string name;
    std::vector<glm::dvec3> positions;
    std::vector<std::uint32_t> indices, face_sizes, materials;
    std::vector<glm::vec2> uv1;
    std::vector<std::uint8_t> keep_apart;
    std::size_t warnings_before = 0;  // how many warnings were added before it
  };
  struct PendingCamera {
    Camera camera;
    glm::dvec3 position;  // the input's coordinates
  };

  std::string source_;
  SceneTolerances tol_;
  Scene scene_;
  std::optional<glm::dvec3> origin_;
  std::vector<PendingMesh> meshes_;
  std::vector<PendingCamera> cameras_;
};

}  // namespace hrad
