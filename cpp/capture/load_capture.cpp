// load_capture (see capture_stack.h) and its pieces (load_capture.h): the manifest plus every
// frame (and, when asked, every unshadowed frame; EXR through OpenEXR, see image_io.h),
// validated frame by frame, read in parallel by OpenMP's threads (OMP_NUM_THREADS). Skipped
// directions stay exactly zero.
#include "capture/load_capture.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>

#include "capture/capture_stack.h"
#include "image/image_io.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

constexpr const char* kChannelNames[] = {"R", "G", "B"};

// The one size check of frames and the depth image: `what` is "frame" or "depth image".
void check_image_size(const fs::path& file, const Manifest& m, const char* what) {
  ImageSpecInfo spec = read_image_spec(file);
  if (spec.width != m.width || spec.height != m.height)
    throw Error(file.string() + ": " + what + " is " + std::to_string(spec.width) + "x" +
                std::to_string(spec.height) + " but the manifest's image size is " +
                std::to_string(m.width) + "x" + std::to_string(m.height));
  const int need = std::string(what) == "frame" ? 3 : 1;
  if (spec.channels < need)
    throw Error(file.string() + ": has " + std::to_string(spec.channels) + " channel" +
                (spec.channels == 1 ? "" : "s") + ", needs at least " + std::to_string(need) +
                (need == 3 ? " (RGB)" : ""));
}

std::string describe_value(float v) { return std::isnan(v) ? "NaN" : (v > 0 ? "+Inf" : "-Inf"); }

}  // namespace

void check_frame_file(const fs::path& dir, const Manifest& manifest, const SphereGrid& grid, int i,
                      FramePass pass) {
  fs::path file = dir / frame_pass_file(manifest, i, pass).file;
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw Error(file.string() + ": missing " + frame_pass_name(pass) + " for " +
                describe_grid_direction(grid, i) +
                " (render it, or mark it skipped in the manifest)");
  check_image_size(file, manifest, "frame");
}

size_t read_frame_rows(const fs::path& file, int y0, int y1, int width, bool allow_nonfinite,
                       float* dst) {
  read_image_rows(file, y0, y1, 3, dst);
  size_t replaced = 0;
  const size_t n = size_t(y1 - y0) * width * 3;
  for (size_t i = 0; i < n; ++i) {
    if (std::isfinite(dst[i])) continue;
    if (!allow_nonfinite) {
      const size_t pixel = i / 3;
      throw Error(file.string() + ": pixel (x=" + std::to_string(pixel % width) + ", y=" +
                  std::to_string(y0 + pixel / width) + ") channel " + kChannelNames[i % 3] +
                  " is " + describe_value(dst[i]) +
                  " (load with allow_nonfinite to replace such values by 0)");
    }
    dst[i] = 0;
    ++replaced;
  }
  return replaced;
}

std::vector<float> load_capture_depth(const fs::path& dir, const Manifest& manifest) {
  if (!manifest.depth_file) return {};
  fs::path file = dir / *manifest.depth_file;
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw Error(file.string() + ": the manifest's depth_file is missing (render the depth pass "
                "again, or remove depth_file from the manifest)");
  check_image_size(file, manifest, "depth image");
  Image image = read_image_channels(file, 1);
  std::vector<float> depth(size_t(image.width) * image.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      float d = image.at(x, y, 0);
      if (std::isnan(d) || d < 0)
        throw Error(file.string() + ": depth pixel (x=" + std::to_string(x) + ", y=" +
                    std::to_string(y) + ") is " + std::to_string(d) +
                    " (a distance along the ray must be ≥ 0)");
      depth[size_t(y) * image.width + x] = std::isinf(d) ? kNoSurfaceDepth : d;
    }
  return depth;
}

std::vector<float> load_capture_static(const fs::path& dir, const Manifest& manifest) {
  if (!manifest.static_file) return {};
  fs::path file = dir / *manifest.static_file;
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw Error(file.string() + ": the manifest's static_file is missing (capture again to "
                "render the static layer, or remove static_file from the manifest)");
  check_image_size(file, manifest, "frame");
  std::vector<float> layer(size_t(manifest.width) * manifest.height * 3);
  read_frame_rows(file, 0, manifest.height, manifest.width, false, layer.data());
  return layer;
}

