// Lights JSON parsing and frame conversion (see lights.h). Accepted forms: a JSON list of lights,
// or {"frame": "povray"|"blender"|"core", "lights": [...]} to give coordinates in a named frame.
#include "light/lights.h"

#include <cmath>
#include <fstream>

#include "util/error.h"
#include "util/json_fields.h"

namespace plenillum {

using nlohmann::json;

std::string to_string(LightType type) {
  switch (type) {
    case LightType::directional: return "directional";
    case LightType::point: return "point";
    case LightType::spot: return "spot";
    case LightType::projector: return "projector";
    case LightType::area: return "area";
    case LightType::environment: return "environment";
  }
  return "?";
}

namespace {

LightType parse_type(const JsonFields& f) {
  std::string name = f.string("type", false);
  for (LightType t : {LightType::directional, LightType::point, LightType::spot,
                      LightType::projector, LightType::area, LightType::environment})
    if (to_string(t) == name) return t;
  throw Error(f.source() + ": unknown light type '" + name +
              "' (expected directional, point, spot, projector, area or environment)");
}

std::array<float, 3> color_field(const JsonFields& f) {
  if (!f.has("color")) return {1, 1, 1};
  Vec3 c = f.vec3<Vec3>("color");
  if (c.x < 0 || c.y < 0 || c.z < 0) f.fail("color", "must be linear RGB ≥ 0");
  return {float(c.x), float(c.y), float(c.z)};
}

Vec3 unit_vec3(const JsonFields& f, const std::string& key) {
  Vec3 v = f.vec3<Vec3>(key);
  if (length(v) < 1e-12) f.fail(key, "must not be zero");
  return normalize(v);
}

std::string image_field(const JsonFields& f, const std::filesystem::path& base) {
  if (!f.has("image") || !f.raw()["image"].is_string() ||
      f.raw()["image"].get<std::string>().empty())
    f.fail("image", "(an image file: EXR, or any format OpenImageIO reads) is missing");
  std::filesystem::path p = f.raw()["image"].get<std::string>();
  return (p.is_absolute() || base.empty() ? p : base / p).string();
}

void parse_falloff(const JsonFields& f, Light& light) {
  if (f.has("falloff")) {
    const char* expected = "must be \"inverse_square\", \"none\" or \"povray_fade\"";
    if (!f.raw()["falloff"].is_string()) f.fail("falloff", expected);
    std::string name = f.raw()["falloff"];
    if (name == "inverse_square") light.falloff = Falloff::inverse_square;
    else if (name == "none") light.falloff = Falloff::none;
    else if (name == "povray_fade") light.falloff = Falloff::povray_fade;
    else f.fail("falloff", "is an unknown falloff '" + name +
                           "' (expected inverse_square, none or povray_fade)");
  }
  light.fade_distance = f.number_or("fade_distance", 1, 0, 1e30);
  light.fade_power = f.number_or("fade_power", 2, 0, 100);
}

// The axis of a spot or projector: "point_at" (a position) or "axis" (from the light outwards).
Vec3 aim_field(const JsonFields& f, Vec3 position_renderer) {
  if (f.has("point_at")) {
    Vec3 to = f.vec3<Vec3>("point_at") - position_renderer;
    if (length(to) < 1e-12) f.fail("point_at", "must differ from position");
    return normalize(to);
  }
  if (f.has("axis")) return unit_vec3(f, "axis");
  throw Error(f.source() + ": give \"point_at\" (a position) or \"axis\" (the way the light faces)");
}

// POV-Ray's rotate <x, y, z> (degrees; about x, then y, then z) as a column-vector matrix.
Mat3 euler_rotation(Vec3 deg) {
  const double k = 3.14159265358979323846 / 180;
  double cx = std::cos(deg.x * k), sx = std::sin(deg.x * k), cy = std::cos(deg.y * k),
         sy = std::sin(deg.y * k), cz = std::cos(deg.z * k), sz = std::sin(deg.z * k);
  const Mat3 rx{{Vec3{1, 0, 0}, Vec3{0, cx, -sx}, Vec3{0, sx, cx}}};
  const Mat3 ry{{Vec3{cy, 0, sy}, Vec3{0, 1, 0}, Vec3{-sy, 0, cy}}};
  const Mat3 rz{{Vec3{cz, -sz, 0}, Vec3{sz, cz, 0}, Vec3{0, 0, 1}}};
  return rz * (ry * rx);
}

// A 3×3 rotation matrix given as three rows (renderer coordinates), row-major.
Mat3 matrix_field(const JsonFields& f) {
  const std::string field = f.field("rotation");
  const json& v = f.raw()["rotation"];
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_array() || v[i].size() != 3)
      f.fail(field, "must be 3 degrees about x, y, z or 3 rows of 3 numbers");
    double row[3];
    for (int k = 0; k < 3; ++k) {
      if (!v[i][k].is_number() || !std::isfinite(v[i][k].get<double>()))
        f.fail(field, "must hold finite numbers");
      row[k] = v[i][k].get<double>();
    }
    r.rows[size_t(i)] = {row[0], row[1], row[2]};
  }
  for (int a = 0; a < 3; ++a)  // orthonormal rows, determinant +1: a rotation, nothing else
    for (int b = 0; b < 3; ++b) {
      double d = dot(r.rows[size_t(a)], r.rows[size_t(b)]);
      if (std::abs(d - (a == b ? 1 : 0)) > 1e-6) f.fail(field, "must be a rotation matrix");
    }
  if (determinant(r) < 0) f.fail(field, "must be a rotation matrix (it is a reflection)");
  return r;
}

