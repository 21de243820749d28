/**
 * @file scene.h
 * @brief The simulated world: a specimen with its material and defects, and obstacles, loaded from
 *        the YAML files in config/scenes.  Shared by the RGBD camera, the 2-D lidar, the collision monitor and the
 *        ultrasonic emulator in snake_ut, so the schema is kept small; it is documented here in full.
 *
 * Units SI (m, kg, s); angles carry a _deg suffix (degrees in the file, radians in memory).
 * A pose is `{xyz: [x, y, z], rpy_deg: [roll, pitch, yaw]}`, URDF fixed-axis R = Rz(yaw) Ry(pitch) Rx(roll);
 * `rpy_deg` may be omitted (identity rotation).
 *
 * @code{.yaml}
 * scene:
 *   name: plate_behind_wall          # free text
 *   frame: odom                      # every pose below is in this frame (the robot base starts at its origin)
 *   chord_tolerance: 5.0e-5          # optional, m: largest gap between a curved surface and its tessellation
 *   specimen:
 *     name: welded_plate
 *     pose: {xyz: [1.80, 0, 1.0], rpy_deg: [90, 0, 90]}   # specimen frame in `frame`
 *     shape: plate                   # plate | pipe
 *     # plate: origin at the centre of the front (scanning) face, x along the weld, z INTO the material;
 *     #        the solid is |x| <= length/2, |y| <= width/2, 0 <= z <= thickness (back wall at z = thickness).
 *     plate: {length: 0.300, width: 0.200, thickness: 0.020}
 *     # pipe:  origin on the pipe axis at the weld centre plane, x along the axis; the solid is |x| <= length/2,
 *     #        inner radius <= sqrt(y^2 + z^2) <= outer radius.
 *     # pipe: {outer_diameter: 0.168, wall_thickness: 0.011, length: 0.800}
 *     # optional weld cap.  plate: a butt weld along x at y = 0, the cap a circular segment standing cap_height
 *     # proud of the front face (z < 0) over cap_width.  pipe: a girth weld at x = 0, the cap a ring cap_width
 *     # wide and cap_height proud of the outer surface.
 *     weld: {cap_width: 0.014, cap_height: 0.0025}
 *     material: {name: steel, c_l: 5900, c_s: 3230, density: 7850,
 *                attenuation: 2.3,              # amplitude attenuation, Np/m, at reference_frequency
 *                reference_frequency: 5.0e6,    # Hz
 *                attenuation_exponent: 1.0}     # optional (default 1): alpha(f) = attenuation (f/f_ref)^exponent
 *     defects:                       # optional; in the specimen frame; each must lie inside the specimen's solid
 *       # side-drilled hole: position = midpoint of its axis, axis = unit direction, length along it
 *       - {id: sdh_1, type: side_drilled_hole, position: [0, 0, 0.010], axis: [1, 0, 0], diameter: 0.002,
 *          length: 0.040}
 *       # flat-bottom hole: position = centre of the flat bottom, axis = from the bottom towards the surface it
 *       # was drilled from, length = drilled depth (bottom to that surface)
 *       - {id: fbh_1, type: flat_bottom_hole, position: [0, 0.05, 0.012], axis: [0, 0, 1], diameter: 0.002,
 *          length: 0.008}
 *       # notch (rectangular slot): position = centre of its foot on the surface it breaks, axis = direction it
 *       # grows into the material (height), length_axis = along the slot (perpendicular to axis)
 *       - {id: notch_1, type: notch, position: [0, 0, 0.020], axis: [0, 0, -1], length_axis: [1, 0, 0],
 *          length: 0.020, height: 0.002, width: 0.0003}
 *   obstacles:                       # optional; each with a unique name, type, pose (in `frame`), the type's keys
 *     - {name: floor, type: plane, pose: {xyz: [0, 0, 0]}, size: [6, 6]}            # x-y rectangle, normal +z
 *     - {name: wall, type: wall_with_hole, pose: {...}, size: [1.2, 1.6, 0.02],     # width x, height y, thick z
 *        hole_diameter: 0.150, hole_center: [0, 0.245]}           # through hole along z; hole_center optional
 *     - {name: post, type: box, pose: {...}, size: [0.06, 0.06, 1.0]}                # centred
 *     - {name: rod, type: cylinder, pose: {...}, radius: 0.02, length: 0.5}          # along z, centred
 *     - {name: ring, type: tube, pose: {...}, outer_radius: 0.1, inner_radius: 0.09, length: 0.05}
 *     - {name: ball, type: sphere, pose: {...}, radius: 0.05}
 *     - {name: part, type: mesh, pose: {...}, file: part.stl, scale: [0.001, 0.001, 0.001]}
 *   # mesh: any format assimp reads, the path relative to the scene file; scale optional (default 1).
 *   # plane: the camera sees both sides; the collision monitor treats it as a 20 mm slab on its -z side.
 *   # every obstacle may add  color: [r, g, b, a]  (0..1, for rviz) and  collision: false  (camera only).
 * @endcode
 */
