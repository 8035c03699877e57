// libFuzzer target for the .pif reader (PifReader: magic, version, header, index, sections, every
// tile) and for the tile relight that `relight` and `view` run on the same payloads. Each input is read twice: as it is, and with its checksums recomputed so the mutations
// also reach the header parser, the index checks and the tile decoders behind the CRCs. The only
// acceptable outcome for any bytes is a decoded file or a plenillum::Error.
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "container/pif.h"
#include "container/pif_format.h"
#include "relight/tile_relight.h"
#include "util/error.h"

namespace {

namespace fs = std::filesystem;
using plenillum::pif::crc32_of;
using plenillum::pif::get_u32;
using plenillum::pif::get_u64;

// The reader opens paths, so each input goes through one scratch file per process (tmpfs if any).
const fs::path& scratch_path() {
  static const fs::path path = [] {
    fs::path dir = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    return dir / ("plenillum_fuzz_pif_" + std::to_string(::getpid()) + ".pif");
  }();
  return path;
}

void put_u32_at(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = uint8_t(v >> (8 * i));
}

// Recomputes the header, index and tile checksums where the layout lets us find them.
void fix_checksums(std::vector<uint8_t>& b) {
  if (b.size() < 16) return;
  const uint64_t header_len = get_u32(b.data() + 12);
  uint64_t at = 16;
  if (header_len + 4 > b.size() - at) return;
  put_u32_at(b, at + header_len, crc32_of(b.data() + at, header_len));
  at += header_len + 4;
  if (b.size() - at < 8) return;
  const uint64_t count = get_u64(b.data() + at);
  const uint64_t entry_bytes = plenillum::pif::kIndexEntryBytes;
  if (count > (b.size() - at - 8) / entry_bytes) return;
  const uint64_t covered = 8 + count * entry_bytes;
  if (b.size() - at < covered + 4) return;
  for (uint64_t t = 0; t < count; ++t) {
    uint8_t* e = b.data() + at + 8 + t * entry_bytes;
    const uint64_t offset = get_u64(e), size = get_u64(e + 8);
    if (offset <= b.size() && size <= b.size() - offset)
      put_u32_at(b, size_t(e + 16 - b.data()), crc32_of(b.data() + offset, size));
  }
  put_u32_at(b, at + covered, crc32_of(b.data() + at, covered));
}

// Decoding allocates what the header describes; a valid but huge file is the streaming reader's
// business, not this target's, so tiles are decoded only when the maps fit in 64 MiB.
constexpr uint64_t kMaxDecodedBytes = 64ull << 20;

// Every tile relit the way `relight` and `view` do (relight/tile_relight.h: the DCT stream
// parsed in the DCT domain, raw and VQ bodies as stored), whole and at every other pixel.
void relight_every_tile(plenillum::PifReader& reader) {
  const plenillum::PifHeader& h = reader.header();
  plenillum::ChannelWeights weights;
  weights.lmax = h.lmax;
  for (auto& w : weights.w) w.assign(size_t((h.lmax + 1) * (h.lmax + 1)), 0.5f);
  for (int t = 0; t < h.tile_count(); ++t) {
    const std::vector<uint8_t> payload = reader.read_payload(t);
    const plenillum::PifTileRect rect = h.tile_rect(t);
    const std::string where = "tile " + std::to_string(t);
    plenillum::pif::TilePayload tile = plenillum::pif::split_tile_payload(
        payload.data(), payload.size(), rect, reader.codec(), where);
    std::vector<float> rgb(size_t(rect.width) * rect.height * 3);
    std::vector<uint8_t> needed(size_t(rect.width) * rect.height);
    for (size_t i = 0; i < needed.size(); ++i) needed[i] = i % 2;
    const uint8_t* masks[] = {nullptr, needed.data()};
    for (const uint8_t* mask : masks)
      plenillum::relight_coded_tile(tile.body, tile.body_size, rect.width, rect.height,
                                    tile.header.stored, reader.codec(), weights, rgb.data(), where,
                                    tile.mask, mask);
  }
}

void read_everything(const std::vector<uint8_t>& bytes) {
  {
    std::ofstream out(scratch_path(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  }
  try {
    plenillum::PifReader reader(scratch_path());
    (void)plenillum::describe_pif(reader);
    const plenillum::PifHeader& h = reader.header();
    const uint64_t decoded = uint64_t(h.width) * h.height * h.channels *
                             uint64_t((h.lmax + 1) * (h.lmax + 1)) * sizeof(float);
    if (decoded <= kMaxDecodedBytes) {
      (void)reader.read_all();
      relight_every_tile(reader);
    }
  } catch (const plenillum::Error&) {
    // A clear error is the expected answer to corrupt bytes.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> bytes(data, data + size);
  read_everything(bytes);
  fix_checksums(bytes);
  read_everything(bytes);
  return 0;
}