// An environment image's pixel directions as the lights' renderer lays its own panoramas out:
// environment_direction gives them for POV-Ray's (centre +z, right +x, up +y); the matrix
// takes those to the renderer's panorama_forward, its view right and its panorama_up, so a
// Blender world texture lights a Blender capture the way Blender shows it.
Mat3 environment_layout(const WorldFrame& frame) {
  Vec3 f = frame.panorama_forward, u = frame.panorama_up;
  return Mat3::from_columns(view_right(frame.right_handed, f, u), u, f);
}

// "rotation": degrees about the renderer's up (POV-Ray y, Blender z), [x, y, z] degrees
// (about x, then y, then z), or a 3×3 matrix (rows), all in the lights' renderer frame; returned
// in the core frame with the renderer's image layout, M = C·R·E (C: renderer → core, E:
// environment_layout).
Mat3 rotation_field(const JsonFields& f, const WorldFrame& frame) {
  Mat3 r;
  if (f.has("rotation")) {
    const json& v = f.raw()["rotation"];
    if (v.is_number()) {
      r = euler_rotation(frame.panorama_up *
                         f.number("rotation", "must be degrees, [x, y, z] degrees or 3 rows"));
    } else if (v.is_array() && v.size() == 3 && v[0].is_array()) {
      r = matrix_field(f);
    } else {
      r = euler_rotation(f.vec3<Vec3>("rotation"));
    }
  }
  return frame.to_core_matrix * (r * environment_layout(frame));
}

void parse_area(const JsonFields& f, const WorldFrame& frame, Light& light) {
  std::string shape = f.has("shape") ? f.string("shape") : "rectangle";
  if (shape == "rectangle" || shape == "ellipse") {  // axis1, axis2: edges, or the diameters
    light.shape = shape == "rectangle" ? AreaShape::rectangle : AreaShape::ellipse;
    Vec3 u = f.vec3<Vec3>("axis1"), v = f.vec3<Vec3>("axis2");
    if (length(cross(u, v)) < 1e-12) f.fail("axis2", "must span a " + shape + " with \"axis1\"");
    light.edge_u = frame.to_core(u);
    light.edge_v = frame.to_core(v);
    light.axis = normalize(cross(light.edge_u, light.edge_v));
  } else if (shape == "disk") {
    light.shape = AreaShape::disk;
    light.radius = f.number_or("radius", 0.5, 1e-9, 1e30);
    light.axis = normalize(frame.to_core(unit_vec3(f, "normal")));
  } else {
    f.fail("shape", "must be \"rectangle\", \"ellipse\" or \"disk\", got '" + shape + "'");
  }
  if (f.has("one_sided")) light.one_sided = f.boolean("one_sided");
  light.samples = int(f.number_or("samples", 16, 1, 65536));
}

