// The .pif container: bit-exact round trips, single-tile decoding, the byte layout of
// docs/format.md parsed by hand with zlib, and clean Errors for every corrupt or truncated file.
#include "container/pif.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstring>
#include <fstream>
#include <random>

#include "pif_bytes.h"
#include "shadow/shadow_layer.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct PifScratch {
  fs::path dir;
  explicit PifScratch(const std::string& name)
      : dir(fs::temp_directory_path() / ("plenillum_pif_" + name + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~PifScratch() { fs::remove_all(dir); }
};

CoefficientMaps random_maps(int w, int h, int lmax, int channels, unsigned seed) {
  CoefficientMaps m(w, h, lmax, channels);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.f, 3.f);
  for (float& v : m.data) v = n(rng);
  m.data[1] = -0.f;
  m.data[2] = 1e-42f;  // a denormal survives too
  return m;
}

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
  return b[at] | b[at + 1] << 8 | b[at + 2] << 16 | uint32_t(b[at + 3]) << 24;
}
uint64_t u64(const std::vector<uint8_t>& b, size_t at) {
  return u32(b, at) | uint64_t(u32(b, at + 4)) << 32;
}
void set_u64(std::vector<uint8_t>& b, size_t at, uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = uint8_t(v >> (8 * i));
}
uint32_t zcrc(const uint8_t* p, size_t n) {
  return uint32_t(crc32(crc32(0, nullptr, 0), p, uInt(n)));
}


#define EXPECT_CONTAINS(msg, text) \
  EXPECT_NE(std::string(msg).find(text), std::string::npos) << "got: " << (msg)

const json kMeta = {{"renderer", {{"name", "povray"}, {"version", "3.7"}}},
                    {"grid", {{"n_theta", 10}, {"n_phi", 20}}},
                    {"fit", {{"method", "quadrature"}}}};

TEST(Pif, RoundTripIsBitExact) {
  PifScratch s("rt");
  CoefficientMaps maps = random_maps(37, 21, 2, 3, 1);
  write_pif(s.dir / "a.pif", maps, kMeta, {8});
  PifContents back = read_pif(s.dir / "a.pif");
  EXPECT_EQ(back.header.width, 37);
  EXPECT_EQ(back.header.height, 21);
  EXPECT_EQ(back.header.lmax, 2);
  EXPECT_EQ(back.header.channels, 3);
  EXPECT_EQ(back.header.tile_size, 8);
  EXPECT_EQ(back.header.tile_count(), 5 * 3);
  EXPECT_EQ(back.header.codec, "raw");
  EXPECT_EQ(back.header.meta, kMeta);
  ASSERT_EQ(back.maps.data.size(), maps.data.size());
  EXPECT_EQ(std::memcmp(back.maps.data.data(), maps.data.data(), maps.data.size() * 4), 0);
  int files = 0;
  for (const auto& e : fs::directory_iterator(s.dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);  // no temporary left behind
}

TEST(Pif, OneTileDecodesExactlyItsRegion) {
  PifScratch s("tile");
  CoefficientMaps maps = random_maps(37, 21, 3, 3, 2);
  write_pif(s.dir / "a.pif", maps, kMeta, {8});
  PifReader reader(s.dir / "a.pif");
  const int tile = 9;  // tiles_x = 5: column 4 (the 5-pixel-wide edge), row 1
  PifTileRect r = reader.header().tile_rect(tile);
  EXPECT_EQ(r.x0, 32);
  EXPECT_EQ(r.y0, 8);
  EXPECT_EQ(r.width, 5);
  EXPECT_EQ(r.height, 8);
  CoefficientMaps part(37, 21, 3, 3);
  reader.decode_tile(tile, part);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < maps.count(); ++k)
      for (int y = 0; y < 21; ++y)
        for (int x = 0; x < 37; ++x) {
          bool inside = x >= r.x0 && x < r.x0 + r.width && y >= r.y0 && y < r.y0 + r.height;
          float want = inside ? maps.map(c, k)[y * 37 + x] : 0.f;
          ASSERT_EQ(part.map(c, k)[y * 37 + x], want) << c << " " << k << " " << x << " " << y;
        }
  CoefficientMaps wrong(36, 21, 3, 3);
  EXPECT_THROW(reader.decode_tile(tile, wrong), Error);
  EXPECT_THROW(reader.decode_tile(15, part), Error);
}

