#include "snake_world/scene.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "yaml_reader.h"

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

using yaml_reader::Reader;

Shape readShape(const Reader& r, const std::string& base_dir) {
  Shape s;
  const std::string type = r.string("type");
  if (type == "box") {
    s.type = ShapeType::kBox;
    s.size = r.positiveVector3("size");
  } else if (type == "cylinder") {
    s.type = ShapeType::kCylinder;
    s.radius = r.positive("radius");
    s.length = r.positive("length");
  } else if (type == "tube") {
    s.type = ShapeType::kTube;
    s.radius = r.positive("outer_radius");
    s.inner_radius = r.positive("inner_radius");
    if (s.inner_radius >= s.radius) r.fail("inner_radius", "must be < outer_radius");
    s.length = r.positive("length");
  } else if (type == "sphere") {
    s.type = ShapeType::kSphere;
    s.radius = r.positive("radius");
  } else if (type == "plane") {
    s.type = ShapeType::kPlane;
    const Eigen::Vector2d size = r.positiveVector2("size");
    s.size = Eigen::Vector3d(size.x(), size.y(), 0.0);
  } else if (type == "wall_with_hole") {
    s.type = ShapeType::kWallWithHole;
    s.size = r.positiveVector3("size");
    s.hole_radius = 0.5 * r.positive("hole_diameter");
    s.hole_center = r.has("hole_center") ? r.vector2("hole_center") : Eigen::Vector2d::Zero();
    if (std::abs(s.hole_center.x()) + s.hole_radius >= 0.5 * s.size.x() ||
        std::abs(s.hole_center.y()) + s.hole_radius >= 0.5 * s.size.y()) {
      r.fail("hole_center", "the hole must lie inside the wall (size / 2 minus the hole radius)");
    }
  } else if (type == "mesh") {
    s.type = ShapeType::kMesh;
    const std::string file = r.string("file");
    s.mesh_file = (!file.empty() && file[0] == '/') ? file : base_dir + "/" + file;
    s.mesh_scale = r.has("scale") ? r.positiveVector3("scale") : Eigen::Vector3d::Ones();
    try {
      s.mesh = std::make_shared<const TriangleMesh>(loadMeshFile(s.mesh_file, s.mesh_scale));
    } catch (const WorldError& e) {
      r.fail("file", e.what());
    }
  } else {
    r.fail("type", "unknown shape type '" + type + "' (box, cylinder, tube, sphere, plane, wall_with_hole, mesh)");
  }
  return s;
}

Material readMaterial(const Reader& r) {
  Material m;
  m.name = r.string("name");
  m.c_l = r.positive("c_l");
  m.c_s = r.positive("c_s");
  if (m.c_s >= m.c_l) r.fail("c_s", "must be < c_l");
  m.density = r.positive("density");
  m.attenuation = r.nonNegative("attenuation");
  m.reference_frequency = r.positive("reference_frequency");
  m.attenuation_exponent = r.has("attenuation_exponent") ? r.nonNegative("attenuation_exponent") : 1.0;
  return m;
}

Defect readDefect(const Reader& r, const Specimen& specimen) {
  Defect d;
  d.id = r.string("id");
  const std::string type = r.string("type");
  d.position = r.vector3("position");
  d.axis = r.unitVector3("axis");
  std::vector<Eigen::Vector3d> extremes;
  if (type == "side_drilled_hole" || type == "flat_bottom_hole") {
    d.type = type == "side_drilled_hole" ? DefectType::kSideDrilledHole : DefectType::kFlatBottomHole;
    d.diameter = r.positive("diameter");
    d.length = r.positive("length");
    if (d.type == DefectType::kSideDrilledHole) {
      extremes = {d.position - 0.5 * d.length * d.axis, d.position + 0.5 * d.length * d.axis};
    } else {
      extremes = {d.position, d.position + d.length * d.axis};
    }
  } else if (type == "notch") {
    d.type = DefectType::kNotch;
    d.length_axis = r.unitVector3("length_axis");
    if (std::abs(d.length_axis.dot(d.axis)) > 1e-6) r.fail("length_axis", "must be perpendicular to axis");
    d.length = r.positive("length");
    d.height = r.positive("height");
    d.width = r.positive("width");
    for (double s : {-0.5, 0.5}) {
      extremes.push_back(d.position + s * d.length * d.length_axis);
      extremes.push_back(d.position + s * d.length * d.length_axis + d.height * d.axis);
    }
  } else {
    r.fail("type", "unknown defect type '" + type + "' (side_drilled_hole, flat_bottom_hole, notch)");
  }
  for (const Eigen::Vector3d& p : extremes) {
    if (!specimen.contains(p, 1e-9)) r.fail("position", "the defect reaches outside the specimen's solid");
  }
  return d;
}

