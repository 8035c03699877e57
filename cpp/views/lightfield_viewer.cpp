// LightFieldViewer (see lightfield_view.h): the views kept open, the plan kept while only the
// lights change, and only the pixels the plan samples relit.
#include "views/lightfield_view.h"

#include <chrono>
#include <exception>
#include <optional>

#include "relight/pif_scene.h"
#include "util/error.h"
#include "views/blend_taps.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

// Per view, the pixels some tap of the plan samples ([y][x], 1 = sampled; empty for views no
// tap uses).
std::vector<std::vector<uint8_t>> sampled_pixels(const BlendPlan& plan, int views, int w, int h) {
  std::vector<uint8_t> used(static_cast<size_t>(views), 0);
  for (const BlendTap& t : plan.taps)
    if (t.view >= 0) used[size_t(t.view)] = 1;
  std::vector<std::vector<uint8_t>> out(static_cast<size_t>(views));
  for (int v = 0; v < views; ++v)
    if (used[size_t(v)]) out[size_t(v)].assign(size_t(w) * h, 0);
  const long n = long(plan.taps.size());
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    const BlendTap& t = plan.taps[size_t(i)];
    if (t.view < 0) continue;
    uint8_t* mask = out[size_t(t.view)].data();
    const TapFootprint f = tap_footprint(t, w, h);
    for (int y : {f.y0, f.y1})
      for (int x : {f.x0, f.x1}) mark_shared(mask[size_t(y) * w + x]);
  }
  return out;
}

// f(view) for every view of `views` on the OpenMP threads, a view per thread at a time: the
// views are files of their own, and opening, reading and relighting one is mostly one thread's
// work (its reader is a stream). The first view's error (in order) is rethrown. A single view
// runs on the calling thread, so that its relight's own loops have every thread.
template <class F>
void for_each_view(const std::vector<int>& views, F f) {
  if (views.empty()) return;
  if (views.size() == 1) return f(views.front());
  std::vector<std::exception_ptr> errors(views.size());
#pragma omp parallel for schedule(dynamic)
  for (size_t k = 0; k < views.size(); ++k) {
    try {
      f(views[k]);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

bool same_optional(const std::optional<Vec3>& a, const std::optional<Vec3>& b) {
  return a.has_value() == b.has_value() &&
         (!a || (a->x == b->x && a->y == b->y && a->z == b->z));
}

// Whether two novel views have the same plan (everything but the static layer).
bool same_geometry(const NovelView& a, const NovelView& b) {
  return a.eye.x == b.eye.x && a.eye.y == b.eye.y && a.eye.z == b.eye.z &&
         same_optional(a.look_at, b.look_at) && a.fov_deg == b.fov_deg && a.width == b.width &&
         a.height == b.height && a.depth_correction == b.depth_correction &&
         a.focus_distance == b.focus_distance;
}

}  // namespace

LightFieldViewer::LightFieldViewer(const fs::path& index)
    : lf_(read_light_field(index)), dir_(light_field_dir(index)) {
  if (lf_.kind != "pif")
    throw Error(index.string() +
                ": this light field holds capture folders; encode it first "
                "(plenillum encode " +
                dir_.string() + " -o OUT_DIR)");
  scenes_.resize(lf_.views.size());
  depth_.resize(lf_.views.size());
}

LightFieldViewer::~LightFieldViewer() = default;

void LightFieldViewer::open_views(const std::vector<int>& views, bool static_layer) {
  if (static_layer != static_layer_)
    for (auto& s : scenes_) s.reset();  // opened with the other choice
  static_layer_ = static_layer;
  std::vector<int> closed;
  for (int i : views)
    if (!scenes_[size_t(i)]) closed.push_back(i);
  for_each_view(closed, [&](int i) {
    const fs::path file = dir_ / lf_.views[size_t(i)].path;
    scenes_[size_t(i)] = std::make_unique<PifScene>(file, static_layer);
    PifScene& scene = *scenes_[size_t(i)];
    const PifHeader& h = scene.header();
    if (h.width != lf_.geometry.width || h.height != lf_.geometry.height)
      throw Error(file.string() + ": is " + std::to_string(h.width) + "x" +
                  std::to_string(h.height) + ", the light-field index says " +
                  std::to_string(lf_.geometry.width) + "x" + std::to_string(lf_.geometry.height));
    depth_[size_t(i)] = scene.depth();
  });
}

Image LightFieldViewer::view(std::span<const Light> lights, const NovelView& view,
                             LightFieldViewReport* report) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  LightFieldViewReport r;
  r.views_total = int(lf_.views.size());
  const bool replan = !planned_ || !same_geometry(*planned_, view);
  auto t_read = Clock::now();
  if (replan) {
    planned_.reset();
    views_needed_ = needed_views(lf_, view);
  }
  // The needed views' depth first: the plan says which of their pixels the blend samples, and
  // only those are relit.
  open_views(views_needed_, view.static_layer);
  r.views_relit = views_needed_;
  auto t_plan = Clock::now();
  r.load_ms = ms(t_read, t_plan);
  if (replan) {
    plan_blend(lf_, view, depth_, plan_);
    sampled_ = sampled_pixels(plan_, int(lf_.views.size()), lf_.geometry.width,
                              lf_.geometry.height);
    planned_ = view;
  }
  auto t_relight = Clock::now();
  std::vector<Image> relit(lf_.views.size());
  std::vector<int> sampled_views;  // a view whose every tap was dropped is not relit at all
  for (int i : views_needed_)
    if (!sampled_[size_t(i)].empty()) sampled_views.push_back(i);
  for_each_view(sampled_views, [&](int i) {
    scenes_[size_t(i)]->relight(lights, sampled_[size_t(i)].data(), relit[size_t(i)]);
  });
  auto t_blend = Clock::now();
  r.relight_ms = ms(t_relight, t_blend);
  Image out = blend_views(plan_, relit);
  r.blend_ms = ms(t_plan, t_relight) + ms(t_blend, Clock::now());
  r.replanned = replan;
  std::vector<BlendTap> taps = std::move(plan_.taps);  // the report's plan is without its taps
  r.plan = plan_;
  plan_.taps = std::move(taps);
  if (report) *report = std::move(r);
  return out;
}

std::vector<BlendTap> LightFieldViewer::release_taps() {
  planned_.reset();
  return std::move(plan_.taps);
}

void LightFieldViewer::reuse_taps(std::vector<BlendTap> taps) {
  planned_.reset();
  plan_.taps = std::move(taps);
}

Image relight_light_field_view(const fs::path& index, std::span<const Light> lights,
                               const NovelView& view, LightFieldViewReport* report) {
  // Kept between calls on this thread: the tap table of a 1024×768 view is 50 MB, and fresh
  // pages of it cost more than planning (page faults are dear on this VM).
  static thread_local std::vector<BlendTap> kept_taps;
  LightFieldViewer viewer(index);
  viewer.reuse_taps(std::move(kept_taps));
  Image out = viewer.view(lights, view, report);
  kept_taps = viewer.release_taps();
  return out;
}

}  // namespace plenillum
