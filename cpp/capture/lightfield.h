// The two-plane light field's index (lightfield.json, versioned; docs/lightfield.md): a grid of
// S × T perspective views on a camera plane, all with the same orientation and field of view
// (parallel image planes), each an ordinary perspective capture folder — or, once encoded, an
// ordinary .pif. The index says where each view's eye is and which folder or file holds it.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "capture/manifest.h"

namespace plenillum {

constexpr int kLightFieldVersion = 1;
constexpr const char* kLightFieldFile = "lightfield.json";

// The camera plane: its centre, the common view direction (the plane's normal) and up hint,
// the field of view and the extent between the outer views' eyes. Renderer coordinates.
struct TwoPlaneGeometry {
  Vec3 center{0, 0, 0};
  Vec3 forward{0, 0, 1};              // unit; every view looks this way
  Vec3 up{0, 1, 0};                   // up hint; the views' up is forward × right
  double fov_deg = 40;                // horizontal, as the perspective model's
  int views_s = 1, views_t = 1;       // s along the plane's right, t along its up
  double extent_s = 0, extent_t = 0;  // distance from the first to the last eye along s, t
  // Distance in front of the camera plane of the focal (u,v) plane the blend assumes where no
  // depth is used: Gortler's uv plane. Default: the centre's look-at distance.
  double focus_distance = 1;
  int width = 0, height = 0;  // every view's image size
};

struct LightFieldView {
  int s = 0, t = 0;
  Vec3 eye;
  std::string path;  // relative to the index: a capture folder, or a .pif file
};

struct LightField {
  int version = kLightFieldVersion;
  std::string kind = "capture";  // "capture": view folders; "pif": encoded views
  TwoPlaneGeometry geometry;
  bool depth = false;                 // every view has depth (a depth pass, a .pif depth section)
  std::vector<LightFieldView> views;  // t-major: index t·S + s
  const LightFieldView& view(int s, int t) const { return views[size_t(t) * geometry.views_s + s]; }
};

// Throws Error naming `source` and the field: fewer than one view, extent < 0 or 0 with more
// than one view along that axis, a bad fov, size or focus distance, up ∥ forward.
void validate_geometry(const TwoPlaneGeometry& g, const std::string& source);

// The plane's right and up (camera_basis of the centre view).
Vec3 plane_right(const TwoPlaneGeometry& g);
Vec3 plane_up(const TwoPlaneGeometry& g);
// Spacing between neighbouring eyes along s and t (0 with a single view on that axis).
double spacing_s(const TwoPlaneGeometry& g);
double spacing_t(const TwoPlaneGeometry& g);
// Eye of view (s, t): centre + (s − (S−1)/2)·spacing_s·right + (t − (T−1)/2)·spacing_t·up.
Vec3 view_eye(const TwoPlaneGeometry& g, int s, int t);
// The perspective camera of view (s, t) (or of any eye with the plane's orientation).
CameraModel two_plane_camera(const TwoPlaneGeometry& g, Vec3 eye);

// A light field with every view's eye and a path "view_SS_TT" (+ ".pif" for kind "pif").
LightField make_light_field(const TwoPlaneGeometry& g, bool depth, const std::string& kind);

nlohmann::json light_field_to_json(const LightField& lf);
LightField light_field_from_json(const nlohmann::json& j, const std::string& source);

// `path` is a folder holding lightfield.json or the index file itself.
bool is_light_field(const std::filesystem::path& path);
LightField read_light_field(const std::filesystem::path& path);
// The folder the index's relative paths start from.
std::filesystem::path light_field_dir(const std::filesystem::path& path);
void write_light_field(const LightField& lf, const std::filesystem::path& dir);

}  // namespace plenillum
