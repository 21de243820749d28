#include "snake_world/scene.h"

#include <cmath>
#include <set>

#include <snake_common/options.h>

#include "snake_kinematics/arm_model.h"

namespace snake_world {

std::string toString(ShapeType type) {
  switch (type) {
    case ShapeType::kBox: return "box";
    case ShapeType::kCylinder: return "cylinder";
    case ShapeType::kTube: return "tube";
    case ShapeType::kSphere: return "sphere";
    case ShapeType::kPlane: return "plane";
    case ShapeType::kWallWithHole: return "wall_with_hole";
    case ShapeType::kMesh: return "mesh";
  }
  return "unknown";
}

std::string toString(DefectType type) {
  switch (type) {
    case DefectType::kSideDrilledHole: return "side_drilled_hole";
    case DefectType::kFlatBottomHole: return "flat_bottom_hole";
    case DefectType::kNotch: return "notch";
  }
  return "unknown";
}

bool Specimen::contains(const Eigen::Vector3d& p, double tolerance) const {
  if (std::abs(p.x()) > 0.5 * length + tolerance) return false;
  if (shape == SpecimenShape::kPlate) {
    return std::abs(p.y()) <= 0.5 * width + tolerance && p.z() >= -tolerance && p.z() <= thickness + tolerance;
  }
  const double r = std::hypot(p.y(), p.z());
  const double r_out = 0.5 * outer_diameter;
  return r <= r_out + tolerance && r >= r_out - thickness - tolerance;
}

namespace {

using snake_common::OptionsErrorKind;
using snake_common::OptionsReader;

Eigen::VectorXd vector(const OptionsReader& r, const std::string& key, int n) {
  const std::vector<double> v = r.getFiniteList(key, n);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

Eigen::VectorXd positiveVector(const OptionsReader& r, const std::string& key, int n) {
  const Eigen::VectorXd v = vector(r, key, n);
  if (!(v.minCoeff() > 0.0)) r.fail(key, "every entry must be > 0");
  return v;
}

/// Any non-zero vector, normalised.
Eigen::Vector3d unitVector3(const OptionsReader& r, const std::string& key) {
  const Eigen::Vector3d v = vector(r, key, 3);
  if (!(v.norm() > 1e-12)) r.fail(key, "must be a non-zero direction");
  return v.normalized();
}

Eigen::Vector4d unitInterval4(const OptionsReader& r, const std::string& key) {
  const Eigen::Vector4d v = vector(r, key, 4);
  if (v.minCoeff() < 0.0 || v.maxCoeff() > 1.0) r.fail(key, "every entry must lie in [0, 1]");
  return v;
}

Pose pose(const OptionsReader& r, const std::string& key) {
  return snake_kinematics::readOrigin(r, key, /*rpy_optional=*/true);
}

Shape readShape(const OptionsReader& r, const std::string& base_dir) {
  Shape s;
  s.type = r.getChoice<ShapeType>("type", {{"box", ShapeType::kBox},
                                           {"cylinder", ShapeType::kCylinder},
                                           {"tube", ShapeType::kTube},
                                           {"sphere", ShapeType::kSphere},
                                           {"plane", ShapeType::kPlane},
                                           {"wall_with_hole", ShapeType::kWallWithHole},
                                           {"mesh", ShapeType::kMesh}});
  switch (s.type) {
    case ShapeType::kBox: s.size = positiveVector(r, "size", 3); break;
    case ShapeType::kCylinder:
      s.radius = r.getPositive("radius");
      s.length = r.getPositive("length");
      break;
    case ShapeType::kTube:
      s.radius = r.getPositive("outer_radius");
      s.inner_radius = r.getPositive("inner_radius");
      if (s.inner_radius >= s.radius) r.fail("inner_radius", "must be < outer_radius");
      s.length = r.getPositive("length");
      break;
    case ShapeType::kSphere: s.radius = r.getPositive("radius"); break;
    case ShapeType::kPlane: {
      const Eigen::Vector2d size = positiveVector(r, "size", 2);
      s.size = Eigen::Vector3d(size.x(), size.y(), 0.0);
      break;
    }
    case ShapeType::kWallWithHole:
      s.size = positiveVector(r, "size", 3);
      s.hole_radius = 0.5 * r.getPositive("hole_diameter");
      s.hole_center = r.has("hole_center") ? Eigen::Vector2d(vector(r, "hole_center", 2)) : Eigen::Vector2d::Zero();
      r.ignore("hole_center");
      if (std::abs(s.hole_center.x()) + s.hole_radius >= 0.5 * s.size.x() ||
          std::abs(s.hole_center.y()) + s.hole_radius >= 0.5 * s.size.y()) {
        r.fail("hole_center", "the hole must lie inside the wall (size / 2 minus the hole radius)");
      }
      break;
    case ShapeType::kMesh: {
      const std::string file = r.getNonEmpty("file");
      s.mesh_file = file[0] == '/' ? file : base_dir + "/" + file;
      s.mesh_scale = r.has("scale") ? Eigen::Vector3d(positiveVector(r, "scale", 3)) : Eigen::Vector3d::Ones();
      r.ignore("scale");
      try {
        s.mesh = std::make_shared<const TriangleMesh>(loadMeshFile(s.mesh_file, s.mesh_scale));
      } catch (const WorldError& e) {
        r.fail("file", e.what(), OptionsErrorKind::kInvalid);
      }
      break;
    }
  }
  return s;
}

Material readMaterial(const OptionsReader& r) {
  Material m;
  m.name = r.getNonEmpty("name");
  m.c_l = r.getPositive("c_l");
  m.c_s = r.getPositive("c_s");
  if (m.c_s >= m.c_l) r.fail("c_s", "must be < c_l");
  m.density = r.getPositive("density");
  m.attenuation = r.getNonNegative("attenuation");
  m.reference_frequency = r.getPositive("reference_frequency");
  m.attenuation_exponent = r.has("attenuation_exponent") ? r.getNonNegative("attenuation_exponent") : 1.0;
  r.ignore("attenuation_exponent");
  return m;
}

Defect readDefect(const OptionsReader& r, const Specimen& specimen) {
  Defect d;
  d.id = r.getNonEmpty("id");
  d.type = r.getChoice<DefectType>("type", {{"side_drilled_hole", DefectType::kSideDrilledHole},
                                            {"flat_bottom_hole", DefectType::kFlatBottomHole},
                                            {"notch", DefectType::kNotch}});
  d.position = vector(r, "position", 3);
  d.axis = unitVector3(r, "axis");
  std::vector<Eigen::Vector3d> extremes;
  if (d.type == DefectType::kNotch) {
    d.length_axis = unitVector3(r, "length_axis");
    if (std::abs(d.length_axis.dot(d.axis)) > 1e-6) r.fail("length_axis", "must be perpendicular to axis");
    d.length = r.getPositive("length");
    d.height = r.getPositive("height");
    d.width = r.getPositive("width");
    for (double s : {-0.5, 0.5}) {
      extremes.push_back(d.position + s * d.length * d.length_axis);
      extremes.push_back(d.position + s * d.length * d.length_axis + d.height * d.axis);
    }
  } else {
    d.diameter = r.getPositive("diameter");
    d.length = r.getPositive("length");
    if (d.type == DefectType::kSideDrilledHole) {
      extremes = {d.position - 0.5 * d.length * d.axis, d.position + 0.5 * d.length * d.axis};
    } else {
      extremes = {d.position, d.position + d.length * d.axis};
    }
  }
  for (const Eigen::Vector3d& p : extremes) {
    if (!specimen.contains(p, 1e-9)) r.fail("position", "the defect reaches outside the specimen's solid");
  }
  return d;
}

Specimen readSpecimen(const OptionsReader& r) {
  Specimen s;
  s.name = r.getNonEmpty("name");
  s.pose = pose(r, "pose");
  s.shape = r.getChoice<SpecimenShape>("shape", {{"plate", SpecimenShape::kPlate}, {"pipe", SpecimenShape::kPipe}});
  if (s.shape == SpecimenShape::kPlate) {
    const OptionsReader p = r.map("plate");
    s.length = p.getPositive("length");
    s.width = p.getPositive("width");
    s.thickness = p.getPositive("thickness");
  } else {
    const OptionsReader p = r.map("pipe");
    s.outer_diameter = p.getPositive("outer_diameter");
    s.thickness = p.getPositive("wall_thickness");
    if (2.0 * s.thickness >= s.outer_diameter) p.fail("wall_thickness", "must be < outer_diameter / 2");
    s.length = p.getPositive("length");
  }
  if (r.has("weld")) {
    const OptionsReader w = r.map("weld");
    s.weld.present = true;
    s.weld.cap_width = w.getPositive("cap_width");
    s.weld.cap_height = w.getPositive("cap_height");
    const double limit = s.shape == SpecimenShape::kPlate ? s.width : s.length;
    if (s.weld.cap_width >= limit) w.fail("cap_width", "must be smaller than the specimen across the weld");
  }
  r.ignore("weld");
  s.material = readMaterial(r.map("material"));
  if (r.has("defects")) {
    std::set<std::string> ids;
    for (const OptionsReader& d : r.mapList("defects")) {
      s.defects.push_back(readDefect(d, s));
      if (!ids.insert(s.defects.back().id).second) {
        d.fail("id", "duplicate defect id '" + s.defects.back().id + "'", OptionsErrorKind::kInvalid);
      }
    }
  }
  r.ignore("defects");
  return s;
}

SceneObject readObstacle(const OptionsReader& r, const std::string& base_dir) {
  SceneObject o;
  o.name = r.getNonEmpty("name");
  o.shape = readShape(r, base_dir);
  o.pose = pose(r, "pose");
  if (r.has("color")) o.color = unitInterval4(r, "color");
  o.collision = r.get<bool>("collision", true);
  r.ignore("color");
  return o;
}

Scene readScene(const OptionsReader& r, const std::string& base_dir) {
  Scene scene;
  scene.name = r.getNonEmpty("name");
  scene.frame = r.getNonEmpty("frame");
  if (r.has("chord_tolerance")) scene.chord_tolerance = r.getPositive("chord_tolerance");
  r.ignore("chord_tolerance");
  scene.specimen = readSpecimen(r.map("specimen"));
  std::set<std::string> names{scene.specimen.name, scene.specimen.name + "/weld_cap"};
  if (r.has("obstacles")) {
    for (const OptionsReader& o : r.mapList("obstacles")) {
      scene.obstacles.push_back(readObstacle(o, base_dir));
      if (!names.insert(scene.obstacles.back().name).second) {
        o.fail("name", "duplicate object name '" + scene.obstacles.back().name + "'", OptionsErrorKind::kInvalid);
      }
    }
  }
  r.ignore("obstacles");
  return scene;
}

}  // namespace

std::vector<SceneObject> Scene::objects() const {
  std::vector<SceneObject> out;
  const Specimen& s = specimen;
  SceneObject body;
  body.name = s.name;
  body.role = ObjectRole::kSpecimen;
  body.color = Eigen::Vector4d(0.55, 0.57, 0.6, 1.0);
  SceneObject cap;
  cap.name = s.name + "/weld_cap";
  cap.role = ObjectRole::kWeld;
  cap.color = Eigen::Vector4d(0.35, 0.3, 0.25, 1.0);
  if (s.shape == SpecimenShape::kPlate) {
    body.shape.type = ShapeType::kBox;
    body.shape.size = Eigen::Vector3d(s.length, s.width, s.thickness);
    body.pose = s.pose * Eigen::Translation3d(0.0, 0.0, 0.5 * s.thickness);
    // The cap is the part of a cylinder along x that stands out of the front face: chord cap_width, height
    // cap_height; the rest of the cylinder lies inside the plate.
    const double w = s.weld.cap_width, h = s.weld.cap_height;
    cap.shape.type = ShapeType::kCylinder;
    cap.shape.radius = (0.25 * w * w + h * h) / (2.0 * h);
    cap.shape.length = s.length;
    cap.pose = s.pose * Eigen::Translation3d(0.0, 0.0, cap.shape.radius - h) *
               Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitY());
  } else {
    const double r_out = 0.5 * s.outer_diameter;
    body.shape.type = ShapeType::kTube;
    body.shape.radius = r_out;
    body.shape.inner_radius = r_out - s.thickness;
    body.shape.length = s.length;
    body.pose = s.pose * Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitY());
    cap.shape.type = ShapeType::kTube;
    cap.shape.radius = r_out + s.weld.cap_height;
    cap.shape.inner_radius = r_out - 0.5 * s.thickness;  // overlaps the pipe wall so the two solids join
    cap.shape.length = s.weld.cap_width;
    cap.pose = body.pose;
  }
  out.push_back(body);
  if (s.weld.present) out.push_back(cap);
  out.insert(out.end(), obstacles.begin(), obstacles.end());
  return out;
}

