// Pixel ↔ ray mappings of the camera models, as POV-Ray 3.7 renders them (see camera_model.h).
// Each formula follows POV-Ray's own construction from its camera vectors; the mappings were
// confirmed against renders of a direction-coded sphere (tests/cpp/camera_model_test.cpp).
#include "camera/camera_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "util/error.h"

namespace plenillum {

namespace {

constexpr double kPi = std::numbers::pi;

double radians(double deg) { return deg * kPi / 180; }

bool is_finite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Longitude of a direction around `up`, 0 at forward, positive towards right.
double longitude(const CameraBasis& b, Vec3 d) {
  return std::atan2(dot(d, b.right), dot(d, b.forward));
}

}  // namespace

void validate_camera_model(const CameraModel& camera, const std::string& source) {
  const std::string& m = camera.model;
  if (m != "equirect" && m != "cylindrical" && m != "perspective") {
    throw Error(source + ": camera model '" + m +
                "' is not supported (expected equirect, cylindrical or perspective)");
  }
  if (!is_finite(camera.eye) || !is_finite(camera.look_at) || !is_finite(camera.up)) {
    throw Error(source + ": camera eye, look_at and up must be finite");
  }
  Vec3 f = camera.look_at - camera.eye;
  if (length(f) < 1e-12) throw Error(source + ": camera look_at equals the eye position");
  if (length(camera.up) < 1e-12 ||
      length(cross(camera.up, normalize(f))) < 1e-9 * length(camera.up)) {
    throw Error(source + ": camera up is parallel to the view direction (eye → look_at)");
  }
  if (m == "perspective" && !(camera.fov_deg > 0 && camera.fov_deg < 180)) {
    throw Error(source + ": perspective fov must lie in (0, 180) degrees, got " +
                std::to_string(camera.fov_deg));
  }
  if (m == "cylindrical" && !(camera.vertical_fov_deg > 0 && camera.vertical_fov_deg < 180)) {
    throw Error(source + ": cylindrical vertical_fov must lie in (0, 180) degrees, got " +
                std::to_string(camera.vertical_fov_deg));
  }
}

CameraBasis camera_basis(const CameraModel& camera) {
  CameraBasis b;
  b.forward = normalize(camera.look_at - camera.eye);
  b.right = normalize(view_right(camera.right_handed, b.forward, camera.up));
  b.up = camera.right_handed ? cross(b.right, b.forward) : cross(b.forward, b.right);
  return b;
}

CameraVectors camera_vectors(const CameraModel& camera, int width, int height) {
  CameraBasis b = camera_basis(camera);
  if (camera.model == "cylindrical") {
    return {b.forward, b.right, b.up * (2 * std::tan(radians(camera.vertical_fov_deg) / 2))};
  }
  if (camera.model == "perspective") {
    double aspect = double(width) / height;
    double dir_length = 0.5 * aspect / std::tan(radians(camera.fov_deg) / 2);
    return {b.forward * dir_length, b.right * aspect, b.up};
  }
  return {b.forward, b.right, b.up};  // equirect
}

CameraRays::CameraRays(const CameraModel& camera, int width, int height)
    : model_(camera.model == "equirect"      ? Model::equirect
             : camera.model == "cylindrical" ? Model::cylindrical
                                             : Model::other),
      width_(width),
      height_(height),
      basis_(camera_basis(camera)),
      vectors_(camera_vectors(camera, width, height)),
      right_unit_(normalize(vectors_.right)),
      up_unit_(normalize(vectors_.up)),
      direction_unit_(normalize(vectors_.direction)),
      cylinder_height_(2 * std::tan(radians(camera.vertical_fov_deg) / 2)),
      direction_length_(length(vectors_.direction)),
      aspect_(double(width) / height) {}

Vec3 CameraRays::ray(double px, double py) const {
  const CameraVectors& v = vectors_;
  double x0 = px / width_ - 0.5;   // POV-Ray's screen coordinates in [−½, ½]
  double y0 = 0.5 - py / height_;  // (y up)
  if (model_ == Model::equirect) {
    double lon = 2 * kPi * x0, lat = kPi * y0;
    return (v.right * std::sin(lon) + v.direction * std::cos(lon)) * std::cos(lat) +
           v.up * std::sin(lat);
  }
  if (model_ == Model::cylindrical) {
    double lon = 2 * kPi * x0, h = length(v.up);
    return normalize(right_unit_ * std::sin(lon) + up_unit_ * (h * y0) +
                     direction_unit_ * std::cos(lon));
  }
  return normalize(v.direction + v.right * x0 + v.up * y0);  // perspective
}

std::optional<PixelPosition> CameraRays::position(Vec3 direction) const {
  const CameraBasis& b = basis_;
  Vec3 d = normalize(direction);
  if (model_ == Model::equirect) {
    double lat = std::asin(std::clamp(dot(d, b.up), -1.0, 1.0));
    return PixelPosition{(longitude(b, d) / (2 * kPi) + 0.5) * width_,
                         (0.5 - lat / kPi) * height_};
  }
  if (model_ == Model::cylindrical) {
    double radial = std::hypot(dot(d, b.right), dot(d, b.forward));
    double h = cylinder_height_;
    if (radial < 1e-15) return std::nullopt;
    double y0 = dot(d, b.up) / radial / h;
    if (std::abs(y0) > 0.5) return std::nullopt;
    return PixelPosition{(longitude(b, d) / (2 * kPi) + 0.5) * width_, (0.5 - y0) * height_};
  }
  double z = dot(d, b.forward);  // perspective
  if (z <= 0) return std::nullopt;
  double x0 = dot(d, b.right) / z * direction_length_ / aspect_;  // right has length aspect
  double y0 = dot(d, b.up) / z * direction_length_;
  if (std::abs(x0) > 0.5 || std::abs(y0) > 0.5) return std::nullopt;  // outside the frame
  return PixelPosition{(x0 + 0.5) * width_, (0.5 - y0) * height_};
}

Vec3 ray_direction(const CameraModel& camera, int width, int height, double px, double py) {
  return CameraRays(camera, width, height).ray(px, py);
}

std::optional<PixelPosition> pixel_position(const CameraModel& camera, int width, int height,
                                            Vec3 direction) {
  return CameraRays(camera, width, height).position(direction);
}

std::vector<float> ray_distance_from_view_z(const CameraModel& camera, int width, int height,
                                            std::span<const float> view_z) {
  if (view_z.size() != size_t(width) * height)
    throw Error("depth: " + std::to_string(view_z.size()) + " values for a " +
                std::to_string(width) + "x" + std::to_string(height) + " image");
  const Vec3 forward = camera_basis(camera).forward;
  std::vector<float> out(view_z.begin(), view_z.end());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float& d = out[size_t(y) * width + x];
      if (!std::isfinite(d) || d >= kNoSurfaceThreshold) continue;
      double c = dot(ray_direction(camera, width, height, x + 0.5, y + 0.5), forward);
      if (c > 1e-12) d = float(d / c);
    }
  return out;
}

}  // namespace plenillum
