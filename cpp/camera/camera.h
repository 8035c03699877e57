// The capture camera as a value: which model, where it stands and looks, its field of view. The
// manifest, a .pif's meta, the sampler and the views all carry one; the pixel ↔ ray mapping of
// each model is camera/camera_model.h.
#pragma once

#include <string>

#include "sphere/vec3.h"

namespace plenillum {

// Depth maps hold, per pixel, the distance along its ray to the surface it sees. Where the ray
// hits nothing they hold kNoSurfaceDepth (+Inf in a file is read as it); every reader takes a
// depth at or beyond kNoSurfaceThreshold as "no surface".
constexpr float kNoSurfaceDepth = 1e10f;
constexpr float kNoSurfaceThreshold = 1e9f;

struct CameraModel {
  std::string model = "equirect";  // equirect | cylindrical | perspective | two_plane
  Vec3 eye{0, 0, 0};               // renderer coordinates
  Vec3 look_at{0, 0, 1};           // renderer coordinates
  Vec3 up{0, 1, 0};                // renderer coordinates
  double fov_deg = 60;             // perspective: horizontal field of view
  double vertical_fov_deg = 90;    // cylindrical: vertical extent of the cylinder
  // The renderer's handedness (WorldFrame::right_handed), not a JSON field: whoever reads a
  // camera with its world frame sets it, so rays come out the renderer's way round.
  bool right_handed = false;
};

}  // namespace plenillum