Light parse_light(const JsonFields& f, const WorldFrame& frame,
                  const std::filesystem::path& base) {
  Light light;
  light.type = parse_type(f);
  light.color = color_field(f);
  if (f.has("intensity")) {
    light.intensity = f.number("intensity", "must be a finite number ≥ 0");
    if (light.intensity < 0) f.fail("intensity", "must be a finite number ≥ 0");
  }
  if (f.has("cast_shadows")) light.cast_shadows = f.boolean("cast_shadows");
  if (light.type == LightType::directional) {
    Vec3 d = f.vec3<Vec3>("direction");
    if (length(d) < 1e-12) f.fail("direction", "must not be zero");
    light.direction = normalize(frame.to_core(d));
  }
  if (is_positional(light.type)) {
    Vec3 position = f.vec3<Vec3>("position");  // required
    light.position = frame.to_core(position);
    parse_falloff(f, light);
    if (light.type == LightType::spot || light.type == LightType::projector)
      light.axis = normalize(frame.to_core(aim_field(f, position)));
  }
  if (light.type == LightType::point || light.type == LightType::spot) {
    light.sphere_radius = f.number_or("radius", 0, 0, 1e6);
    light.samples = int(f.number_or("samples", 16, 1, 65536));
  }
  if (light.type == LightType::spot) {
    light.cone_angle_deg = f.number_or("cone_angle", 30, 1e-6, 90);
    light.blend = f.number_or("blend", 0.15, 0, 1);
    light.tightness = f.number_or("tightness", 0, 0, 1e4);
  }
  if (light.type == LightType::projector) {
    light.image = image_field(f, base);
    light.fov_deg = f.number_or("fov", 40, 1e-3, 179);
    // The core's +y is every renderer's own up (POV-Ray +y, Blender +z).
    light.up = f.has("up") ? frame.to_core(unit_vec3(f, "up")) : Vec3{0, 1, 0};
    if (length(cross(light.up, light.axis)) < 1e-9)
      f.fail("up", "must not be parallel to the projector's axis");
    light.right_handed = frame.right_handed;
  }
  if (light.type == LightType::area) parse_area(f, frame, light);
  if (light.type == LightType::environment) {
    light.image = image_field(f, base);
    light.rotation = rotation_field(f, frame);
  }
  f.reject_unknown();  // a misspelt optional field must not silently be its default
  return light;
}

}  // namespace

bool is_positional(LightType t) {
  return t == LightType::point || t == LightType::spot || t == LightType::projector ||
         t == LightType::area;
}

std::vector<Light> parse_lights(const json& j, const WorldFrame& capture_frame,
                                const std::string& source, const std::filesystem::path& base_dir) {
  const json* list = &j;
  WorldFrame frame = capture_frame;
  if (j.is_object()) {
    JsonFields top(j, source);
    if (!top.has("lights"))
      throw Error(source + ": expected a list of lights or {\"lights\": [...]}");
    if (top.has("frame"))
      frame = world_frame_by_name(top.string("frame"), source + ": field \"frame\"");
    top.reject_unknown();
    list = &j["lights"];
  }
  if (!list->is_array()) throw Error(source + ": expected a JSON list of lights");
  std::vector<Light> lights;
  for (size_t i = 0; i < list->size(); ++i)
    lights.push_back(parse_light(JsonFields((*list)[i], source + ": light " + std::to_string(i)),
                                 frame, base_dir));
  return lights;
}

std::vector<Light> read_lights_file(const std::filesystem::path& path, const WorldFrame& frame) {
  std::ifstream in(path);
  if (!in) throw Error(path.string() + ": cannot open the lights file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw Error(path.string() + ": not valid JSON: " + e.what());
  }
  return parse_lights(j, frame, path.string(), path.parent_path());
}

Light directional_light(const WorldFrame& frame, Vec3 dir_renderer, std::array<float, 3> color,
                        double intensity) {
  Light l;
  l.direction = normalize(frame.to_core(dir_renderer));
  l.color = color;
  l.intensity = intensity;
  return l;
}

}  // namespace plenillum
