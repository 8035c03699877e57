// plenillum_camera.inc: the capture camera from the vectors the driver computed (C++
// camera_model: docs/conventions.md, "Cameras"). No look_at: the vectors are used as given.
#ifndef (PL_Camera_Type)
  #error "plenillum_camera.inc: PL_Camera_Type is not declared (render through the driver's wrapper scene)"
#end

#if (strcmp(PL_Camera_Type, "equirect") = 0)
  // Longitude 2π(x/W − ½) around up, latitude π(½ − y/H); unit vectors.
  camera { spherical angle 360 180
    location PL_Camera_Location direction PL_Camera_Direction
    right PL_Camera_Right up PL_Camera_Up }
#elseif (strcmp(PL_Camera_Type, "cylindrical") = 0)
  // Vertical cylinder, fixed viewpoint; the length of up is the cylinder's height at radius 1.
  camera { cylinder 1 angle 360
    location PL_Camera_Location direction PL_Camera_Direction
    right PL_Camera_Right up PL_Camera_Up }
#elseif (strcmp(PL_Camera_Type, "perspective") = 0)
  // The length of direction sets the field of view; right has length width/height.
  camera { perspective
    location PL_Camera_Location direction PL_Camera_Direction
    right PL_Camera_Right up PL_Camera_Up }
#else
  #error concat("plenillum_camera.inc: unknown PL_Camera_Type \"", PL_Camera_Type, "\"")
#end