#ifndef SNAKE_WORLD_SCENE_H
#define SNAKE_WORLD_SCENE_H

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "snake_world/errors.h"
#include "snake_world/mesh.h"

namespace snake_world {

using Pose = Eigen::Isometry3d;

/// @brief Kinds of scene primitives (see the file comment for their frames and keys).
enum class ShapeType { kBox, kCylinder, kTube, kSphere, kPlane, kWallWithHole, kMesh };

/// @brief Name of a shape type as written in the scene file ("box", "wall_with_hole", ...).
std::string toString(ShapeType type);

/// @brief One primitive in its own frame; only the fields of its type are meaningful.
struct Shape {
  ShapeType type = ShapeType::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();         ///< box: full extents; plane: x, y (z unused); wall: w, h, t
  double radius = 0.0;                                    ///< cylinder, sphere; tube: outer radius
  double inner_radius = 0.0;                              ///< tube
  double length = 0.0;                                    ///< cylinder, tube: along z
  double hole_radius = 0.0;                               ///< wall_with_hole
  Eigen::Vector2d hole_center = Eigen::Vector2d::Zero();  ///< wall_with_hole, in the wall's x-y plane
  std::string mesh_file;                                  ///< mesh: resolved path
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();   ///< mesh: scale applied on import
  std::shared_ptr<const TriangleMesh> mesh;               ///< mesh: the imported triangles (in the shape frame)
};

/// @brief Role of an object in the scene.
enum class ObjectRole { kObstacle, kSpecimen, kWeld };

/// @brief A placed primitive.
struct SceneObject {
  std::string name;                                             ///< unique within the scene
  ObjectRole role = ObjectRole::kObstacle;                      ///< obstacle, specimen body or weld cap
  Shape shape;                                                  ///< geometry in the object frame
  Pose pose = Pose::Identity();                                 ///< object frame in the scene frame
  Eigen::Vector4d color = Eigen::Vector4d(0.6, 0.6, 0.6, 1.0);  ///< rgba for rviz
  bool collision = true;                                        ///< checked by the collision monitor
};

/// @brief Acoustic and mechanical properties of the specimen (isotropic).
struct Material {
  std::string name = "steel";         ///< free text
  double c_l = 5900.0;                ///< longitudinal velocity, m/s
  double c_s = 3230.0;                ///< shear velocity, m/s (< c_l)
  double density = 7850.0;            ///< kg/m^3
  double attenuation = 0.0;           ///< amplitude attenuation at reference_frequency, Np/m (>= 0)
  double reference_frequency = 5e6;   ///< Hz
  double attenuation_exponent = 1.0;  ///< alpha(f) = attenuation * (f / reference_frequency)^exponent
};

/// @brief Specimen kinds.
enum class SpecimenShape { kPlate, kPipe };

/// @brief Defect kinds.
enum class DefectType { kSideDrilledHole, kFlatBottomHole, kNotch };

/// @brief Name of a defect type as written in the scene file.
std::string toString(DefectType type);

/// @brief A reflector inside the specimen, in the specimen frame (see the file comment for each type).
struct Defect {
  std::string id;                                          ///< unique within the specimen
  DefectType type = DefectType::kSideDrilledHole;          ///< kind
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< SDH: axis midpoint; FBH: bottom centre; notch: foot
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();         ///< unit; SDH axis, FBH drilling axis, notch height dir
  Eigen::Vector3d length_axis = Eigen::Vector3d::UnitY();  ///< notch only: unit, along the slot
  double diameter = 0.0;                                   ///< SDH, FBH, m
  double length = 0.0;                                     ///< SDH length, FBH depth, notch length, m
  double height = 0.0;                                     ///< notch height (into the material), m
  double width = 0.0;                                      ///< notch opening, m
};

/// @brief Optional weld cap (see the file comment).
struct Weld {
  bool present = false;     ///< false when the scene has no `weld` key
  double cap_width = 0.0;   ///< m
  double cap_height = 0.0;  ///< m, how far the cap stands proud of the surface
};

/// @brief The inspected part.
struct Specimen {
  std::string name;                             ///< free text
  SpecimenShape shape = SpecimenShape::kPlate;  ///< plate or pipe
  Pose pose = Pose::Identity();                 ///< specimen frame in the scene frame
  double length = 0.0;                          ///< plate: along x; pipe: along the axis (x), m
  double width = 0.0;                           ///< plate only: along y, m
  double thickness = 0.0;                       ///< plate thickness or pipe wall thickness, m
  double outer_diameter = 0.0;                  ///< pipe only, m
  Weld weld;                                    ///< weld cap
  Material material;                            ///< material
  std::vector<Defect> defects;                  ///< reflectors

