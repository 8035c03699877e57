// A relightable image kept compressed in memory (the seed's future work, §VIII): the .pif's tile
// payloads are read the first time a relight needs them and held as they are in the file, and a
// relight decodes only the tiles its window (or a view's pixels) touches — DCT tiles are relit
// in the DCT domain, never decoded to maps. A bounded LRU cache keeps the unpacked bodies of
// recently used tiles (DCT streams after zstd; raw planes with their constant pixels restored).
// Memory in use is the payloads read plus the cache: a small multiple of the compressed size,
// not of the decoded maps.
#pragma once

#include <filesystem>
#include <list>
#include <mutex>
#include <span>
#include <unordered_map>
#include <vector>

#include "container/constant_pixels.h"
#include "container/pif.h"
#include "image/image.h"
#include "light/lights.h"
#include "relight/relight.h"

namespace plenillum {

struct PixelWindow {
  int x0 = 0, y0 = 0, width = 0, height = 0;  // width/height 0: the whole image
};

struct RelightStats {
  int tiles_touched = 0;
  int cache_hits = 0;
};

class CompressedRelightable {
 public:
  explicit CompressedRelightable(const std::filesystem::path& path,
                                 size_t cache_bytes = size_t(64) << 20);

  const PifHeader& header() const { return header_; }
  const CodecConfig& codec() const { return codec_; }
  // Relights the window (default: everything) under directional lights; the image has the
  // window's size. Tiles are relit in parallel on `threads` threads (0: OpenMP's default).
  Image relight(std::span<const Light> lights, PixelWindow window = {}, int threads = 0);
  // Relights, by `weights`, the pixels where needed[y·width + x] is 1 (null: every pixel) into
  // `out` (the image's size, RGB; made so when it is not): only the tiles with a needed pixel
  // are read and relit, and in them only the needed pixels' blocks (DCT) or row spans (raw).
  // Other pixels of `out` hold unspecified values.
  void relight_pixels(const ChannelWeights& weights, const uint8_t* needed, Image& out,
                      int threads = 0);
  const RelightStats& last_stats() const { return stats_; }
  // The open file, for its depth and shadow sections.
  PifReader& reader() { return reader_; }

  size_t compressed_bytes() const { return compressed_bytes_; }  // payloads read so far
  size_t memory_in_use() const;  // payloads + unpacked masks + cache
  void clear_cache();

 private:
  struct TileRef {
    bool loaded = false;
    bool relit = false;  // relit at least once (its unpacked body is cached from the second time)
    int stored = 0;
    std::vector<uint8_t> payload;  // tile header included, CRC already verified
    size_t body = 0;               // offset of the codec's body (after header and mask)
    pif::TileMask mask;            // constant pixels (empty without a mask)
  };
  // The tile's unpacked body (a DCT tile's stream after zstd; a raw tile's planes with its
  // constant pixels' values restored), from the cache or freshly unpacked (and then cached).
  std::shared_ptr<const std::vector<uint8_t>> unpacked_body(int tile);
  // The cached body of a tile, or null when the tile was never relit before (its first relight
  // unpacks into the thread's scratch instead: a single relight allocates nothing per tile, and
  // only tiles relit again are worth their cache memory).
  std::shared_ptr<const std::vector<uint8_t>> cached_body(int tile);
  // Reads tile t's payload unless it was read before (under reader_mutex_: the reader is a
  // stream; any thread may call it).
  void load_tile(int t);
  // Relights tile t by `weights` into `rgb` ([y][x][3] of the tile); `needed` as for
  // relight_coded_tile.
  void relight_tile(int t, const ChannelWeights& weights, const uint8_t* needed, float* rgb);
  // Relights `tiles` in parallel; put(t, rect, rgb) copies each tile's result out.
  template <class Put>
  void relight_tiles(const std::vector<int>& tiles, const ChannelWeights& weights,
                     const uint8_t* needed, int threads, Put put);

  std::string source_;
  PifReader reader_;
  PifHeader header_;
  CodecConfig codec_;
  std::vector<TileRef> tiles_;
  size_t compressed_bytes_ = 0;
  size_t mask_bytes_ = 0;  // the unpacked masks (one byte per masked tile's pixel)
  RelightStats stats_;

  size_t cache_limit_;
  std::mutex reader_mutex_;  // the reader and the payloads' bookkeeping
  mutable std::mutex cache_mutex_;
  std::list<int> lru_;  // most recent first
  std::unordered_map<int, std::pair<std::shared_ptr<const std::vector<uint8_t>>,
                                    std::list<int>::iterator>> cache_;
  size_t cache_bytes_ = 0;
};

}  // namespace plenillum
