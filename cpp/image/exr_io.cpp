// EXR reading and writing with OpenEXR (see exr_io.h).
#include "image/exr_io.h"

#include <ImathBox.h>
#include <half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <ImfThreading.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cstring>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

// -1 until a caller sets it; the first read or write then uses one thread per core, as
// OpenImageIO's default did.
std::atomic<int> requested_threads{-1};
std::once_flag default_threads_once;

void ensure_thread_pool() {
  std::call_once(default_threads_once, [] {
    if (requested_threads.load() < 0)
      Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
  });
}

bool iequals(const std::string& a, const char* b) {
  if (a.size() != std::strlen(b)) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

// OpenImageIO's rank of a channel within its layer: colour, then alpha, then depth, then the rest.
int channel_rank(const std::string& suffix) {
  static const std::array<std::vector<const char*>, 6> groups{{{"R", "Red"},
                                                               {"G", "Green"},
                                                               {"B", "Blue"},
                                                               {"real", "imag"},
                                                               {"A", "Alpha"},
                                                               {"Z", "depth", "Zback"}}};
  for (size_t g = 0; g < groups.size(); ++g)
    for (const char* name : groups[g])
      if (iequals(suffix, name)) return int(g);
  return int(groups.size());
}

// The file's channel names in OpenImageIO's order: by layer (the part before the last '.'), then
// rank, then the file's own (alphabetical) order.
std::vector<std::string> ordered_channels(const Imf::ChannelList& list, const fs::path& path) {
  struct Named {
    std::string name, layer;
    int rank, order;
  };
  std::vector<Named> channels;
  for (auto it = list.begin(); it != list.end(); ++it) {
    std::string name = it.name();
    if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
      throw Error(path.string() + ": channel " + name +
                  " is subsampled, which plenillum does not read (save full-resolution channels)");
    size_t dot = name.rfind('.');
    std::string layer = dot == std::string::npos ? "" : name.substr(0, dot);
    std::string suffix = dot == std::string::npos ? name : name.substr(dot + 1);
    channels.push_back({name, layer, channel_rank(suffix), int(channels.size())});
  }
  std::stable_sort(channels.begin(), channels.end(), [](const Named& a, const Named& b) {
    if (a.layer != b.layer) return a.layer < b.layer;
    if (a.rank != b.rank) return a.rank < b.rank;
    return a.order < b.order;
  });
  std::vector<std::string> names;
  for (const Named& c : channels) names.push_back(c.name);
  return names;
}

// Every OpenEXR failure (Iex exceptions derive from std::exception) as an Error naming the file.
template <class F>
auto with_exr_errors(const fs::path& path, const std::string& doing, F&& body) {
  try {
    return body();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path.string() + ": " + doing + ": " + e.what());
  }
}

}  // namespace

bool has_exr_magic(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[4] = {};
  if (!in.read(reinterpret_cast<char*>(magic), 4)) return false;
  return magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
}

ExrSpec read_exr_spec(const fs::path& path) {
  ensure_thread_pool();
  return with_exr_errors(path, "cannot read image", [&] {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    ExrSpec spec;
    spec.width = dw.max.x - dw.min.x + 1;
    spec.height = dw.max.y - dw.min.y + 1;
    spec.channels = int(ordered_channels(file.header().channels(), path).size());
    return spec;
  });
}

void read_exr_rows(const fs::path& path, int y0, int y1, int channels, float* dst) {
  ensure_thread_pool();
  with_exr_errors(path, "cannot read pixels (truncated or corrupt file?)", [&] {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const int width = dw.max.x - dw.min.x + 1;
    const std::vector<std::string> names = ordered_channels(file.header().channels(), path);
    const size_t x_stride = sizeof(float) * size_t(channels);
    const Imath::V2i origin(dw.min.x, dw.min.y + y0);
    Imf::FrameBuffer frame;
    for (int c = 0; c < channels; ++c)
      frame.insert(names.at(size_t(c)),
                   Imf::Slice::Make(Imf::FLOAT, dst + c, origin, width, y1 - y0, x_stride,
                                    x_stride * size_t(width)));
    file.setFrameBuffer(frame);
    file.readPixels(dw.min.y + y0, dw.min.y + y1 - 1);
    return 0;
  });
}

void write_exr(const fs::path& file, const fs::path& target, const Image& image, bool as_half) {
  ensure_thread_pool();
  static const char* const kNames[] = {"R", "G", "B", "A"};
  std::vector<std::string> names;
  for (int c = 0; c < image.channels; ++c)
    names.push_back(image.channels == 1 ? "Y" : c < 4 ? kNames[c] : "channel" + std::to_string(c));
  std::ofstream os(file, std::ios::binary | std::ios::trunc);
  if (!os) throw Error(target.string() + ": cannot create file");
  with_exr_errors(target, "cannot write pixels", [&] {
    Imf::Header header(image.width, image.height);
    // Run-length coding: a 512×256 float relight is written in 9 ms with 2 threads, against
    // 18 ms for zlib's fastest level (a fifth of a `plenillum relight` run), for a file 13 %
    // larger (847 KB against 748 KB); PIZ took 47 ms, ZIPS 83 ms. Every EXR reader reads it.
    header.compression() = Imf::RLE_COMPRESSION;
    const Imf::PixelType type = as_half ? Imf::HALF : Imf::FLOAT;
    for (const std::string& name : names) header.channels().insert(name, Imf::Channel(type));
    // OpenEXR converts pixel types on reading only: half output is written from halves.
    std::vector<half> halves(as_half ? image.pixels.size() : 0);
    for (size_t i = 0; i < halves.size(); ++i) halves[i] = half(image.pixels[i]);
    const char* base = as_half ? reinterpret_cast<const char*>(halves.data())
                               : reinterpret_cast<const char*>(image.pixels.data());
    const size_t value = as_half ? sizeof(half) : sizeof(float);
    const size_t x_stride = value * size_t(image.channels);
    Imf::FrameBuffer frame;
    for (int c = 0; c < image.channels; ++c)
      frame.insert(names[size_t(c)], Imf::Slice(type, const_cast<char*>(base + value * size_t(c)),
                                                x_stride, x_stride * size_t(image.width)));
    Imf::StdOFStream stream(os, file.c_str());
    Imf::OutputFile out(stream, header, Imf::globalThreadCount());
    out.setFrameBuffer(frame);
    out.writePixels(image.height);
    return 0;
  });  // OutputFile's destructor has written the line offset table by now
  os.close();
  if (!os) throw Error(target.string() + ": cannot finish file (disk full?)");
}

void set_exr_threads(int threads) {
  requested_threads = threads;
  // OpenEXR's count is the pool's size beside the caller, and 0 means "no pool": one decoding
  // thread is best the caller itself.
  Imf::setGlobalThreadCount(threads == 1  ? 0
                            : threads > 1 ? threads
                                          : int(std::max(1u, std::thread::hardware_concurrency())));
}

}  // namespace plenillum
