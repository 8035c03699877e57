// plenillum_header.inc: included by the driver's wrapper scene BEFORE the scene. POV-Ray keeps
// the first assumed_gamma it parses and ignores later ones (with a warning), so the linear
// setting the capture needs must come first; everything else is in plenillum.inc, after the scene.
global_settings { assumed_gamma 1 }
