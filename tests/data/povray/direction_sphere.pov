// direction_sphere.pov: a unit sphere centred on the capture camera whose emitted colour encodes
// the direction from the camera: rgb = ½ + ½·d. Rendered through plenillum's templates (any light
// list, even none), each pixel then reads back the ray POV-Ray traced for it
// (tests/cpp/camera_model_test.cpp). Emission is not affected by ambient_light 0.
sphere { 0, 1
  pigment { average pigment_map {
    [1 function { 0.5 + 0.5 * x } color_map { [0 rgb 0] [1 rgb <3, 0, 0>] }]
    [1 function { 0.5 + 0.5 * y } color_map { [0 rgb 0] [1 rgb <0, 3, 0>] }]
    [1 function { 0.5 + 0.5 * z } color_map { [0 rgb 0] [1 rgb <0, 0, 3>] }] } }
  finish { emission 1 diffuse 0 specular 0 ambient 0 }
  translate PL_Camera_Location
}
