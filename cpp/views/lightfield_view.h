// Novel views of a two-plane light field (Gortler et al.'s lumigraph, the seed's §VI): a
// perspective camera on or near the camera plane that was never captured. Each novel ray
// crosses the camera plane at (s, t) and is blended from the ≤ 4 surrounding views with
// bilinear weights in (s, t); within each view it samples bilinearly in (u, v) at the image
// position of the ray's scene point — the point where it meets the focal plane (Gortler's
// uv plane), or, depth-corrected, the surface point the view's depth map puts on the ray.
// Only the views some pixel blends from are relit. docs/lightfield.md has the math.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "capture/lightfield.h"
#include "image/image.h"
#include "light/lights.h"

namespace plenillum {

struct NovelView {
  Vec3 eye{0, 0, 0};             // renderer coordinates
  std::optional<Vec3> look_at;   // default: eye + the plane's forward (parallel to the views)
  double fov_deg = 0;            // horizontal; 0: the light field's
  int width = 0, height = 0;     // 0: the light field's view size
  bool depth_correction = true;  // used where the light field has depth
  double focus_distance = 0;     // the focal plane without depth; 0: the index's
  bool static_layer = true;      // add each view's static layer back (relight/static_layer.h)
};

// The perspective camera of the novel view (the plane's up as the sky vector).
CameraModel novel_camera(const TwoPlaneGeometry& g, const NovelView& view);

// One view's contribution to one novel pixel.
struct BlendTap {
  int view = -1;         // index into LightField::views; −1: unused
  float px = 0, py = 0;  // image position in that view (pixel centres at i + ½)
  float weight = 0;
};
constexpr int kTapsPerPixel = 4;

struct BlendPlan {
  int width = 0, height = 0;
  std::vector<BlendTap> taps;  // kTapsPerPixel per pixel, row-major; weights sum to 1 or 0
  bool depth_corrected = false;
  long taps_occluded = 0;    // dropped: the view sees a nearer surface than the others agree on
  long taps_unresolved = 0;  // dropped: the view's depth put no surface on the ray
  long taps_outside = 0;     // dropped: the view's frame does not contain the point
};

// The views some pixel of the novel view blends from (bilinear weights in s, t > 0), sorted.
std::vector<int> needed_views(const LightField& lf, const NovelView& view);

// Where each novel pixel samples which view. `depth[v]` is view v's depth ([y][x], distances
// along its rays); an empty entry (or depth_correction off) uses the focal plane for that view.
BlendPlan plan_blend(const LightField& lf, const NovelView& view,
                     std::span<const std::vector<float>> depth);
// The same into `plan`, reusing the memory of its taps.
void plan_blend(const LightField& lf, const NovelView& view,
                std::span<const std::vector<float>> depth, BlendPlan& plan);

// The novel image: Σ weight · bilinear sample of views[tap.view] (RGB). Entries of `views` a
// plan does not use may be empty images.
Image blend_views(const BlendPlan& plan, std::span<const Image> views);

struct LightFieldViewReport {
  std::vector<int> views_relit;  // indices into the light field's views
  int views_total = 0;
  // Reading the needed views' .pif files (maps and depth); relighting them; planning (the
  // depth-corrected (u, v) of every tap) and blending.
  double load_ms = 0, relight_ms = 0, blend_ms = 0;
  BlendPlan plan;  // without its taps (cleared)
  bool replanned = true;  // false: a LightFieldViewer reused the last view's plan
};

class PifScene;

// An encoded light field kept open for many novel views (an interactive viewer's case): each
// view's .pif is opened (and its depth read) once, the first time a novel view needs it, and
// the plan of the last novel view is kept, so the same view under new lights is only the
// relight of its sampled pixels and the blend. Not for use by two threads at once.
class LightFieldViewer {
 public:
  explicit LightFieldViewer(const std::filesystem::path& index);  // kind "pif"
  ~LightFieldViewer();
  const LightField& light_field() const { return lf_; }
  Image view(std::span<const Light> lights, const NovelView& view,
             LightFieldViewReport* report = nullptr);
  // The plan's tap table, to be handed to another viewer (its memory reused).
  std::vector<BlendTap> release_taps();
  void reuse_taps(std::vector<BlendTap> taps);

 private:
  void open_views(const std::vector<int>& views, bool static_layer);

  LightField lf_;
  std::filesystem::path dir_;
  bool static_layer_ = true;
  std::vector<std::unique_ptr<PifScene>> scenes_;  // per view, once opened
  std::vector<std::vector<float>> depth_;        // per view, once opened
  std::optional<NovelView> planned_;             // the view plan_ is for
  std::vector<int> views_needed_;
  BlendPlan plan_;
  std::vector<std::vector<uint8_t>> sampled_;    // per view, the pixels plan_ samples
};

// Relights the needed views of an encoded light field (kind "pif"; the index file or its
// folder) under `lights` (core frame) and blends the novel view.
Image relight_light_field_view(const std::filesystem::path& index, std::span<const Light> lights,
                               const NovelView& view, LightFieldViewReport* report = nullptr);

}  // namespace plenillum