// The layout of docs/format.md, read by hand.
TEST(Pif, ByteLayoutIsAsDocumented) {
  PifScratch s("layout");
  CoefficientMaps maps = random_maps(10, 6, 1, 3, 3);
  write_pif(s.dir / "a.pif", maps, kMeta, {4});
  std::vector<uint8_t> b = file_bytes(s.dir / "a.pif");
  ASSERT_EQ(std::memcmp(b.data(), "\x89PIF\r\n\x1a\n", 8), 0);
  EXPECT_EQ(u32(b, 8), 3u);
  uint32_t hlen = u32(b, 12);
  json header = json::parse(std::string(b.begin() + 16, b.begin() + 16 + hlen));
  EXPECT_EQ(header["width"], 10);
  EXPECT_EQ(header["codec"], "raw");
  EXPECT_EQ(header["meta"], kMeta);
  EXPECT_EQ(u32(b, 16 + hlen), zcrc(b.data() + 16, hlen));
  size_t at = 20 + hlen;
  uint64_t tiles = u64(b, at);
  ASSERT_EQ(tiles, 3u * 2u);
  size_t entries = at + 8, payload = entries + 24 * tiles + 4;
  EXPECT_EQ(u32(b, payload - 4), zcrc(b.data() + at, 8 + 24 * tiles));
  uint64_t expect_offset = payload;
  for (uint64_t t = 0; t < tiles; ++t) {
    size_t e = entries + 24 * t;
    uint64_t off = u64(b, e), size = u64(b, e + 8);
    EXPECT_EQ(off, expect_offset);
    int tw = t % 3 == 2 ? 2 : 4, th = 4 * (t / 3) == 4 ? 2 : 4;
    EXPECT_EQ(size, 8u + 4u * 3 * 4 * tw * th) << t;
    EXPECT_EQ(u32(b, e + 16), zcrc(b.data() + off, size));
    EXPECT_EQ(u32(b, e + 20), 0u);
    EXPECT_EQ(u32(b, off), 0u);      // codec id: raw
    EXPECT_EQ(u32(b, off + 4), 4u);  // coefficients stored
    expect_offset += size;
  }
  EXPECT_EQ(expect_offset, b.size());
  // Tile 4 (column 1, row 1): channel 1, coefficient 2, row 1 of the tile, pixel 3.
  size_t off4 = u64(b, entries + 24 * 4);
  float v;
  std::memcpy(&v, &b[off4 + 8 + 4 * ((1 * 4 + 2) * 4 * 2 + 1 * 4 + 3)], 4);
  EXPECT_EQ(v, maps.map(1, 2)[(4 + 1) * 10 + 4 + 3]);
}

// Every byte before the payloads, and the first, middle and last byte of every tile.
std::vector<size_t> probe_positions(const std::vector<uint8_t>& good) {
  size_t index_at = 20 + u32(good, 12), tiles = u64(good, index_at);
  std::vector<size_t> at;
  for (size_t i = 0; i < index_at + 8 + 24 * tiles + 4; ++i) at.push_back(i);
  for (size_t t = 0; t < tiles; ++t) {
    size_t off = u64(good, index_at + 8 + 24 * t), size = u64(good, index_at + 16 + 24 * t);
    for (size_t i : {off, off + 4, off + 8, off + size / 2, off + size - 1}) at.push_back(i);
  }
  return at;
}

