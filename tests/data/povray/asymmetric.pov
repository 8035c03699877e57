// asymmetric.pov: the handedness test scene. Grey Lambertian objects on a floor, placed so that no
// mirror plane maps the scene onto itself: a cube on the left (−x), a ball on the right (+x), a
// tall box at the back (+z). A relit image mirrored left-right, or a light put on the wrong side
// of the scene, is far from POV-Ray's own render. Geometry only: plenillum adds light and camera.
// Suggested view: --camera perspective --eye 0.6,4.6,-4.2 --look-at 0.1,0.35,0.3
#declare Grey = finish { ambient 0 diffuse 1 specular 0 }
plane { y, 0 pigment { color rgb 0.6 } finish { Grey } }
box { <-1.6, 0, -0.7>, <-0.6, 1, 0.3> pigment { color rgb 0.75 } finish { Grey } }
sphere { <1.0, 0.5, 0.5>, 0.5 pigment { color rgb 0.8 } finish { Grey } }
box { <-0.075, 0, 1.425>, <0.275, 1.8, 1.775> pigment { color rgb 0.7 } finish { Grey } }
