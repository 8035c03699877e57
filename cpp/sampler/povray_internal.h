// What the capture driver and the reference renderer share: settings checks, finding POV-Ray,
// the POV-Ray invocation, text outputs and temporary folders. Internal to cpp/sampler/.
#pragma once

#include <filesystem>
#include <string>

#include "image/image.h"
#include "sampler/povray_driver.h"
#include "sampler/povray_pool.h"

namespace plenillum::povray_detail {

// Throws Error naming the field: missing scene, bad size, camera, declares, light distance.
void check_settings(const PovraySettings& settings);
// The executable's full path; throws Error saying how to get POV-Ray when it is missing.
std::filesystem::path resolve_povray(const std::string& povray);
PovrayInvocation invocation_for(const PovraySettings& settings, const std::filesystem::path& exe,
                                const std::filesystem::path& wrapper, int threads);

// A temporary folder inside `parent`, named by host and process so several machines sharing one
// capture folder never clash; removed with everything in it on destruction.
class TempDir {
 public:
  explicit TempDir(const std::filesystem::path& parent);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Removes temporary folders of this host's runs that died without cleaning up (a SIGKILL).
void remove_stale_temporaries(const std::filesystem::path& dir);

// The depth pass (povray_depth.cpp): fog values v → distances −scale·ln(1 − v); where v rounds
// to 1 (the background, or beyond ~7.6·scale) the distance is kDepthBackground.
Image decode_fog_depth(const Image& fog, double scale);
bool depth_file_is_valid(const std::filesystem::path& file, int width, int height);
// Renders the depth pass of `o` into `output` (float32 EXR, one channel), atomically.
// `lights_itself` (the dark frame is lit): a second pass with a black fog, subtracted from the
// white-fog pass, so the scene's own light on the surfaces cancels (plenillum_depth.inc).
void render_depth_pass(const PovrayCaptureOptions& o, const std::filesystem::path& exe,
                       const std::filesystem::path& dir, const std::filesystem::path& output,
                       bool lights_itself = false);

// The dark frame (povray_dark.cpp): the scene under no light at width × height into `output`,
// measured and explained from the scene's text.
DarkFrameReport render_dark_frame(const PovraySettings& settings, int width, int height,
                                  const std::filesystem::path& output, int threads,
                                  const ProgressFn& progress);
void measure_dark_frame(const Image& image, DarkFrameReport& dark);

}  // namespace plenillum::povray_detail
