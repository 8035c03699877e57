// Lights JSON parsing and frame conversion (see lights.h). Accepted forms: a JSON list of lights,
// or {"frame": "povray"|"blender"|"core", "lights": [...]} to give coordinates in a named frame.
#include "relight/lights.h"

#include <cmath>
#include <fstream>

#include "util/error.h"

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

LightType parse_type(const json& j, const std::string& where) {
  if (!j.contains("type") || !j["type"].is_string())
    throw Error(where + ": field \"type\" is missing or not a string");
  std::string name = j["type"];
  for (LightType t : {LightType::directional, LightType::point, LightType::spot,
                      LightType::projector, LightType::area, LightType::environment})
    if (to_string(t) == name) return t;
  throw Error(where + ": unknown light type '" + name +
              "' (expected directional, point, spot, projector, area or environment)");
}

double finite_number(const json& v, const std::string& where) {
  if (!v.is_number()) throw Error(where + " must be a number");
  double d = v.get<double>();
  if (!std::isfinite(d)) throw Error(where + " must be finite");
  return d;
}

Vec3 vec3_field(const json& j, const std::string& key, const std::string& where) {
  std::string field = where + ": field \"" + key + "\"";
  if (!j.contains(key)) throw Error(field + " is missing");
  const json& v = j[key];
  if (!v.is_array() || v.size() != 3) throw Error(field + " must be a list of 3 numbers");
  return {finite_number(v[0], field + "[0]"), finite_number(v[1], field + "[1]"),
          finite_number(v[2], field + "[2]")};
}

std::array<float, 3> color_field(const json& j, const std::string& where) {
  if (!j.contains("color")) return {1, 1, 1};
  Vec3 c = vec3_field(j, "color", where);
  if (c.x < 0 || c.y < 0 || c.z < 0)
    throw Error(where + ": field \"color\" must be linear RGB ≥ 0");
  return {float(c.x), float(c.y), float(c.z)};
}

Vec3 unit_vec3(const json& j, const std::string& key, const std::string& where) {
  Vec3 v = vec3_field(j, key, where);
  if (length(v) < 1e-12) throw Error(where + ": field \"" + key + "\" must not be zero");
  return normalize(v);
}

