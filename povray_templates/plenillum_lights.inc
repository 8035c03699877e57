// plenillum_lights.inc: the frame's light. In "grid" mode one parallel light of colour rgb 1 (the
// capture's unit light) towards PL_Grid_Directions[frame_number]; frame numbers PL_Grid_Size to
// 2·PL_Grid_Size − 1 render grid index frame_number − PL_Grid_Size again with that light
// shadowless: the unshadowed pass (docs/povray.md), in the same POV-Ray runs as the frames. In
// "groups" mode (a group probe) the unit lights of several grid directions at once. In
// "lights" mode every light of a reference render. Directions point from the scene towards the
// light.
#macro PL_Parallel_Light(Direction, Colour, Shadowless)
  light_source { vnormalize(Direction) * PL_Light_Distance
    color Colour
    parallel point_at <0, 0, 0>
    #if (Shadowless) shadowless #end }
#end

#if (strcmp(PL_Mode, "grid") = 0)
  #if (frame_number < 0 | frame_number >= 2 * PL_Grid_Size)
    #error concat("plenillum_lights.inc: frame_number ", str(frame_number, 0, 0),
                  " is outside the light grid (0 to ", str(PL_Grid_Size - 1, 0, 0),
                  "; unshadowed pass ", str(PL_Grid_Size, 0, 0), " to ",
                  str(2 * PL_Grid_Size - 1, 0, 0), ")")
  #end
  #declare PL_Shadowless = (frame_number >= PL_Grid_Size);
  PL_Parallel_Light(PL_Grid_Directions[frame_number - PL_Shadowless * PL_Grid_Size], rgb 1,
                    PL_Shadowless)
#elseif (strcmp(PL_Mode, "groups") = 0)
  // A group probe: the unit lights of every grid index in group frame_number at once.
  #if (frame_number < 0 | frame_number >= PL_Group_Count)
    #error concat("plenillum_lights.inc: frame_number ", str(frame_number, 0, 0),
                  " is not a probe group (0 to ", str(PL_Group_Count - 1, 0, 0), ")")
  #end
  #for (PL_I, PL_Group_First[frame_number],
       PL_Group_First[frame_number] + PL_Group_Size[frame_number] - 1)
    PL_Parallel_Light(PL_Grid_Directions[PL_Group_Members[PL_I]], rgb 1, PL_Group_Shadowless)
  #end
#elseif (strcmp(PL_Mode, "lights") = 0)
  #for (PL_I, 0, PL_Light_Count - 1)
    PL_Parallel_Light(PL_Light_Directions[PL_I], rgb PL_Light_Colors[PL_I], false)
  #end
#else
  #error concat("plenillum_lights.inc: unknown PL_Mode \"", PL_Mode, "\"")
#end