void subtract_static_rows(const std::vector<float>& layer, int y0, int y1, int width, float* dst) {
  if (layer.empty()) return;
  const float* s = layer.data() + size_t(y0) * width * 3;
  const size_t n = size_t(y1 - y0) * width * 3;
  for (size_t i = 0; i < n; ++i) dst[i] = std::max(0.f, dst[i] - s[i]);
}

CaptureStack load_capture(const fs::path& dir, const LoadOptions& options) {
  CaptureStack stack;
  std::error_code ec;
  stack.dir = fs::is_directory(dir, ec) ? dir : dir.parent_path();
  stack.manifest = read_manifest(dir);
  stack.grid = SphereGrid(stack.manifest.grid);
  stack.width = stack.manifest.width;
  stack.height = stack.manifest.height;
  const int n = stack.grid.size();
  stack.samples.assign(size_t(n) * stack.frame_floats(), 0.f);
  stack.depth = load_capture_depth(stack.dir, stack.manifest);
  stack.static_layer = load_capture_static(stack.dir, stack.manifest);
  const bool twins = options.unshadowed && stack.manifest.has_unshadowed();
  if (twins) stack.unshadowed.assign(stack.samples.size(), 0.f);

  // Every image to read: the frames, then their unshadowed twins when asked for.
  struct FrameToRead {
    int index;
    FramePass pass;
    float* dst;
  };
  std::vector<FrameToRead> todo;
  for (FramePass pass : {FramePass::shadowed, FramePass::unshadowed}) {
    if (pass == FramePass::unshadowed && !twins) continue;
    std::vector<float>& dst = pass == FramePass::shadowed ? stack.samples : stack.unshadowed;
    for (int i = 0; i < n; ++i)
      if (!frame_pass_file(stack.manifest, i, pass).skipped)
        todo.push_back({i, pass, dst.data() + size_t(i) * stack.frame_floats()});
  }
  const long total = long(todo.size());
  report_progress(options.progress, 0, total, "loading frames");

  // Errors cannot leave an OpenMP loop: each iteration records its own, and the first failing
  // frame in grid order is reported, so the message does not depend on thread timing. Progress
  // is reported from the calling thread only (thread 0), so callbacks need not be thread-safe.
  std::vector<std::exception_ptr> errors(todo.size());
  std::atomic<long> done{0};
  std::atomic<bool> stop{false};           // cancelled: skip everything left
  std::atomic<long> first_failure{total};  // frames after a failure need not be read
  std::atomic<size_t> replaced{0};
  std::exception_ptr cancelled;
#pragma omp parallel
  {
#pragma omp for schedule(dynamic, 1)
    for (long k = 0; k < total; ++k) {
      if (stop.load() || k > first_failure.load()) continue;
      const FrameToRead& image = todo[k];
      try {
        check_frame_file(stack.dir, stack.manifest, stack.grid, image.index, image.pass);
        replaced += read_frame_rows(
            stack.dir / frame_pass_file(stack.manifest, image.index, image.pass).file, 0,
            stack.height, stack.width, options.allow_nonfinite, image.dst);
        subtract_static_rows(stack.static_layer, 0, stack.height, stack.width, image.dst);
      } catch (...) {
        errors[k] = std::current_exception();
        long seen = first_failure.load();
        while (k < seen && !first_failure.compare_exchange_weak(seen, k)) {
        }
      }
      long now = ++done;
      if (omp_get_thread_num() == 0 && !stop.load() && first_failure.load() == total) {
        try {
          report_progress(options.progress, now, total, "loading frames");
        } catch (...) {
          cancelled = std::current_exception();
          stop = true;
        }
      }
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  if (cancelled) std::rethrow_exception(cancelled);
  report_progress(options.progress, total, total, "loading frames");
  stack.nonfinite_replaced = replaced.load();
  return stack;
}

}  // namespace plenillum
