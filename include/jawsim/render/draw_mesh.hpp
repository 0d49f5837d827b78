#pragma once
/// \file draw_mesh.hpp
/// What the renderer draws: views of triangle meshes owned by the caller, each with a
/// pose, a colour and a style. Scene-agnostic (no skin, no jaw here).

#include "jawsim/lattice/body.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace jawsim::render {

/// How a mesh is drawn. Draw order within a frame is: opaque meshes, then wireframes,
/// then translucent meshes (farthest mesh first, and within each mesh its triangles
/// sorted back to front by centroid depth, depth writes off): the usual approximation
/// of order-independent transparency that is exact for non-intersecting triangles.
enum class MeshStyle {
  kOpaque,       ///< shaded, depth-tested, writes depth
  kTranslucent,  ///< alpha-blended with alpha = colour.w(), two-sided
  kWireframe,    ///< every unique triangle edge as a 1-pixel GL_LINE, unlit (core profile
                 ///< has no glPolygonMode(GL_LINE) fallback worth relying on)
};

/// A non-owning view of one mesh: the arrays must outlive the render() call.
struct DrawMesh {
  const double* positions = nullptr;  ///< p_MV: x, y, z per vertex, mesh frame M, m
  int vertex_count = 0;
  const std::array<int, 3>* triangles = nullptr;  ///< counter-clockwise seen from outside
  int triangle_count = 0;
  /// RGB in [0, 1] (written to the sRGB image as is) and alpha, used by kTranslucent.
  Eigen::Vector4f colour = Eigen::Vector4f(0.8f, 0.8f, 0.8f, 1.0f);
  /// Optional RGB per vertex (vertex_count entries), replaces colour's RGB; null = none.
  const Eigen::Vector3f* vertex_colours = nullptr;
  /// Optional scalar field per vertex (vertex_count entries) that blends in mix_colour
  /// per fragment: the field is interpolated across each triangle and the fragment takes
  /// mix(mix_colour, its colour, smoothstep(mix_edges[0], mix_edges[1], field)). A colour
  /// boundary so drawn follows the field's isoline through the triangles; blending
  /// per-vertex colours instead steps along the triangles' edges wherever the
  /// transition is narrower than a triangle (the lips' border did). null = none.
  const float* vertex_mix_field = nullptr;
  Eigen::Vector3f mix_colour = Eigen::Vector3f::Zero();
  Eigen::Vector2f mix_edges = Eigen::Vector2f(0.0f, 1.0f);  ///< edges[0] < edges[1]
  Iso3 X_WM = Iso3::Identity();  ///< pose of the mesh frame M in the world W
  MeshStyle style = MeshStyle::kOpaque;
  /// false: the flat colour without lighting (masks and silhouette tests).
  bool shaded = true;
  /// Skin shading (gl_scene.cpp): wrapped diffuse light with a warm scatter tint at
  /// the terminator, a soft sheen, and back faces (the inside of the skin, seen through
  /// the open mouth) as a dark mouth cavity instead of lit. Only for shaded meshes.
  bool skin = false;
  /// A wet surface (the eyes): a small, bright highlight of the key and the fill light
  /// on top of the plain diffuse term (gl_scene.cpp). Only for shaded, non-skin meshes.
  bool glossy = false;
};

/// View of a vertex list (Vec3 is 3 packed doubles) and its triangles.
DrawMesh mesh_view(const std::vector<Vec3>& vertices,
                   const std::vector<std::array<int, 3>>& triangles);
/// View of stacked coordinates (3 per vertex, e.g. SkinState::x_W) and triangles.
DrawMesh mesh_view(const Eigen::VectorXd& xyz, const std::vector<std::array<int, 3>>& triangles);
// A view of a temporary would dangle as soon as the statement ends.
DrawMesh mesh_view(std::vector<Vec3>&&, const std::vector<std::array<int, 3>>&) = delete;
DrawMesh mesh_view(const std::vector<Vec3>&, std::vector<std::array<int, 3>>&&) = delete;
DrawMesh mesh_view(std::vector<Vec3>&&, std::vector<std::array<int, 3>>&&) = delete;
DrawMesh mesh_view(Eigen::VectorXd&&, const std::vector<std::array<int, 3>>&) = delete;
DrawMesh mesh_view(const Eigen::VectorXd&, std::vector<std::array<int, 3>>&&) = delete;
DrawMesh mesh_view(Eigen::VectorXd&&, std::vector<std::array<int, 3>>&&) = delete;

/// Area-weighted vertex normals of a mesh view, into n_M (resized; unit, or zero for a
/// vertex in no triangle): n_i = unit(sum over triangles at i of (b - a) x (c - a)), the
/// cross product being twice the triangle's area times its normal, so bigger triangles
/// weigh more. Throws std::invalid_argument on an index out of range.
void area_weighted_normals(const DrawMesh& mesh, std::vector<Eigen::Vector3f>& n_M);

/// Unique undirected edges (a < b) of a mesh view, sorted, into edges (resized).
void unique_edges(const DrawMesh& mesh, std::vector<std::array<int, 2>>& edges);

}  // namespace jawsim::render