TEST(Pif, EveryFlippedByteIsACleanError) {
  PifScratch s("flip");
  CoefficientMaps maps = random_maps(9, 7, 1, 3, 4);
  fs::path p = s.dir / "a.pif";
  write_pif(p, maps, {{"renderer", "povray"}}, {4});
  const std::vector<uint8_t> good = file_bytes(p);
  uint32_t hlen = u32(good, 12);
  size_t index_at = 20 + hlen, tiles = u64(good, index_at), payload = index_at + 8 + 24 * tiles + 4;
  for (size_t i : probe_positions(good)) {
    std::vector<uint8_t> bad = good;
    bad[i] ^= 0x10;
    put_bytes(p, bad);
    std::string e = read_error(p);
    ASSERT_NE(e, "(no error)") << "flipping byte " << i << " went unnoticed";
    if (i < 8)
      EXPECT_CONTAINS(e, "not a .pif file");
    else if (i < 12)
      EXPECT_CONTAINS(e, "unsupported .pif version");
    else if (i >= 16 && i < index_at)
      EXPECT_CONTAINS(e, "the header failed its checksum");
    else if (i >= index_at + 8 && i < payload)
      EXPECT_CONTAINS(e, "the tile index failed its checksum");
    else if (i >= index_at && i < payload)
      EXPECT_CONTAINS(e, "the tile index");
    else if (i >= payload) {
      size_t t = 0;
      while (t + 1 < tiles && u64(good, index_at + 8 + 24 * (t + 1)) <= i) ++t;
      EXPECT_CONTAINS(e, "tile " + std::to_string(t) + " of " + p.string() +
                             " failed its checksum: the file is corrupt");
    }
  }
}

TEST(Pif, EveryTruncationIsACleanError) {
  PifScratch s("trunc");
  fs::path p = s.dir / "a.pif";
  write_pif(p, random_maps(9, 7, 1, 3, 5), {{"renderer", "povray"}}, {4});
  const std::vector<uint8_t> good = file_bytes(p);
  for (size_t n : probe_positions(good)) {
    put_bytes(p, std::vector<uint8_t>(good.begin(), good.begin() + n));
    std::string e = read_error(p);
    ASSERT_NE(e, "(no error)") << "truncation to " << n << " bytes went unnoticed";
    if (n >= 16) EXPECT_CONTAINS(e, "truncated") << n;
  }
}

// A file whose checksums are right but whose header claims absurd sizes.
std::vector<uint8_t> forged(const json& header, uint64_t tiles, uint32_t version = 1) {
  std::vector<uint8_t> b = {0x89, 'P', 'I', 'F', '\r', '\n', 0x1a, '\n', 0, 0, 0, 0, 0, 0, 0, 0};
  set_u32(b, 8, version);
  std::string text = header.dump();
  set_u32(b, 12, uint32_t(text.size()));
  b.insert(b.end(), text.begin(), text.end());
  b.resize(b.size() + 4);
  set_u32(b, b.size() - 4, zcrc(b.data() + 16, text.size()));
  size_t at = b.size();
  b.resize(b.size() + 8);
  set_u64(b, at, tiles);
  b.resize(b.size() + 4);
  set_u32(b, b.size() - 4, zcrc(b.data() + at, 8));
  return b;
}

