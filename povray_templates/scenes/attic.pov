// attic.pov: an attic room after the seed's Fig. 5 and Fig. 8(d)-(i): a wooden floor, low walls
// with large windows, a gable roof whose south slope is left open (a big skylight), a pillar
// holding the ridge beam, a chair and a chrome ball. Open enough for directional light to come
// in from most of the upper hemisphere. The room spans x, z ∈ [−5, 5], the floor is y = 0, the
// walls are 2 high and the ridge (along x) is at y = 4.
// Geometry only: plenillum's templates add the light and the camera.
// Suggested view: --eye 0,1.3,-1.5 --look-at 0,1.3,1 (equirect or cylindrical panorama)

#declare Plaster = texture { pigment { color rgb <0.85, 0.82, 0.76> } finish { ambient 0 diffuse 0.8 } }
#declare Timber = texture {
  pigment { gradient x color_map { [0 color rgb <0.5, 0.33, 0.18>] [1 color rgb <0.38, 0.24, 0.12>] } scale 0.5 }
  finish { ambient 0 diffuse 0.75 specular 0.15 roughness 0.05 }
}
#declare Chrome = texture {
  pigment { color rgb <0.8, 0.8, 0.85> }
  finish { ambient 0 diffuse 0.1 specular 0.9 roughness 0.002 reflection 0.75 metallic }
}

// Floor (planks run along x).
box { <-5.2, -0.2, -5.2>, <5.2, 0, 5.2> texture { Timber } }

// Walls with a large window in each.
#macro Wall_With_Window(Length, Window_Width)
  difference {
    box { <-Length / 2, 0, -0.1>, <Length / 2, 2, 0.1> }
    box { <-Window_Width / 2, 0.6, -1>, <Window_Width / 2, 1.7, 1> }
  }
#end
union {
  object { Wall_With_Window(10.4, 5) translate z * 5.1 }    // north
  object { Wall_With_Window(10.4, 5) translate -z * 5.1 }   // south
  object { Wall_With_Window(10.4, 3) rotate y * 90 translate x * 5.1 }   // east
  object { Wall_With_Window(10.4, 3) rotate y * 90 translate -x * 5.1 }  // west
  texture { Plaster }
}

// Gable ends (triangles above the east and west walls) with a round window.
#declare Gable = difference {
  prism { linear_sweep linear_spline -0.1, 0.1, 4, <-5.2, 2>, <5.2, 2>, <0, 4>, <-5.2, 2> }
  cylinder { -y, y, 0.45 translate z * 2.8 }
  rotate -x * 90  // the prism's (x, z) outline becomes (x, y), thickness along z
}
object { Gable rotate y * 90 translate x * 5.1 texture { Plaster } }
object { Gable rotate y * 90 translate -x * 5.1 texture { Plaster } }

// Roof: the north slope is closed, the south slope is only rafters (open to the sky).
#declare Slope_Angle = degrees(atan2(2, 5.2));
box { <-5.3, 0, 0>, <5.3, 0.12, 5.6> rotate x * Slope_Angle translate <0, 4, 0>
  texture { Timber } }  // north: from the ridge down to the north wall
#for (I, -2, 2)
  box { <-0.08, 0, -5.6>, <0.08, 0.15, 0> rotate x * -Slope_Angle translate <I * 2.4, 4, 0>
    texture { Timber } }  // south rafters
#end
box { <-5.3, 3.85, -0.12>, <5.3, 4.05, 0.12> texture { Timber } }  // ridge beam

// The pillar holding the ridge beam.
union {
  cylinder { <1.8, 0, 0>, <1.8, 3.9, 0>, 0.18 }
  box { <1.5, 0, -0.3>, <2.1, 0.15, 0.3> }
  texture { Timber }
}

// A chair near the west wall, turned towards the room.
union {
  box { <-0.45, 0.45, -0.45>, <0.45, 0.52, 0.45> }  // seat
  #for (X, -1, 1, 2) #for (Z, -1, 1, 2)
    box { <X * 0.38 - 0.04, 0, Z * 0.38 - 0.04>, <X * 0.38 + 0.04, 0.45, Z * 0.38 + 0.04> }
  #end #end
  box { <-0.45, 0.52, 0.37>, <0.45, 1.2, 0.45> }  // back
  rotate y * 120 translate <-2.8, 0, 1.6>
  texture { Timber }
}

// Something shiny: a chrome ball on a small stand.
cylinder { <0.8, 0, 2.4>, <0.8, 0.6, 2.4>, 0.25 texture { Plaster } }
sphere { <0.8, 0.95, 2.4>, 0.35 texture { Chrome } }

#ifndef (PLENILLUM)
  camera { location <0, 1.3, -1.5> look_at <0, 1.3, 1> }
  light_source { <-6, 12, -8> color rgb 1 }
#end
