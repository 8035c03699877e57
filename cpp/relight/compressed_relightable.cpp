// CompressedRelightable (see compressed_relightable.h).
#include "relight/compressed_relightable.h"

#include <algorithm>
#include <atomic>

#include <omp.h>

#include "container/pif_format.h"
#include "relight/environment.h"
#include "relight/relight.h"
#include "relight/scene_relight.h"
#include "relight/tile_relight.h"
#include "util/error.h"

namespace plenillum {

CompressedRelightable::CompressedRelightable(const std::filesystem::path& path, size_t cache_bytes)
    : source_(path.string()), reader_(path), cache_limit_(cache_bytes) {
  header_ = reader_.header();
  codec_ = reader_.codec();
  tiles_.resize(header_.tile_count());
  for (const auto& b : codec_.codebooks) compressed_bytes_ += b.codewords.size() * sizeof(float);
}

void CompressedRelightable::load_tile(int t) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  TileRef& ref = tiles_[t];
  if (ref.loaded) return;
  ref.payload = reader_.read_payload(t);
  pif::TilePayload split =
      pif::split_tile_payload(ref.payload.data(), ref.payload.size(), header_.tile_rect(t),
                              codec_, "tile " + std::to_string(t) + " of " + source_);
  ref.stored = split.header.stored;
  ref.body = size_t(split.body - ref.payload.data());
  ref.mask = std::move(split.mask);
  ref.loaded = true;
  compressed_bytes_ += ref.payload.size();
  mask_bytes_ += ref.mask.constant.size();
}

size_t CompressedRelightable::memory_in_use() const {
  std::lock_guard<std::mutex> lock(cache_mutex_);
  return compressed_bytes_ + mask_bytes_ + cache_bytes_;
}

void CompressedRelightable::clear_cache() {
  std::lock_guard<std::mutex> lock(cache_mutex_);
  cache_.clear();
  lru_.clear();
  cache_bytes_ = 0;
}

std::shared_ptr<const std::vector<uint8_t>> CompressedRelightable::unpacked_body(int tile) {
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    auto it = cache_.find(tile);
    if (it != cache_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second.second);
      ++stats_.cache_hits;
      return it->second.first;
    }
  }
  const TileRef& ref = tiles_[tile];
  const PifTileRect rect = header_.tile_rect(tile);
  const std::string where = "tile " + std::to_string(tile) + " of " + source_;
  std::vector<uint8_t> unpacked;
  if (codec_.kind == CodecKind::dct)
    unpacked = dct_unpack(ref.payload.data() + ref.body, ref.payload.size() - ref.body,
                          codec_.channels * ref.stored, rect.width, rect.height, where);
  else
    pif::unpack_body_into(ref.payload.data() + ref.body, ref.payload.size() - ref.body,
                          PifTileRect{0, 0, rect.width, rect.height}, ref.stored, codec_,
                          ref.mask, unpacked, where);
  auto stream = std::make_shared<const std::vector<uint8_t>>(std::move(unpacked));
  std::lock_guard<std::mutex> lock(cache_mutex_);
  if (stream->size() <= cache_limit_ && !cache_.count(tile)) {
    lru_.push_front(tile);
    cache_[tile] = {stream, lru_.begin()};
    cache_bytes_ += stream->size();
    while (cache_bytes_ > cache_limit_ && !lru_.empty()) {
      int victim = lru_.back();
      lru_.pop_back();
      cache_bytes_ -= cache_[victim].first->size();
      cache_.erase(victim);
    }
  }
  return stream;
}

std::shared_ptr<const std::vector<uint8_t>> CompressedRelightable::cached_body(int tile) {
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    TileRef& ref = tiles_[tile];
    if (!ref.relit) {
      ref.relit = true;
      return nullptr;
    }
  }
  return unpacked_body(tile);
}

void CompressedRelightable::relight_tile(int t, const ChannelWeights& weights,
                                         const uint8_t* needed, float* rgb) {
  const TileRef& ref = tiles_[t];
  const PifTileRect r = header_.tile_rect(t);
  const std::string where = "tile " + std::to_string(t) + " of " + source_;
  // DCT tiles and raw tiles with constant pixels are unpacked before they are relit.
  const bool dct = codec_.kind == CodecKind::dct;
  const bool unpacks = dct || (codec_.kind == CodecKind::raw && !ref.mask.empty());
  if (ref.stored == 0)
    std::fill(rgb, rgb + size_t(r.width) * r.height * 3, 0.f);  // black under every light
  else if (auto body = unpacks ? cached_body(t) : nullptr)
    dct ? relight_dct_stream(*body, r.width, r.height, ref.stored, codec_, weights, rgb, where,
                             ref.mask, needed)
        : relight_raw_body(*body, r.width, r.height, ref.stored, codec_, weights, rgb, where,
                           needed);
  else
    relight_coded_tile(ref.payload.data() + ref.body, ref.payload.size() - ref.body, r.width,
                       r.height, ref.stored, codec_, weights, rgb, where, ref.mask, needed);
}