TriangleMesh tessellate(const Shape& shape, double chord_tolerance) {
  switch (shape.type) {
    case ShapeType::kBox: return boxMesh(shape.size);
    case ShapeType::kCylinder: return cylinderMesh(shape.radius, shape.length, chord_tolerance);
    case ShapeType::kTube: return tubeMesh(shape.radius, shape.inner_radius, shape.length, chord_tolerance);
    case ShapeType::kSphere: return sphereMesh(shape.radius, chord_tolerance);
    case ShapeType::kPlane: return planeMesh(shape.size.x(), shape.size.y());
    case ShapeType::kWallWithHole:
      return wallWithHoleMesh(shape.size.x(), shape.size.y(), shape.size.z(), shape.hole_radius, shape.hole_center,
                              chord_tolerance);
    case ShapeType::kMesh: return shape.mesh ? *shape.mesh : TriangleMesh();
  }
  return TriangleMesh();
}

namespace {
Scene readDocument(const OptionsReader& root, const std::string& base_dir) {
  const Scene scene = readScene(root.map("scene"), base_dir);
  // Every reader of a scene file (camera, collision monitor, instrument emulator) reads it through here, so a key
  // this reader does not take is a mistake, beside `scene` as well as in it.
  root.finish();
  return scene;
}
}  // namespace

Scene parseScene(const std::string& yaml_text, const std::string& base_dir, const std::string& source) {
  return readDocument(OptionsReader::fromString(yaml_text, source), base_dir);
}

Scene loadScene(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return readDocument(OptionsReader::fromFile(path), dir);
}

}  // namespace snake_world