  /**
   * @brief True if @p p (specimen frame) lies in the specimen's solid (weld cap excluded), within @p tolerance.
   * @param p point, m  @param tolerance m
   */
  bool contains(const Eigen::Vector3d& p, double tolerance = 1e-9) const;
};

/// @brief A whole scene file.
struct Scene {
  std::string name;                    ///< free text
  std::string frame = "odom";          ///< frame of every pose
  double chord_tolerance = 5e-5;       ///< m, tessellation accuracy of curved surfaces
  Specimen specimen;                   ///< the inspected part
  std::vector<SceneObject> obstacles;  ///< everything else

  /**
   * @brief Every solid of the scene, in the scene frame: the specimen body, its weld cap (if any), then the
   *        obstacles.  Names are unique ("<specimen name>" and "<specimen name>/weld_cap" for the specimen).
   */
  std::vector<SceneObject> objects() const;
};

/**
 * @brief Loads and validates a scene file; mesh files are imported (relative to the scene file's directory).
 * @param path file path
 * @throws snake_common::OptionsError naming the file and the dotted key path ("scene.obstacles[2].hole_diameter")
 *         on a missing, malformed, out-of-range or unknown key (kind kFile, no key path, when the file cannot be
 *         read or parsed)
 */
Scene loadScene(const std::string& path);

/**
 * @brief Parses and validates a scene from YAML text.
 * @param yaml_text the document
 * @param base_dir directory that relative mesh paths are resolved against
 * @param source names the text in errors
 * @throws snake_common::OptionsError as loadScene()
 */
Scene parseScene(const std::string& yaml_text, const std::string& base_dir = ".",
                 const std::string& source = "<string>");

/**
 * @brief Triangle mesh of a shape in its own frame (a plane becomes its rectangle).
 * @param shape the primitive  @param chord_tolerance m, for curved surfaces
 */
TriangleMesh tessellate(const Shape& shape, double chord_tolerance);

}  // namespace snake_world

#endif  // SNAKE_WORLD_SCENE_H
