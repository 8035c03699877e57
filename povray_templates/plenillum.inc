// plenillum.inc: turns a geometry-only scene into one frame of the light-grid render (or a
// reference render under a list of lights). Included LAST by the wrapper scene the driver writes
// (plenillum_capture.pov: the driver's plenillum_grid.inc, plenillum_header.inc, the scene, this
// file), so its camera, background and ambient light win over anything the scene declares.
//
// The driver's include declares (POV-Ray coordinates; all the math was done in C++):
//   PL_Camera_Type        "equirect" | "cylindrical" | "perspective"
//   PL_Camera_Location, PL_Camera_Direction, PL_Camera_Right, PL_Camera_Up
//   PL_Light_Distance     how far out the parallel lights sit (must exceed the scene)
//   PL_Mode               "grid":   one unit light towards PL_Grid_Directions[frame_number]
//                                   (frame_number ≥ PL_Grid_Size: the same light, shadowless)
//                         "groups": a group probe, the unit lights of every grid index in
//                                   group frame_number at once (plenillum_groups.inc)
//                         "lights": PL_Light_Count lights, PL_Light_Directions / PL_Light_Colors
//                                   (other light types: light_source statements in the include)
//                         "depth":  no light; a fog of distance PL_Depth_Scale (plenillum_depth.inc)
// A scene declares no light of its own, or guards it with #ifndef (PLENILLUM).
#local PL_Scene_Version = version;
#version 3.7;

// Radiance must be linear and lit by our light alone: no ambient term, a black background (a
// constant background would not scale with the light and cannot be relit). assumed_gamma 1 was
// set by plenillum_header.inc before the scene (POV-Ray keeps the first assumed_gamma).
global_settings { ambient_light rgb 0 }
background { color rgb 0 }

#include "plenillum_camera.inc"
#if (strcmp(PL_Mode, "depth") = 0)
  #include "plenillum_depth.inc"
#else
  #include "plenillum_lights.inc"
#end

#version PL_Scene_Version;
