// load_capture (see capture_stack.h): the manifest plus every frame through OpenImageIO,
// validated frame by frame, read by two threads. Skipped directions stay exactly zero.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>

#include "capture/capture_stack.h"
#include "image/image_io.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

constexpr const char* kChannelNames[] = {"R", "G", "B"};

// Copies RGB into `dst`; non-finite values are an Error unless `allow`, then zero and counted.
size_t copy_checked(const Image& image, const fs::path& file, bool allow, float* dst) {
  size_t replaced = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c) {
        float v = image.at(x, y, c);
        if (!std::isfinite(v)) {
          if (!allow)
            throw Error(file.string() + ": pixel (x=" + std::to_string(x) +
                        ", y=" + std::to_string(y) + ") channel " + kChannelNames[c] + " is " +
                        (std::isnan(v) ? "NaN" : (v > 0 ? "+Inf" : "-Inf")) +
                        " (load with allow_nonfinite to replace such values by 0)");
          v = 0;
          ++replaced;
        }
        *dst++ = v;
      }
  return replaced;
}

// Reads one frame into its slot of the stack; returns how many values it replaced.
size_t load_frame(const CaptureStack& stack, int i, bool allow_nonfinite, float* dst) {
  const FrameEntry& entry = stack.manifest.frames[i];
  fs::path file = stack.dir / entry.file;
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw Error(file.string() + ": missing frame for " + describe_grid_direction(stack.grid, i) +
                " (render it, or mark it skipped in the manifest)");
  ImageSpecInfo spec = read_image_spec(file);
  if (spec.width != stack.width || spec.height != stack.height)
    throw Error(file.string() + ": frame is " + std::to_string(spec.width) + "x" +
                std::to_string(spec.height) + " but the manifest's image size is " +
                std::to_string(stack.width) + "x" + std::to_string(stack.height));
  Image image = read_image_channels(file, 3);
  return copy_checked(image, file, allow_nonfinite, dst);
}

// The depth file: channel 0 of an image of the capture's size, distances ≥ 0; +Inf → 1e10.
std::vector<float> load_depth(const CaptureStack& stack, const std::string& name) {
  fs::path file = stack.dir / name;
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw Error(file.string() + ": the manifest's depth_file is missing (render the depth pass "
                "again, or remove depth_file from the manifest)");
  ImageSpecInfo spec = read_image_spec(file);
  if (spec.width != stack.width || spec.height != stack.height)
    throw Error(file.string() + ": depth image is " + std::to_string(spec.width) + "x" +
                std::to_string(spec.height) + " but the manifest's image size is " +
                std::to_string(stack.width) + "x" + std::to_string(stack.height));
  Image image = read_image_channels(file, 1);
  std::vector<float> depth(stack.pixels());
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      float d = image.at(x, y, 0);
      if (std::isnan(d) || d < 0)
        throw Error(file.string() + ": depth pixel (x=" + std::to_string(x) + ", y=" +
                    std::to_string(y) + ") is " + std::to_string(d) +
                    " (a distance along the ray must be ≥ 0)");
      depth[size_t(y) * image.width + x] = std::isinf(d) ? 1e10f : d;
    }
  return depth;
}

}  // namespace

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
  if (stack.manifest.depth_file) stack.depth = load_depth(stack, *stack.manifest.depth_file);

  std::vector<int> todo;
  for (int i = 0; i < n; ++i)
    if (!stack.manifest.frames[i].skipped) todo.push_back(i);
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
#pragma omp parallel for num_threads(2) schedule(dynamic, 1)
  for (long k = 0; k < total; ++k) {
    if (stop.load() || k > first_failure.load()) continue;
    int i = todo[k];
    try {
      replaced += load_frame(stack, i, options.allow_nonfinite, stack.frame(i));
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
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  if (cancelled) std::rethrow_exception(cancelled);
  report_progress(options.progress, total, total, "loading frames");
  stack.nonfinite_replaced = replaced.load();
  return stack;
}

}  // namespace plenillum
