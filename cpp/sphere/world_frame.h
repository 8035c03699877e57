// WorldFrame: how a renderer's world coordinates map to the core frame (y up, see
// docs/conventions.md). Users give positions and directions in their renderer's coordinates;
// every boundary converts with to_core / from_core. The map is a rotation or a reflection, so
// lengths and angles (and so lighting) are preserved.
#pragma once

#include <array>
#include <string>

#include "sphere/vec3.h"

namespace plenillum {

struct WorldFrame {
  std::string name = "core";  // "povray", "blender" or "core"
  // Rows of the 3×3 matrix taking renderer coordinates to core coordinates.
  std::array<Vec3, 3> rows{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};

  Vec3 to_core(Vec3 v) const { return {dot(rows[0], v), dot(rows[1], v), dot(rows[2], v)}; }
  Vec3 from_core(Vec3 v) const {  // the transpose, since the matrix is orthogonal
    return rows[0] * v.x + rows[1] * v.y + rows[2] * v.z;
  }
};

// POV-Ray: left-handed, y up, x right, z into the screen. Its coordinates are the core's as they are.
WorldFrame povray_frame();
// Blender: right-handed, z up. core = (x, z, -y).
WorldFrame blender_frame();
// By name ("povray", "blender", "core"); throws Error naming `field` for anything else.
WorldFrame world_frame_by_name(const std::string& name, const std::string& field);

}  // namespace plenillum
