// The light-field index: geometry of the camera plane, the views' eyes and paths, JSON.
#include "capture/lightfield.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <cstdio>
#include <fstream>

#include "camera/camera_model.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/json_fields.h"

namespace plenillum {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr const char* kFormatName = "plenillum-lightfield";

json vec3_json(Vec3 v) { return json::array({v.x, v.y, v.z}); }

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

namespace {

// [a, b] of two integers or two finite numbers (camera.views, camera.extent).
template <class T>
std::array<T, 2> pair_field(const JsonFields& f, const std::string& key, const std::string& what) {
  const json& v = f.need(key, what);
  const bool ok = v.is_array() && v.size() == 2 &&
                  std::all_of(v.begin(), v.end(), [](const json& e) {
                    return std::is_integral_v<T> ? e.is_number_integer()
                                                 : e.is_number() && std::isfinite(e.get<double>());
                  });
  if (!ok) f.fail(f.field(key), what);
  return {v[0].get<T>(), v[1].get<T>()};
}

TwoPlaneGeometry geometry_from_json(const JsonFields& top) {
  TwoPlaneGeometry g;
  JsonFields c = top.object("camera");
  if (c.string("model") != "two_plane") c.fail(c.field("model"), "must be \"two_plane\"");
  g.center = c.vec3<Vec3>("center");
  g.forward = c.vec3<Vec3>("forward");
  if (length(g.forward) < 1e-12) c.fail(c.field("forward"), "must be non-zero");
  g.forward = normalize(g.forward);
  g.up = c.vec3<Vec3>("up");
  c.allow({"right"});  // derived from forward and up, written for other readers
  g.fov_deg = c.number("fov_deg", "must be a finite number");
  g.focus_distance = c.number("focus_distance", "must be a finite number");
  auto views = pair_field<int>(c, "views", "must be [S, T] (integers)");
  auto extent = pair_field<double>(c, "extent", "must be [extent_s, extent_t] (numbers)");
  g.views_s = views[0];
  g.views_t = views[1];
  g.extent_s = extent[0];
  g.extent_t = extent[1];
  c.reject_unknown();
  JsonFields image = top.object("image");
  const std::string side = "must be an integer in 1..65536";
  g.width = image.integer("width", 1, 1 << 16, side);
  g.height = image.integer("height", 1, 1 << 16, side);
  image.reject_unknown();
  return g;
}

LightFieldView view_from_json(const JsonFields& f, const LightFieldView& want) {
  LightFieldView v;
  const char* index = "must be an integer";
  v.s = f.integer("s", 0, 99, index);
  v.t = f.integer("t", 0, 99, index);
  v.eye = f.vec3<Vec3>("eye");
  v.path = f.string("path", false);
  fs::path rel(v.path);
  if (rel.is_absolute() || v.path.find("..") != std::string::npos)
    f.fail(f.field("path"), "must stay inside the light-field folder");
  if (v.s != want.s || v.t != want.t)
    f.fail(f.field("s"), "views must be listed t-major (index t*S + s)");
  if (length(v.eye - want.eye) > 1e-6 * (1 + length(want.eye)))
    f.fail(f.field("eye"), "does not lie where the camera plane puts view (s, t)");
  f.reject_unknown();
  return v;
}

}  // namespace

LightField light_field_from_json(const json& j, const std::string& source) {
  if (!j.is_object() || j.value("format", "") != kFormatName)
    throw Error(source + ": not a light-field index (field \"format\" must be \"" + kFormatName +
                "\")");
  JsonFields top(j, source);
  top.allow({"format"});
  LightField lf;
  lf.version = top.integer("version", 0, std::numeric_limits<int>::max(), "must be an integer");
  if (lf.version != kLightFieldVersion)
    throw Error(source + ": light-field index version " + std::to_string(lf.version) +
                " is not supported (this build reads version " +
                std::to_string(kLightFieldVersion) + ")");
  lf.kind = top.string("kind");
  if (lf.kind != "capture" && lf.kind != "pif") top.fail("kind", "must be \"capture\" or \"pif\"");
  lf.geometry = geometry_from_json(top);
  const TwoPlaneGeometry& g = lf.geometry;
  validate_geometry(g, source);
  lf.depth = top.boolean("depth");

  const std::string count = "must list " + std::to_string(g.views_s * g.views_t) + " views";
  const json& views = top.need("views", count);
  if (!views.is_array() || views.size() != size_t(g.views_s) * g.views_t) top.fail("views", count);
  LightField expected = make_light_field(g, lf.depth, lf.kind);
  for (size_t i = 0; i < views.size(); ++i)
    lf.views.push_back(view_from_json(JsonFields(views[i], source, "views[" + std::to_string(i) + "]"),
                                      expected.views[i]));
  top.reject_unknown();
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
  write_text_atomically(dir / kLightFieldFile, light_field_to_json(lf).dump(2) + "\n");
}

}  // namespace plenillum