template <class Put>
void CompressedRelightable::relight_tiles(const std::vector<int>& tiles,
                                          const ChannelWeights& weights, const uint8_t* needed,
                                          int threads, Put put) {
  stats_ = {int(tiles.size()), 0};
  std::atomic<bool> failed{false};
  std::string failure;
  if (threads <= 0) threads = omp_get_max_threads();
#pragma omp parallel num_threads(threads)
  {
    std::vector<float> rgb;
    std::vector<uint8_t> local;  // the tile's part of `needed`
#pragma omp for schedule(dynamic)
    for (size_t i = 0; i < tiles.size(); ++i) {
      const int t = tiles[i];
      const PifTileRect r = header_.tile_rect(t);
      rgb.assign(size_t(r.width) * r.height * 3, 0.f);
      if (needed) {
        local.resize(size_t(r.width) * r.height);
        for (int y = 0; y < r.height; ++y)
          std::copy_n(needed + size_t(r.y0 + y) * header_.width + r.x0, r.width,
                      local.data() + size_t(y) * r.width);
      }
      try {
        // Read here, one tile at a time under the reader's lock: one thread reads while the
        // others relight (reading a raw or DCT file's tiles was a sixth of a relight, serial).
        load_tile(t);
        relight_tile(t, weights, needed ? local.data() : nullptr, rgb.data());
      } catch (const std::exception& e) {
#pragma omp critical
        if (!failed.exchange(true)) failure = e.what();
        continue;
      }
      put(t, r, rgb.data());
    }
  }
  if (failed) throw Error(failure);
}

Image CompressedRelightable::relight(std::span<const Light> lights, PixelWindow w, int threads) {
  if (w.width == 0 || w.height == 0) w = {0, 0, header_.width, header_.height};
  if (w.x0 < 0 || w.y0 < 0 || w.width < 0 || w.height < 0 || w.x0 + w.width > header_.width ||
      w.y0 + w.height > header_.height)
    throw Error(source_ + ": window " + std::to_string(w.width) + "x" + std::to_string(w.height) +
                "+" + std::to_string(w.x0) + "+" + std::to_string(w.y0) + " is outside the " +
                std::to_string(header_.width) + "x" + std::to_string(header_.height) + " image");
  if (any_positional(lights))
    throw Error(source_ + ": point, spot, projector and area lights need every pixel's surface "
                "point; relight them with relight_scene (the CLI does)");
  const ChannelWeights weights = fold_distant_lights(lights, header_.lmax);  // + environments
  Image out(w.width, w.height, 3);
  std::vector<int> touched;
  for (int t = 0; t < header_.tile_count(); ++t) {
    PifTileRect r = header_.tile_rect(t);
    if (r.x0 < w.x0 + w.width && r.x0 + r.width > w.x0 && r.y0 < w.y0 + w.height &&
        r.y0 + r.height > w.y0)
      touched.push_back(t);
  }
  relight_tiles(
      touched, weights, nullptr, threads, [&](int, const PifTileRect& r, const float* tile) {
        const int x0 = std::max(r.x0, w.x0), x1 = std::min(r.x0 + r.width, w.x0 + w.width);
        for (int y = std::max(r.y0, w.y0); y < std::min(r.y0 + r.height, w.y0 + w.height); ++y)
          std::copy(tile + (size_t(y - r.y0) * r.width + (x0 - r.x0)) * 3,
                    tile + (size_t(y - r.y0) * r.width + (x1 - r.x0)) * 3,
                    &out.at(x0 - w.x0, y - w.y0, 0));
      });
  return out;
}

void CompressedRelightable::relight_pixels(const ChannelWeights& weights, const uint8_t* needed,
                                           Image& out, int threads) {
  if (out.width != header_.width || out.height != header_.height || out.channels != 3)
    out = Image(header_.width, header_.height, 3);
  std::vector<int> touched;
  for (int t = 0; t < header_.tile_count(); ++t)
    if (header_.tile_is_needed(t, needed)) touched.push_back(t);
  relight_tiles(touched, weights, needed, threads,
                [&](int, const PifTileRect& r, const float* tile) {
                  for (int y = 0; y < r.height; ++y)
                    std::copy_n(tile + size_t(y) * r.width * 3, size_t(r.width) * 3,
                                &out.at(r.x0, r.y0 + y, 0));
                });
}

}  // namespace plenillum
