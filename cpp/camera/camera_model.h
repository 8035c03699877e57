// Camera models: the pixel → ray mapping of each model exactly as POV-Ray renders it, in renderer
// coordinates (docs/conventions.md, "Cameras"). The POV-Ray driver hands POV-Ray the camera
// vectors computed here, and every consumer of a capture (point lights through depth, panorama
// views) maps pixels to rays through ray_direction, so the mapping lives in one place.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "camera/camera.h"
#include "sphere/vec3.h"
#include "sphere/world_frame.h"

namespace plenillum {

// The camera's orthonormal frame: forward towards look_at, right by the renderer's handedness
// (view_right in sphere/world_frame.h) and up completing it. Left-handed (POV-Ray's look_at
// construction): right = normalize(up × forward), up = forward × right, so forward +z, up +y
// gives right +x. Right-handed (Blender): right = normalize(forward × up), up = right × forward,
// so forward +x, up +z gives right −y, as a Blender camera sees it.
struct CameraBasis {
  Vec3 right, up, forward;
};

// POV-Ray's camera vectors (`direction`, `right`, `up`), scaled as each model needs them:
// equirect: unit vectors (used with `spherical angle 360 180`);
// cylindrical: `up` of length 2·tan(vertical_fov/2) (used with `cylinder 1 angle 360`);
// perspective: `right` of length width/height, `up` unit, `direction` of length
// ½·|right| / tan(fov/2), so `fov_deg` is the horizontal field of view and pixels are square.
struct CameraVectors {
  Vec3 direction, right, up;
};

// Throws Error naming `source` and the field: unknown model, eye = look_at, up ∥ view
// direction, field of view outside (0°, 180°).
void validate_camera_model(const CameraModel& camera, const std::string& source);

CameraBasis camera_basis(const CameraModel& camera);
CameraVectors camera_vectors(const CameraModel& camera, int width, int height);

// The unit direction of the ray through image position (px, py): (0, 0) is the top-left corner
// of the image and the centre of pixel (i, j) is (i + ½, j + ½).
// equirect: longitude λ = 2π(px/W − ½) (positive towards `right`), latitude β = π(½ − py/H),
//   ray = cosβ (sinλ·right + cosλ·forward) + sinβ·up.
// cylindrical: λ as above, h = 2·tan(vfov/2), ray ∝ sinλ·right + h(½ − py/H)·up + cosλ·forward.
// perspective: ray ∝ forward + (2px/W − 1)·t·right + (1 − 2py/H)·t·(H/W)·up, t = tan(fov/2).
Vec3 ray_direction(const CameraModel& camera, int width, int height, double px, double py);

struct PixelPosition {
  double px = 0, py = 0;  // same convention as ray_direction's (pixel centres at i + ½)
};
// The inverse: where a ray direction (need not be unit) lands in the image, or nothing when the
// camera does not see it (outside a perspective camera's frame, beyond a cylinder's height).
std::optional<PixelPosition> pixel_position(const CameraModel& camera, int width, int height,
                                            Vec3 direction);

// ray_direction and pixel_position for one camera and image size, with everything that does not
// depend on the pixel (model, basis, vectors, scales) worked out once: what a loop over the
// pixels of an image (a view's warp, surface points) uses. The same arithmetic, the same bits.
class CameraRays {
 public:
  CameraRays(const CameraModel& camera, int width, int height);
  Vec3 ray(double px, double py) const;
  std::optional<PixelPosition> position(Vec3 direction) const;

 private:
  enum class Model { equirect, cylindrical, other } model_;  // other: as perspective
  int width_, height_;
  CameraBasis basis_;
  CameraVectors vectors_;
  Vec3 right_unit_, up_unit_, direction_unit_;  // cylindrical rays
  double cylinder_height_;                      // cylindrical: 2·tan(vertical_fov/2)
  double direction_length_, aspect_;            // perspective positions
};

// A capture's depth is the distance along each pixel's ray, for every camera model. A
// perspective renderer's Z pass (Cycles' for a perspective camera) measures along the camera's
// forward axis instead: this turns such a width × height view-Z image into ray distances,
// z / (ray · forward). Values at or beyond 1e9 (nothing hit) and non-finite ones pass unchanged.
std::vector<float> ray_distance_from_view_z(const CameraModel& camera, int width, int height,
                                            std::span<const float> view_z);

}  // namespace plenillum
