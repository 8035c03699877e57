// cube.pov: the frame-test scene. A white Lambertian unit cube centred at the origin (faces at
// ±0.5 on each axis, diffuse 1, so a face lit head-on by a unit light has radiance exactly 1).
// With Declare=CUBE_FLOOR=1, it stands on a grey floor (the plane y = −0.5), so every light from
// below the horizon leaves the frame black (the probe test).
// Geometry only: plenillum's templates add the light and the camera.
// Suggested view: --eye 2.5,1.5,-2 --look-at 0,0,0
#ifndef (CUBE_FLOOR) #declare CUBE_FLOOR = 0; #end

box { <-0.5, -0.5, -0.5>, <0.5, 0.5, 0.5>
  pigment { color rgb 1 }
  finish { ambient 0 diffuse 1 specular 0 }
}

#if (CUBE_FLOOR)
  plane { y, -0.5
    pigment { color rgb 0.5 }
    finish { ambient 0 diffuse 1 specular 0 }
  }
#end

#ifndef (PLENILLUM)  // rendered on its own: a camera and a light to look at it
  camera { location <2.5, 1.5, -2> look_at <0, 0, 0> }
  light_source { <3, 5, -4> color rgb 1 }
#end
