// chessboard.pov: a chessboard with a few pieces and a chrome ball, after the seed's Fig. 8(a).
// The board's squares are 1 unit, the board spans x, z ∈ [−4, 4] with its top at y = 0, on a
// table top at y = −0.3 that ends in a dark edge. Kept cheap to render: primitives only.
// Geometry only: plenillum's templates add the light and the camera.
// Suggested view: --eye 0,1.6,-3.2 --look-at 0,0.4,0 (equirect or cylindrical panorama)

#declare Ivory = texture {
  pigment { color rgb <0.9, 0.85, 0.72> }
  finish { ambient 0 diffuse 0.8 specular 0.4 roughness 0.02 }
}
#declare Ebony = texture {
  pigment { color rgb <0.08, 0.06, 0.05> }
  finish { ambient 0 diffuse 0.7 specular 0.7 roughness 0.01 reflection 0.08 }
}
#declare Chrome = texture {
  pigment { color rgb <0.8, 0.8, 0.85> }
  finish { ambient 0 diffuse 0.1 specular 0.9 roughness 0.002 reflection 0.75 metallic }
}

// Board: checker squares in a wooden frame.
box { <-4, -0.3, -4>, <4, 0, 4>
  pigment { checker color rgb 0.85 color rgb 0.12 }
  finish { ambient 0 diffuse 0.8 specular 0.2 roughness 0.05 }
}
difference {
  box { <-4.5, -0.3, -4.5>, <4.5, 0.05, 4.5> }
  box { <-4, -1, -4>, <4, 1, 4> }
  pigment { color rgb <0.45, 0.25, 0.12> }
  finish { ambient 0 diffuse 0.8 specular 0.2 }
}
// The table: a large top with an edge, so low lights still light something.
box { <-9, -0.6, -9>, <9, -0.3, 9>
  pigment { color rgb <0.35, 0.3, 0.26> }
  finish { ambient 0 diffuse 0.8 }
}

// Pieces: radii in square units; each stands on y = 0 at the centre of square (file, rank).
#macro Square(File, Rank) <File - 3.5, 0, Rank - 3.5> #end
#macro Base(R) union { cylinder { 0, y * 0.08, R } torus { R * 0.85, 0.05 translate y * 0.08 } } #end
#macro Pawn(T, File, Rank)
  union { Base(0.3) cone { y * 0.08, 0.22, y * 0.5, 0.09 } sphere { y * 0.6, 0.15 }
    texture { T } translate Square(File, Rank) }
#end
#macro Rook(T, File, Rank)
  union {
    Base(0.34) cylinder { 0, y * 0.7, 0.22 }
    difference { cylinder { y * 0.65, y * 0.85, 0.28 } cylinder { y * 0.72, y * 0.9, 0.18 }
      box { <-0.05, 0.75, -0.4>, <0.05, 0.9, 0.4> } box { <-0.4, 0.75, -0.05>, <0.4, 0.9, 0.05> } }
    texture { T } translate Square(File, Rank) }
#end
#macro Bishop(T, File, Rank)
  union { Base(0.32) cone { 0, 0.22, y * 0.8, 0.08 } sphere { 0, 1 scale <0.16, 0.24, 0.16> translate y * 0.9 }
    sphere { y * 1.17, 0.05 } texture { T } translate Square(File, Rank) }
#end
#macro King(T, File, Rank)
  union { Base(0.36) cone { 0, 0.25, y * 1.1, 0.12 } cylinder { y * 1.1, y * 1.25, 0.2 }
    box { <-0.04, 1.25, -0.04>, <0.04, 1.55, 0.04> } box { <-0.12, 1.38, -0.04>, <0.12, 1.45, 0.04> }
    texture { T } translate Square(File, Rank) }
#end

Rook(Ivory, 0, 0)  Bishop(Ivory, 2, 0)  King(Ivory, 4, 0)  Pawn(Ivory, 3, 1)  Pawn(Ivory, 4, 3)
Pawn(Ivory, 5, 1)  Pawn(Ivory, 6, 2)
Rook(Ebony, 7, 7)  Bishop(Ebony, 5, 7)  King(Ebony, 4, 7)  Pawn(Ebony, 3, 4)  Pawn(Ebony, 4, 6)
Pawn(Ebony, 2, 6)  Bishop(Ebony, 1, 5)
// Something shiny: a chrome ball on the board's corner, and a chrome queen's crown on a pawn.
sphere { <5.2, 0.35, -1.0>, 0.65 texture { Chrome } }
sphere { Square(6, 2) + y * 0.82, 0.09 texture { Chrome } }

#ifndef (PLENILLUM)
  camera { location <0, 1.6, -3.2> look_at <0, 0.4, 0> }
  light_source { <-4, 8, -6> color rgb 1 }
#end
