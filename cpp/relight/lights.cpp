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

Light parse_light(const json& j, const WorldFrame& frame, const std::string& where) {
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
  return light;
}

}  // namespace

std::vector<Light> parse_lights(const json& j, const WorldFrame& capture_frame,
                                const std::string& source) {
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
    lights.push_back(parse_light((*list)[i], frame, source + ": light " + std::to_string(i)));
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
  return parse_lights(j, frame, path.string());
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