Specimen readSpecimen(const Reader& r) {
  Specimen s;
  s.name = r.string("name");
  s.pose = r.pose("pose");
  const std::string shape = r.string("shape");
  if (shape == "plate") {
    s.shape = SpecimenShape::kPlate;
    const Reader p = r.child("plate");
    s.length = p.positive("length");
    s.width = p.positive("width");
    s.thickness = p.positive("thickness");
  } else if (shape == "pipe") {
    s.shape = SpecimenShape::kPipe;
    const Reader p = r.child("pipe");
    s.outer_diameter = p.positive("outer_diameter");
    s.thickness = p.positive("wall_thickness");
    if (2.0 * s.thickness >= s.outer_diameter) p.fail("wall_thickness", "must be < outer_diameter / 2");
    s.length = p.positive("length");
  } else {
    r.fail("shape", "unknown specimen shape '" + shape + "' (plate, pipe)");
  }
  if (r.has("weld")) {
    const Reader w = r.child("weld");
    s.weld.present = true;
    s.weld.cap_width = w.positive("cap_width");
    s.weld.cap_height = w.positive("cap_height");
    const double limit = s.shape == SpecimenShape::kPlate ? s.width : s.length;
    if (s.weld.cap_width >= limit) w.fail("cap_width", "must be smaller than the specimen across the weld");
  }
  s.material = readMaterial(r.child("material"));
  if (r.has("defects")) {
    const std::vector<Reader> defects = r.list("defects");
    std::set<std::string> ids;
    for (const Reader& d : defects) {
      s.defects.push_back(readDefect(d, s));
      if (!ids.insert(s.defects.back().id).second) d.fail("id", "duplicate defect id '" + s.defects.back().id + "'");
    }
  }
  return s;
}

SceneObject readObstacle(const Reader& r, const std::string& base_dir) {
  SceneObject o;
  o.name = r.string("name");
  o.shape = readShape(r, base_dir);
  o.pose = r.pose("pose");
  if (r.has("color")) o.color = r.unitInterval4("color");
  if (r.has("collision")) o.collision = r.boolean("collision");
  return o;
}

Scene readScene(const YAML::Node& root, const std::string& base_dir) {
  const Reader top(root, "");
  const Reader r = top.child("scene");
  Scene scene;
  scene.name = r.string("name");
  scene.frame = r.string("frame");
  if (r.has("chord_tolerance")) scene.chord_tolerance = r.positive("chord_tolerance");
  scene.specimen = readSpecimen(r.child("specimen"));
  std::set<std::string> names{scene.specimen.name, scene.specimen.name + "/weld_cap"};
  if (r.has("obstacles")) {
    for (const Reader& o : r.list("obstacles")) {
      scene.obstacles.push_back(readObstacle(o, base_dir));
      if (!names.insert(scene.obstacles.back().name).second) {
        o.fail("name", "duplicate object name '" + scene.obstacles.back().name + "'");
      }
    }
  }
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

Scene parseScene(const std::string& yaml_text, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("<file>", std::string("YAML parse error: ") + e.what());
  }
  return readScene(root, base_dir);
}

Scene loadScene(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("<file>", "cannot read '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  try {
    return parseScene(text.str(), dir);
  } catch (const ConfigError& e) {
    if (e.key() == "<file>") throw ConfigError("<file>", path + ": " + e.what());
    throw;
  }
}

}  // namespace snake_world