double number_field(const json& j, const std::string& key, double fallback, double lo, double hi,
                    const std::string& where) {
  if (!j.contains(key)) return fallback;
  std::string field = where + ": field \"" + key + "\"";
  double v = finite_number(j[key], field);
  if (v < lo || v > hi)
    throw Error(field + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::string image_field(const json& j, const std::filesystem::path& base, const std::string& where) {
  if (!j.contains("image") || !j["image"].is_string() || j["image"].get<std::string>().empty())
    throw Error(where + ": field \"image\" (an image file OpenImageIO reads) is missing");
  std::filesystem::path p = j["image"].get<std::string>();
  return (p.is_absolute() || base.empty() ? p : base / p).string();
}

void parse_falloff(const json& j, Light& light, const std::string& where) {
  if (j.contains("falloff")) {
    if (!j["falloff"].is_string())
      throw Error(where + ": field \"falloff\" must be \"inverse_square\", \"none\" or "
                  "\"povray_fade\"");
    std::string f = j["falloff"];
    if (f == "inverse_square") light.falloff = Falloff::inverse_square;
    else if (f == "none") light.falloff = Falloff::none;
    else if (f == "povray_fade") light.falloff = Falloff::povray_fade;
    else
      throw Error(where + ": unknown falloff '" + f +
                  "' (expected inverse_square, none or povray_fade)");
  }
  light.fade_distance = number_field(j, "fade_distance", 1, 0, 1e30, where);
  light.fade_power = number_field(j, "fade_power", 2, 0, 100, where);
}

// The axis of a spot or projector: "point_at" (a position) or "axis" (from the light outwards).
Vec3 aim_field(const json& j, Vec3 position_renderer, const std::string& where) {
  if (j.contains("point_at")) {
    Vec3 to = vec3_field(j, "point_at", where) - position_renderer;
    if (length(to) < 1e-12) throw Error(where + ": field \"point_at\" must differ from position");
    return normalize(to);
  }
  if (j.contains("axis")) return unit_vec3(j, "axis", where);
  throw Error(where + ": give \"point_at\" (a position) or \"axis\" (the way the light faces)");
}

// Row-major 3×3 product.
std::array<double, 9> mul(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
  return r;
}

// POV-Ray's rotate <x, y, z> (degrees; about x, then y, then z) as a column-vector matrix.
std::array<double, 9> euler_rotation(Vec3 deg) {
  const double k = 3.14159265358979323846 / 180;
  double cx = std::cos(deg.x * k), sx = std::sin(deg.x * k), cy = std::cos(deg.y * k),
         sy = std::sin(deg.y * k), cz = std::cos(deg.z * k), sz = std::sin(deg.z * k);
  std::array<double, 9> rx{1, 0, 0, 0, cx, -sx, 0, sx, cx};
  std::array<double, 9> ry{cy, 0, sy, 0, 1, 0, -sy, 0, cy};
  std::array<double, 9> rz{cz, -sz, 0, sz, cz, 0, 0, 0, 1};
  return mul(rz, mul(ry, rx));
}

// A 3×3 rotation matrix given as three rows (renderer coordinates), row-major.
std::array<double, 9> matrix_field(const json& v, const std::string& field) {
  std::array<double, 9> r{};
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_array() || v[i].size() != 3)
      throw Error(field + " must be 3 degrees about x, y, z or 3 rows of 3 numbers");
    for (int k = 0; k < 3; ++k)
      r[i * 3 + k] = finite_number(v[i][k], field + "[" + std::to_string(i) + "][" +
                                               std::to_string(k) + "]");
  }
  for (int a = 0; a < 3; ++a)  // orthonormal rows, determinant +1: a rotation, nothing else
    for (int b = 0; b < 3; ++b) {
      double d = r[a * 3] * r[b * 3] + r[a * 3 + 1] * r[b * 3 + 1] + r[a * 3 + 2] * r[b * 3 + 2];
      if (std::abs(d - (a == b ? 1 : 0)) > 1e-6) throw Error(field + " must be a rotation matrix");
    }
  if (dot(cross(Vec3{r[0], r[1], r[2]}, Vec3{r[3], r[4], r[5]}), Vec3{r[6], r[7], r[8]}) < 0)
    throw Error(field + " must be a rotation matrix (it is a reflection)");
  return r;
}

// An environment image's pixel directions as the lights' renderer lays its own panoramas out:
// environment_direction gives them for POV-Ray's (centre +z, right +x, up +y); the matrix
// takes those to the renderer's panorama_forward, its view right and its panorama_up, so a
// Blender world texture lights a Blender capture the way Blender shows it.
std::array<double, 9> environment_layout(const WorldFrame& frame) {
  Vec3 f = frame.panorama_forward, u = frame.panorama_up;
  Vec3 r = view_right(frame.right_handed, f, u);
  return {r.x, u.x, f.x, r.y, u.y, f.y, r.z, u.z, f.z};
}

// "rotation": degrees about the renderer's up (POV-Ray y, Blender z), [x, y, z] degrees
// (about x, then y, then z), or a 3×3 matrix (rows), all in the lights' renderer frame; returned
// in the core frame with the renderer's image layout, M = C·R·E (C: renderer → core, E:
// environment_layout).
std::array<double, 9> rotation_field(const json& j, const WorldFrame& frame,
                                     const std::string& where) {
  const std::string field = where + ": field \"rotation\"";
  std::array<double, 9> r{1, 0, 0, 0, 1, 0, 0, 0, 1};
  if (j.contains("rotation")) {
    const json& v = j["rotation"];
    if (v.is_number()) {
      r = euler_rotation(frame.panorama_up * finite_number(v, field));
    } else if (v.is_array() && v.size() == 3 && v[0].is_array()) {
      r = matrix_field(v, field);
    } else {
      r = euler_rotation(vec3_field(j, "rotation", where));
    }
  }
  r = mul(r, environment_layout(frame));
  std::array<double, 9> m{};
  for (int col = 0; col < 3; ++col) {
    Vec3 rv{r[col], r[3 + col], r[6 + col]};
    Vec3 c = frame.to_core(rv);
    m[0 * 3 + col] = c.x;
    m[1 * 3 + col] = c.y;
    m[2 * 3 + col] = c.z;
  }
  return m;
}

