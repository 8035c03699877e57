// The light-field index: geometry of the camera plane, the views' eyes and paths, JSON.
#include "capture/lightfield.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "camera/camera_model.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr const char* kFormatName = "plenillum-lightfield";

json vec3_json(Vec3 v) { return json::array({v.x, v.y, v.z}); }

[[noreturn]] void fail(const std::string& source, const std::string& field,
                       const std::string& what) {
  throw Error(source + ": field \"" + field + "\" " + what);
}

const json& need(const json& j, const std::string& key, const std::string& source,
                 const std::string& path) {
  if (!j.is_object() || !j.contains(key)) fail(source, path + key, "is missing");
  return j.at(key);
}

double number(const json& j, const std::string& key, const std::string& source,
              const std::string& path = "") {
  const json& v = need(j, key, source, path);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    fail(source, path + key, "must be a finite number");
  return v.get<double>();
}

int integer(const json& j, const std::string& key, const std::string& source,
            const std::string& path = "") {
  const json& v = need(j, key, source, path);
  if (!v.is_number_integer()) fail(source, path + key, "must be an integer");
  return v.get<int>();
}

Vec3 vec3(const json& j, const std::string& key, const std::string& source,
          const std::string& path = "") {
  const json& v = need(j, key, source, path);
  if (!v.is_array() || v.size() != 3) fail(source, path + key, "must be an array of 3 numbers");
  for (const json& e : v)
    if (!e.is_number() || !std::isfinite(e.get<double>()))
      fail(source, path + key, "must be an array of 3 finite numbers");
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

std::string view_name(int s, int t) {
  char name[32];
  std::snprintf(name, sizeof name, "view_%02d_%02d", s, t);
  return name;
}

}  // namespace

void validate_geometry(const TwoPlaneGeometry& g, const std::string& source) {
  if (g.views_s < 1 || g.views_t < 1 || g.views_s > 99 || g.views_t > 99)
    throw Error(source + ": views must be 1 to 99 along each axis, got " +
                std::to_string(g.views_s) + "x" + std::to_string(g.views_t));
  auto check_extent = [&](double extent, int views, const char* axis) {
    if (!(extent >= 0) || !std::isfinite(extent))
      throw Error(source + ": plane extent along " + axis + " must be ≥ 0");
    if (views > 1 && extent <= 0)
      throw Error(source + ": plane extent along " + axis + " must be > 0 with " +
                  std::to_string(views) + " views on that axis");
  };
  check_extent(g.extent_s, g.views_s, "s");
  check_extent(g.extent_t, g.views_t, "t");
  if (!(g.focus_distance > 0) || !std::isfinite(g.focus_distance))
    throw Error(source + ": focus distance must be > 0");
  if (g.width < 1 || g.height < 1) throw Error(source + ": view size must be positive");
  validate_camera_model(two_plane_camera(g, g.center), source);
}

Vec3 plane_right(const TwoPlaneGeometry& g) {
  return camera_basis(two_plane_camera(g, g.center)).right;
}
Vec3 plane_up(const TwoPlaneGeometry& g) { return camera_basis(two_plane_camera(g, g.center)).up; }
double spacing_s(const TwoPlaneGeometry& g) {
  return g.views_s > 1 ? g.extent_s / (g.views_s - 1) : 0;
}
double spacing_t(const TwoPlaneGeometry& g) {
  return g.views_t > 1 ? g.extent_t / (g.views_t - 1) : 0;
}

Vec3 view_eye(const TwoPlaneGeometry& g, int s, int t) {
  return g.center + plane_right(g) * ((s - 0.5 * (g.views_s - 1)) * spacing_s(g)) +
         plane_up(g) * ((t - 0.5 * (g.views_t - 1)) * spacing_t(g));
}

CameraModel two_plane_camera(const TwoPlaneGeometry& g, Vec3 eye) {
  CameraModel c;
  c.model = "perspective";
  c.eye = eye;
  c.look_at = eye + normalize(g.forward) * g.focus_distance;
  c.up = g.up;
  c.fov_deg = g.fov_deg;
  return c;
}

LightField make_light_field(const TwoPlaneGeometry& g, bool depth, const std::string& kind) {
  LightField lf;
  lf.kind = kind;
  lf.geometry = g;
  lf.geometry.forward = normalize(g.forward);
  lf.depth = depth;
  for (int t = 0; t < g.views_t; ++t)
    for (int s = 0; s < g.views_s; ++s)
      lf.views.push_back(
          {s, t, view_eye(lf.geometry, s, t), view_name(s, t) + (kind == "pif" ? ".pif" : "")});
  return lf;
}

