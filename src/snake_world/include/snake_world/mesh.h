/**
 * @file mesh.h
 * @brief Triangle meshes: the one surface representation the camera (Embree), the collision monitor (FCL)
 *        and the rviz markers share, tessellated from the scene primitives or imported with assimp.
 */
#ifndef SNAKE_WORLD_MESH_H
#define SNAKE_WORLD_MESH_H

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace snake_world {

/// @brief An indexed triangle list; coordinates in metres, counter-clockwise winding seen from outside.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;   ///< vertex positions
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices, three per triangle

  /// @brief Appends @p other (indices are shifted).
  void append(const TriangleMesh& other);
  /// @brief Applies @p pose to every vertex in place.
  void transform(const Eigen::Isometry3d& pose);
  /// @brief Axis-aligned bounds; returns false for an empty mesh.
  bool bounds(Eigen::Vector3d* lower, Eigen::Vector3d* upper) const;
  /// @brief Enclosed volume by the divergence theorem, m^3: positive for a closed, outward-wound surface (also
  ///        with T-junctions, which this library's wall mesh has).
  double volume() const;
  /// @brief Total surface area, m^2.
  double area() const;
};

/**
 * @brief Number of segments of a circle of @p radius whose inscribed polygon deviates at most @p chord_tolerance.
 * @param radius m (> 0)
 * @param chord_tolerance m (> 0), largest sagitta between the polygon and the circle
 * @return at least 8 segments, at most 4096
 */
int circleSegments(double radius, double chord_tolerance);

/**
 * @brief Closed box centred at the origin.
 * @param size full extents along x, y, z, m
 */
TriangleMesh boxMesh(const Eigen::Vector3d& size);

/**
 * @brief Closed cylinder along z, centred at the origin.
 * @param radius m  @param length m  @param chord_tolerance m (see circleSegments())
 */
TriangleMesh cylinderMesh(double radius, double length, double chord_tolerance);

/**
 * @brief Closed tube (hollow cylinder) along z, centred at the origin: outer and inner walls and two annular ends.
 * @param outer_radius m  @param inner_radius m (< outer_radius)  @param length m  @param chord_tolerance m
 */
TriangleMesh tubeMesh(double outer_radius, double inner_radius, double length, double chord_tolerance);

/**
 * @brief UV sphere centred at the origin (the camera intersects spheres analytically; this is for FCL-free users
 *        such as markers and area checks).
 * @param radius m  @param chord_tolerance m
 */
TriangleMesh sphereMesh(double radius, double chord_tolerance);

/**
 * @brief Rectangle in the x-y plane (normal +z), centred at the origin.
 * @param size_x m  @param size_y m
 */
TriangleMesh planeMesh(double size_x, double size_y);

/**
 * @brief Slab |x| <= w/2, |y| <= h/2, |z| <= t/2 with a through hole along z.
 * @param width w, m  @param height h, m  @param thickness t, m
 * @param hole_radius m  @param hole_center hole axis position in the x-y plane, m (the hole lies inside the slab)
 * @param chord_tolerance m
 */
TriangleMesh wallWithHoleMesh(double width, double height, double thickness, double hole_radius,
                              const Eigen::Vector2d& hole_center, double chord_tolerance);

/**
 * @brief Imports every triangle of a mesh file (STL, OBJ, PLY, DAE, ... as assimp reads) with node transforms.
 * @param path file path
 * @param scale per-axis scale applied to the file's coordinates (files in mm use 0.001)
 * @throws WorldError when assimp cannot read the file or it holds no triangle
 */
TriangleMesh loadMeshFile(const std::string& path, const Eigen::Vector3d& scale);

}  // namespace snake_world

#endif  // SNAKE_WORLD_MESH_H