TEST(Pif, AbsurdSizesAreRefusedBeforeAllocating) {
  PifScratch s("absurd");
  fs::path p = s.dir / "a.pif";
  json h = {{"width", 1 << 20},
            {"height", 1 << 20},
            {"lmax", 255},
            {"channels", 16},
            {"tile_size", 1},
            {"codec", "raw"},
            {"codec_params", json::object()},
            {"meta", json::object()}};
  // 2^40 tiles: more than an int counts, refused from the header alone (before, with a depth
  // section, the tile count overflowed an int on the way to the index check).
  put_bytes(p, forged(h, uint64_t(1) << 40));
  EXPECT_CONTAINS(read_error(p), "has 1099511627776 tiles, more than a .pif can index");
  h["codec_params"] = {{"sections", {"depth"}}};
  put_bytes(p, forged(h, (uint64_t(1) << 40) + 1));
  EXPECT_CONTAINS(read_error(p), "has 1099511627776 tiles, more than a .pif can index");
  h["codec_params"] = json::object();
  h["tile_size"] = 16;  // 2^32 tiles: still too many for an int
  put_bytes(p, forged(h, 1));
  EXPECT_CONTAINS(read_error(p), "has 4294967296 tiles");
  h["tile_size"] = 256;  // 2^24 tiles: an index of that many entries does not fit the file
  put_bytes(p, forged(h, uint64_t(1) << 24));
  EXPECT_CONTAINS(read_error(p), "bytes can hold");
  put_bytes(p, forged(h, ~uint64_t(0)));
  EXPECT_CONTAINS(read_error(p), "the tile index claims 18446744073709551615 tiles");
  h["tile_size"] = 1 << 16;  // 256 enormous tiles
  put_bytes(p, forged(h, 256));
  EXPECT_CONTAINS(read_error(p), "bytes can hold");
  h["width"] = 1 << 30;
  put_bytes(p, forged(h, 1));
  EXPECT_CONTAINS(read_error(p), "header field \"width\" must be an integer in 1..1048576");
  h["width"] = 4;
  h["height"] = 4;
  h["codec"] = "wavelet";
  put_bytes(p, forged(h, 1));
  EXPECT_CONTAINS(read_error(p), "codec 'wavelet' is not supported");

  // One tile of a 4x4 lmax-0 image, whose index entry claims 2^63 bytes.
  h["codec"] = "raw";
  h["lmax"] = 0;
  h["channels"] = 1;
  h["tile_size"] = 4;
  std::vector<uint8_t> b = forged(h, 1);
  size_t count_at = b.size() - 12;
  b.resize(b.size() - 4);
  std::vector<uint8_t> entry(24, 0);
  set_u64(entry, 0, b.size() + 24 + 4);
  set_u64(entry, 8, uint64_t(1) << 63);
  b.insert(b.end(), entry.begin(), entry.end());
  b.resize(b.size() + 4);
  set_u32(b, b.size() - 4, zcrc(b.data() + count_at, 8 + 24));
  put_bytes(p, b);
  EXPECT_CONTAINS(read_error(p), "tile 0 of " + p.string() + " lies at bytes");

  // A header length far beyond the file.
  b = forged(h, 1);
  set_u32(b, 12, 0xFFFFFFF0u);
  put_bytes(p, b);
  EXPECT_CONTAINS(read_error(p), "truncated .pif: the JSON header needs bytes");
}

TEST(Pif, UnknownVersionAndForeignFiles) {
  PifScratch s("version");
  fs::path p = s.dir / "a.pif";
  write_pif(p, random_maps(4, 4, 0, 3, 6), kMeta, {4});
  std::vector<uint8_t> b = file_bytes(p);
  set_u32(b, 8, 6);
  put_bytes(p, b);
  EXPECT_CONTAINS(read_error(p),
                  p.string() + ": unsupported .pif version 6 (this build reads 1..5)");
  // Version 2 (before the shadow layer and the compact depth) has the same layout: still read.
  set_u32(b, 8, 2);
  put_bytes(p, b);
  EXPECT_EQ(read_error(p), "(no error)");
  set_u32(b, 8, 0);
  put_bytes(p, b);
  EXPECT_CONTAINS(read_error(p), "unsupported .pif version 0");
  // Version 1 (before constant-pixel masks) is the same layout without them: still read.
  set_u32(b, 8, 1);
  put_bytes(p, b);
  EXPECT_EQ(read_error(p), "(no error)");
  EXPECT_EQ(PifReader(p).version(), 1u);
  put_bytes(p, std::vector<uint8_t>{'{', '}', '\n'});
  EXPECT_CONTAINS(read_error(p), "not a .pif file");
  std::ofstream(p, std::ios::trunc) << "\x89PNG\r\n\x1a\n and so on";
  EXPECT_CONTAINS(read_error(p), "not a .pif file (wrong magic number)");
  EXPECT_CONTAINS(read_error(s.dir / "none.pif"), "none.pif: no such .pif file");
}