void parse_area(const json& j, const WorldFrame& frame, Light& light, const std::string& where) {
  std::string shape = j.value("shape", std::string("rectangle"));
  if (shape == "rectangle" || shape == "ellipse") {  // axis1, axis2: edges, or the diameters
    light.shape = shape == "rectangle" ? AreaShape::rectangle : AreaShape::ellipse;
    Vec3 u = vec3_field(j, "axis1", where), v = vec3_field(j, "axis2", where);
    if (length(cross(u, v)) < 1e-12)
      throw Error(where + ": fields \"axis1\" and \"axis2\" must span a " + shape);
    light.edge_u = frame.to_core(u);
    light.edge_v = frame.to_core(v);
    light.axis = normalize(cross(light.edge_u, light.edge_v));
  } else if (shape == "disk") {
    light.shape = AreaShape::disk;
    light.radius = number_field(j, "radius", 0.5, 1e-9, 1e30, where);
    light.axis = normalize(frame.to_core(unit_vec3(j, "normal", where)));
  } else {
    throw Error(where + ": field \"shape\" must be \"rectangle\", \"ellipse\" or \"disk\", got '" +
                shape + "'");
  }
  if (j.contains("one_sided")) {
    if (!j["one_sided"].is_boolean())
      throw Error(where + ": field \"one_sided\" must be true or false");
    light.one_sided = j["one_sided"].get<bool>();
  }
  light.samples = int(number_field(j, "samples", 16, 1, 65536, where));
}

Light parse_light(const json& j, const WorldFrame& frame, const std::string& where,
                  const std::filesystem::path& base) {
  if (!j.is_object()) throw Error(where + " must be a JSON object");
  Light light;
  light.type = parse_type(j, where);
  light.color = color_field(j, where);
  if (j.contains("intensity")) {
    light.intensity = finite_number(j["intensity"], where + ": field \"intensity\"");
    if (light.intensity < 0) throw Error(where + ": field \"intensity\" must be ≥ 0");
  }
  if (light.type == LightType::directional) {
    Vec3 d = vec3_field(j, "direction", where);
    if (length(d) < 1e-12) throw Error(where + ": field \"direction\" must not be zero");
    light.direction = normalize(frame.to_core(d));
  }
  if (j.contains("position")) light.position = frame.to_core(vec3_field(j, "position", where));
  if (is_positional(light.type)) {
    Vec3 position = vec3_field(j, "position", where);  // required
    parse_falloff(j, light, where);
    if (light.type == LightType::spot || light.type == LightType::projector)
      light.axis = normalize(frame.to_core(aim_field(j, position, where)));
  }
  if (light.type == LightType::spot) {
    light.cone_angle_deg = number_field(j, "cone_angle", 30, 1e-6, 90, where);
    light.blend = number_field(j, "blend", 0.15, 0, 1, where);
    light.tightness = number_field(j, "tightness", 0, 0, 1e4, where);
  }
  if (light.type == LightType::projector) {
    light.image = image_field(j, base, where);
    light.fov_deg = number_field(j, "fov", 40, 1e-3, 179, where);
    // The core's +y is every renderer's own up (POV-Ray +y, Blender +z).
    light.up = j.contains("up") ? frame.to_core(unit_vec3(j, "up", where)) : Vec3{0, 1, 0};
    if (length(cross(light.up, light.axis)) < 1e-9)
      throw Error(where + ": field \"up\" must not be parallel to the projector's axis");
    light.right_handed = frame.right_handed;
  }
  if (light.type == LightType::area) parse_area(j, frame, light, where);
  if (light.type == LightType::environment) {
    light.image = image_field(j, base, where);
    light.rotation = rotation_field(j, frame, where);
  }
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
    if (!j.contains("lights")) throw Error(source + ": expected a list of lights or {\"lights\": [...]}");
    if (j.contains("frame")) {
      if (!j["frame"].is_string()) throw Error(source + ": field \"frame\" must be a string");
      frame = world_frame_by_name(j["frame"], source + ": field \"frame\"");
    }
    list = &j["lights"];
  }
  if (!list->is_array()) throw Error(source + ": expected a JSON list of lights");
  std::vector<Light> lights;
  for (size_t i = 0; i < list->size(); ++i)
    lights.push_back(
        parse_light((*list)[i], frame, source + ": light " + std::to_string(i), base_dir));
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
