// The POV-Ray sampler for two-plane light fields: one ordinary perspective capture (the full
// light grid, resumable, with probe, frame range and depth as capture_povray does them) per view
// of an S × T camera-plane grid, in <output>/view_SS_TT/, under a top index lightfield.json
// (cpp/capture/lightfield.h; docs/lightfield.md).
#pragma once

#include "capture/lightfield.h"
#include "sampler/povray_driver.h"

namespace plenillum {

struct PovrayLightFieldOptions {
  // Everything but the camera and output folder applies to every view. capture.povray.camera is
  // ignored: geometry says where each view is; capture.povray.width/height must equal
  // geometry.width/height.
  PovrayCaptureOptions capture;
  TwoPlaneGeometry geometry;
};

struct PovrayLightFieldReport {
  std::vector<PovrayCaptureReport> views;  // t-major, as the index lists them
  int rendered = 0, already_present = 0, skipped_black = 0, povray_runs = 0;
  int unshadowed_rendered = 0;  // the views' unshadowed twins rendered in this run
  double seconds = 0;
  LightField light_field;  // as written
};

// Captures every view (missing frames only) and (re)writes <output>/lightfield.json. A folder
// holding a light field with another geometry is an error naming the field; the views' own
// manifests check the rest (grid, size, camera) as capture_povray does.
PovrayLightFieldReport capture_povray_light_field(const PovrayLightFieldOptions& options);

}  // namespace plenillum
