// The renderers' world frames (see world_frame.h).
#include "sphere/world_frame.h"

#include "util/error.h"

namespace plenillum {

WorldFrame povray_frame() { return {"povray", Mat3{}}; }

WorldFrame blender_frame() {
  return {"blender", Mat3{{Vec3{1, 0, 0}, Vec3{0, 0, 1}, Vec3{0, -1, 0}}}, true, Vec3{1, 0, 0},
          Vec3{0, 0, 1}};
}

WorldFrame world_frame_by_name(const std::string& name, const std::string& field) {
  if (name == "povray") return povray_frame();
  if (name == "blender") return blender_frame();
  if (name == "core") return WorldFrame{};
  throw Error(field + ": unknown world frame '" + name + "' (expected povray, blender or core)");
}

}  // namespace plenillum