json light_field_to_json(const LightField& lf) {
  const TwoPlaneGeometry& g = lf.geometry;
  json views = json::array();
  for (const auto& v : lf.views)
    views.push_back({{"s", v.s}, {"t", v.t}, {"eye", vec3_json(v.eye)}, {"path", v.path}});
  return {{"format", kFormatName},
          {"version", lf.version},
          {"kind", lf.kind},
          {"camera",
           {{"model", "two_plane"},
            {"center", vec3_json(g.center)},
            {"forward", vec3_json(g.forward)},
            {"up", vec3_json(g.up)},
            {"right", vec3_json(plane_right(g))},
            {"fov_deg", g.fov_deg},
            {"views", {g.views_s, g.views_t}},
            {"extent", {g.extent_s, g.extent_t}},
            {"focus_distance", g.focus_distance}}},
          {"image", {{"width", g.width}, {"height", g.height}}},
          {"depth", lf.depth},
          {"views", views}};
}

LightField light_field_from_json(const json& j, const std::string& source) {
  if (!j.is_object() || j.value("format", "") != kFormatName)
    throw Error(source + ": not a light-field index (field \"format\" must be \"" + kFormatName +
                "\")");
  LightField lf;
  lf.version = integer(j, "version", source);
  if (lf.version != kLightFieldVersion)
    throw Error(source + ": light-field index version " + std::to_string(lf.version) +
                " is not supported (this build reads version " +
                std::to_string(kLightFieldVersion) + ")");
  const json& kind = need(j, "kind", source, "");
  if (!kind.is_string() || (kind != "capture" && kind != "pif"))
    fail(source, "kind", "must be \"capture\" or \"pif\"");
  lf.kind = kind.get<std::string>();
  const json& c = need(j, "camera", source, "");
  TwoPlaneGeometry& g = lf.geometry;
  g.center = vec3(c, "center", source, "camera.");
  g.forward = vec3(c, "forward", source, "camera.");
  if (length(g.forward) < 1e-12) fail(source, "camera.forward", "must be non-zero");
  g.forward = normalize(g.forward);
  g.up = vec3(c, "up", source, "camera.");
  g.fov_deg = number(c, "fov_deg", source, "camera.");
  g.focus_distance = number(c, "focus_distance", source, "camera.");
  const json& n = need(c, "views", source, "camera.");
  const json& e = need(c, "extent", source, "camera.");
  if (!n.is_array() || n.size() != 2 || !n[0].is_number_integer() || !n[1].is_number_integer())
    fail(source, "camera.views", "must be [S, T] (integers)");
  if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number())
    fail(source, "camera.extent", "must be [extent_s, extent_t] (numbers)");
  g.views_s = n[0].get<int>();
  g.views_t = n[1].get<int>();
  g.extent_s = e[0].get<double>();
  g.extent_t = e[1].get<double>();
  const json& image = need(j, "image", source, "");
  g.width = integer(image, "width", source, "image.");
  g.height = integer(image, "height", source, "image.");
  validate_geometry(g, source);
  const json& depth = need(j, "depth", source, "");
  if (!depth.is_boolean()) fail(source, "depth", "must be true or false");
  lf.depth = depth.get<bool>();

  const json& views = need(j, "views", source, "");
  if (!views.is_array() || views.size() != size_t(g.views_s) * g.views_t)
    fail(source, "views", "must list " + std::to_string(g.views_s * g.views_t) + " views");
  LightField expected = make_light_field(g, lf.depth, lf.kind);
  for (size_t i = 0; i < views.size(); ++i) {
    std::string at = "views[" + std::to_string(i) + "].";
    LightFieldView v;
    v.s = integer(views[i], "s", source, at);
    v.t = integer(views[i], "t", source, at);
    v.eye = vec3(views[i], "eye", source, at);
    const json& p = need(views[i], "path", source, at);
    if (!p.is_string() || p.get<std::string>().empty()) fail(source, at + "path", "must be a name");
    v.path = p.get<std::string>();
    fs::path rel(v.path);
    if (rel.is_absolute() || v.path.find("..") != std::string::npos)
      fail(source, at + "path", "must stay inside the light-field folder");
    const LightFieldView& want = expected.views[i];
    if (v.s != want.s || v.t != want.t)
      fail(source, at + "s", "views must be listed t-major (index t*S + s)");
    if (length(v.eye - want.eye) > 1e-6 * (1 + length(want.eye)))
      fail(source, at + "eye", "does not lie where the camera plane puts view (s, t)");
    lf.views.push_back(v);
  }
  return lf;
}

bool is_light_field(const fs::path& path) {
  if (fs::is_directory(path)) return fs::exists(path / kLightFieldFile);
  return path.extension() == ".json" && fs::exists(path);
}

fs::path light_field_dir(const fs::path& path) {
  return fs::is_directory(path) ? path : path.parent_path();
}

LightField read_light_field(const fs::path& path) {
  fs::path file = fs::is_directory(path) ? path / kLightFieldFile : path;
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot open the light-field index");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(file.string() + ": not valid JSON (" + e.what() + ")");
  }
  return light_field_from_json(j, file.string());
}

void write_light_field(const LightField& lf, const fs::path& dir) {
  fs::create_directories(dir);
  std::string text = light_field_to_json(lf).dump(2) + "\n";
  write_atomically(dir / kLightFieldFile, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw Error(tmp.string() + ": cannot write the light-field index");
  });
}

}  // namespace plenillum
