// posts.pov: the hard-shadow test scene. Tall thin posts and a beam over a floor: their shadows
// are thin and move many pixels per grid step as the light moves (a 6x12 light grid steps ~30°,
// which moves a 1.2-high post's shadow tip by ~0.7 units, about 20 pixels of the 96x64 view).
// Lambertian only (diffuse 1, no specular), so the unshadowed pass is exact.
// Geometry only: plenillum's templates add the light and the camera.
// Suggested view: --camera perspective --fov 60 --eye 0,3.2,-2.6 --look-at 0,0,0.2
plane { y, 0 pigment { color rgb 0.8 } finish { ambient 0 diffuse 1 specular 0 } }
#declare Post = box { <-0.05, 0, -0.05>, <0.05, 1.2, 0.05> }
union {
  object { Post translate <-0.8, 0, -0.3> }
  object { Post translate <0.2, 0, 0.5> }
  object { Post translate <0.9, 0, -0.6> }
  box { <-1.2, 0.9, 0.9>, <1.2, 1.0, 1.0> }  // a beam on two legs
  box { <-1.2, 0, 0.9>, <-1.1, 0.9, 1.0> }
  box { <1.1, 0, 0.9>, <1.2, 0.9, 1.0> }
  pigment { color rgb <0.9, 0.6, 0.4> }
  finish { ambient 0 diffuse 1 specular 0 }
}
