// WorldFrame: how a renderer's world coordinates map to the core frame (y up, see
// docs/conventions.md). Users give positions and directions in their renderer's coordinates;
// every boundary converts with to_core / from_core. The map is a rotation or a reflection, so
// lengths and angles (and so lighting) are preserved.
//
// Where images meet directions (a camera's pixels, an environment image's pixels) the
// renderer's handedness matters too: it decides which side of a view is "right". It is decided
// here, once per renderer, and everything that maps pixels to directions reads it from here.
#pragma once

#include <array>
#include <string>

#include "sphere/mat3.h"
#include "sphere/vec3.h"

namespace plenillum {

struct WorldFrame {
  std::string name = "core";  // "povray", "blender" or "core"
  // Takes renderer coordinates to core coordinates.
  Mat3 to_core_matrix;
  // How the renderer builds a view's right from its forward and up (renderer coordinates):
  // left-handed (POV-Ray) right = up × forward, right-handed (Blender) right = forward × up.
  bool right_handed = false;
  // The renderer's own panorama orientation (renderer coordinates): the direction the centre
  // of its equirectangular images and environment textures looks along, and their up.
  Vec3 panorama_forward{0, 0, 1}, panorama_up{0, 1, 0};

  Vec3 to_core(Vec3 v) const { return to_core_matrix * v; }
  Vec3 from_core(Vec3 v) const {  // the transpose, since the matrix is orthogonal
    return transpose(to_core_matrix) * v;
  }
};

// POV-Ray: left-handed, y up, x right, z into the screen. Its coordinates are the core's as they are.
// Its panoramas look along +z with +y up.
WorldFrame povray_frame();
// Blender: right-handed, z up. core = (x, z, -y). Its world textures (and the bake's equirect
// camera) look along +x with +z up, so +x is an image's centre and −y its right quarter.
WorldFrame blender_frame();
// By name ("povray", "blender", "core"); throws Error naming `field` for anything else.
WorldFrame world_frame_by_name(const std::string& name, const std::string& field);

// A view's right, from its forward and up (renderer coordinates, not necessarily unit), by the
// frame's handedness. The one place the handedness turns into a vector.
inline Vec3 view_right(bool right_handed, Vec3 forward, Vec3 up) {
  return right_handed ? cross(forward, up) : cross(up, forward);
}

}  // namespace plenillum
