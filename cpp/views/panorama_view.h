// Perspective views of a panorama (QuickTime VR style, the seed's §V-C): a view with its own
// yaw, pitch, field of view and size, extracted from an equirect or cylindrical panorama by
// warping each view pixel's ray into the panorama and sampling it bilinearly. Relighting a view
// from a .pif decodes only the tiles the view samples and relights only the panorama pixels its
// bilinear footprints touch.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "camera/camera.h"
#include "image/image.h"
#include "light/lights.h"

namespace plenillum {

struct ViewSpec {
  double yaw_deg = 0;    // about the panorama's up, positive towards its right
  double pitch_deg = 0;  // up from the panorama's horizon
  double fov_deg = 60;   // horizontal; pixels are square
  int width = 640, height = 480;
  bool static_layer = true;  // add the .pif's static layer back (relight/static_layer.h)
};

// The perspective camera of the view, at the panorama's eye: forward
// cos(pitch)·(sin(yaw)·right + cos(yaw)·forward) + sin(pitch)·up in the panorama's camera basis,
// the panorama's up as the sky vector. POV-Ray rendering this camera sees what the view shows.
CameraModel view_camera(const CameraModel& panorama, const ViewSpec& view);

// For every view pixel (row-major), the panorama image position it samples (pixel centres at
// i + ½), or NaN where the panorama does not see that ray (beyond a cylinder's height).
struct ViewWarp {
  int width = 0, height = 0;              // the view's
  int pano_width = 0, pano_height = 0;    // the panorama's
  std::vector<float> px, py;
};
ViewWarp view_warp(const CameraModel& panorama, int pano_width, int pano_height,
                   const ViewSpec& view);

// The panorama pixels the warp's bilinear footprints touch (1 = needed), [y][x].
std::vector<uint8_t> needed_pixels(const ViewWarp& warp);

// Bilinear sampling of an RGB panorama along the warp; longitude wraps around, rows clamp;
// unseen view pixels are black. Only the needed pixels of `panorama` are read.
Image sample_view(const Image& panorama, const ViewWarp& warp);

struct ViewReport {
  int tiles_decoded = 0, tiles_total = 0;
  long pixels_relit = 0, pixels_total = 0;
};

// Relights the view of a .pif (an equirect or cylindrical capture) under `lights`: decodes the
// tiles the view needs (and the depth section when a positional light needs it), relights the
// needed panorama pixels only, warps. Throws Error for other camera models.
Image relight_view(const std::filesystem::path& pif, std::span<const Light> lights,
                   const ViewSpec& view, ViewReport* report = nullptr);
// The same from a .pif already open (an interactive viewer's case: what it read is kept).
class PifScene;
Image relight_view(PifScene& scene, std::span<const Light> lights, const ViewSpec& view,
                   ViewReport* report = nullptr);

}  // namespace plenillum