// A shadow layer with ambient visibility (docs/format.md, "Shadow layer"): version 5, its three
// sections in order and back as written; without ambient visibility version 3, as before it.
TEST(Pif, ShadowLayerSectionsRoundTripAndAmbientVisibilityIsVersion5) {
  PifScratch s("ambient");
  const CoefficientMaps maps = random_maps(8, 4, 1, 3, 9);
  VisibilityHull hull;
  hull.reset(VoxelGrid{{0, 0, 0}, 0.5, 4, 3, 2});
  hull.set_solid(1, 2, 1);
  std::vector<uint8_t> traced(maps.pixels(), 1), ambient(maps.pixels());
  for (size_t p = 0; p < ambient.size(); ++p) ambient[p] = uint8_t(p * 8);
  PifWriteOptions o;
  o.tile_size = 4;
  o.visibility_hull = encode_hull(hull);
  o.shadow_selector = encode_selector(traced);
  o.ambient_visibility = encode_ambient(ambient);
  const fs::path p = s.dir / "a.pif";
  write_pif(p, maps, kMeta, o);
  EXPECT_EQ(PifReader(p).version(), 5u);
  const PifContents c = read_pif(p);
  EXPECT_EQ(c.header.codec_params["sections"],
            json({"visibility_hull", "shadow_selector", "ambient_visibility"}));
  const ShadowLayer layer = shadow_layer_from_sections(
      c.visibility_hull, c.shadow_selector, c.ambient_visibility, maps.pixels(), p.string());
  EXPECT_EQ(layer.traced, traced);
  EXPECT_EQ(layer.ambient, ambient);
  EXPECT_TRUE(layer.hull.solid_at(1, 2, 1));

  // A version-4 reader's file cannot hold it.
  std::vector<uint8_t> b = file_bytes(p);
  set_u32(b, 8, 4);
  put_bytes(p, b);
  EXPECT_CONTAINS(read_error(p), "lists ambient_visibility, which needs version 5 (the file is "
                                 "version 4)");
  // Without it: version 3, and no ambient visibility read back.
  o.ambient_visibility.clear();
  write_pif(p, maps, kMeta, o);
  EXPECT_EQ(PifReader(p).version(), 3u);
  EXPECT_FALSE(shadow_layer_from_sections(read_pif(p).visibility_hull, read_pif(p).shadow_selector,
                                          {}, maps.pixels(), p.string()).has_ambient());
  // Ambient visibility belongs to a shadow layer.
  o.ambient_visibility = encode_ambient(ambient);
  o.visibility_hull.clear();
  o.shadow_selector.clear();
  try {
    write_pif(s.dir / "b.pif", maps, kMeta, o);
    ADD_FAILURE() << "ambient visibility without a layer was written";
  } catch (const Error& e) {
    EXPECT_CONTAINS(e.what(), "ambient visibility belongs to a shadow layer");
  }
  EXPECT_FALSE(fs::exists(s.dir / "b.pif"));
}

TEST(Pif, BadMapsAreRefusedAndLeaveNoFile) {
  PifScratch s("badwrite");
  CoefficientMaps maps = random_maps(4, 4, 1, 3, 7);
  maps.data.pop_back();
  EXPECT_THROW(write_pif(s.dir / "a.pif", maps, kMeta), Error);
  EXPECT_THROW(write_pif(s.dir / "b.pif", random_maps(4, 4, 1, 3, 7), kMeta, {0}), Error);
  EXPECT_TRUE(fs::is_empty(s.dir));
}

TEST(Pif, DescribeReportsSizesAndMeta) {
  PifScratch s("describe");
  write_pif(s.dir / "a.pif", random_maps(10, 6, 1, 3, 8), kMeta, {4});
  PifReader reader(s.dir / "a.pif");
  json d = describe_pif(reader);
  EXPECT_EQ(d["tile_count"], 6);
  EXPECT_EQ(d["tiles_x"], 3);
  EXPECT_EQ(d["tile_bytes"]["min"], 8 + 4 * 3 * 4 * 2 * 2);
  EXPECT_EQ(d["tile_bytes"]["max"], 8 + 4 * 3 * 4 * 4 * 4);
  EXPECT_EQ(d["tile_bytes"]["median"], 8 + 4 * 3 * 4 * 4 * 2);
  EXPECT_EQ(d["bytes"]["float32_maps"], 4 * 3 * 4 * 10 * 6);
  EXPECT_EQ(d["file_size"], fs::file_size(s.dir / "a.pif"));
  EXPECT_EQ(d["bytes"]["fixed_and_header"].get<uint64_t>() + d["bytes"]["index"].get<uint64_t>() +
                d["bytes"]["payload"].get<uint64_t>(),
            fs::file_size(s.dir / "a.pif"));
  EXPECT_EQ(d["meta"], kMeta);
}

}  // namespace
}  // namespace plenillum
