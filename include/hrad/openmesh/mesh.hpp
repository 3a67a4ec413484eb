// The OpenMesh mesh type that holds one surface of a scene.
#pragma once

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

namespace hrad {

/// Mesh traits: float points and face normals (set from each face's Newell normal when the scene
/// is built, so one-sided faces keep the winding the input gave).
struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3f;
  using Normal = OpenMesh::Vec3f;
  FaceAttributes(OpenMesh::Attributes::Normal);
};

/// A polygon mesh of quads and triangles.
using Mesh = OpenMesh::PolyMesh_ArrayKernelT<MeshTraits>;

}  // namespace hrad
