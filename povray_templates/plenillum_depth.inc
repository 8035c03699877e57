// plenillum_depth.inc: the depth pass (PL_Mode "depth"). No light at all and ambient_light 0 make
// every surface black; a constant white fog of distance PL_Depth_Scale then leaves each pixel at
// v = 1 − exp(−d / PL_Depth_Scale), where d is the distance along the ray to the first surface
// (the background gets v = 1). The driver decodes d = −PL_Depth_Scale·ln(1 − v) and writes it to
// depth.exr as float32 (docs/povray.md, "Depth pass", gives the accuracy). max_trace_level 1 stops
// reflected and refracted rays, so mirrors and glass give their own surface's distance.
#ifndef (PL_Depth_Scale)
  #error "plenillum_depth.inc: PL_Depth_Scale is not declared (render through the driver)"
#end
global_settings { max_trace_level 1 }
// A scene that lights itself (its own light_source, sky, emission) leaves its surfaces' colour c
// in the fogged value: v = c·t + fog·(1 − t), t = exp(−d / PL_Depth_Scale). The driver then
// renders a second pass with a black fog (PL_Depth_Fog 0, v = c·t) and decodes the difference,
// 1 − t, which c has left.
#ifndef (PL_Depth_Fog) #declare PL_Depth_Fog = 1; #end
fog { fog_type 1 distance PL_Depth_Scale color rgb PL_Depth_Fog }
