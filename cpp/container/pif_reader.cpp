// PifReader (see pif.h, docs/format.md §2): validates magic, version, every length against the
// file size before allocating, the header/index/tile checksums, and decodes tiles one at a time.
#include <algorithm>
#include <cstring>
#include <limits>
#include <new>

#include "container/depth_codec.h"
#include "container/pif_format.h"
#include "container/static_layer_codec.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

int header_int(const json& j, const char* key, int lo, int hi, const std::string& file) {
  if (!j.contains(key) || !j.at(key).is_number_integer() || j.at(key).get<long long>() < lo ||
      j.at(key).get<long long>() > hi)
    throw Error(file + ": header field \"" + key + "\" must be an integer in " +
                std::to_string(lo) + ".." + std::to_string(hi) + " (corrupt or foreign .pif)");
  return int(j.at(key).get<long long>());
}

PifHeader parse_header(const std::string& text, const std::string& file) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(file + ": header is not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw Error(file + ": header is not a JSON object");
  PifHeader h;
  h.width = header_int(j, "width", 1, pif::kMaxSide, file);
  h.height = header_int(j, "height", 1, pif::kMaxSide, file);
  h.lmax = header_int(j, "lmax", 0, pif::kMaxLmax, file);
  h.channels = header_int(j, "channels", 1, pif::kMaxChannels, file);
  h.tile_size = header_int(j, "tile_size", 1, pif::kMaxTileSize, file);
  // The tile count is an int everywhere after this; a forged size must not overflow it (the
  // index's own count is checked against the file's bytes later).
  const uint64_t tiles = uint64_t(h.tiles_x()) * uint64_t(h.tiles_y());
  if (tiles > uint64_t(INT32_MAX) - 16)
    throw Error(file + ": a " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                " image in tiles of " + std::to_string(h.tile_size) + " has " +
                std::to_string(tiles) + " tiles, more than a .pif can index (corrupt header?)");
  if (!j.contains("codec") || !j["codec"].is_string())
    throw Error(file + ": header field \"codec\" must be a string");
  h.codec = j["codec"].get<std::string>();
  if (h.codec != "raw" && h.codec != "dct" && h.codec != "vq")
    throw Error(file + ": codec '" + h.codec +
                "' is not supported by this build (it reads raw, dct and vq)");
  if (j.contains("codec_params")) h.codec_params = j["codec_params"];
  if (j.contains("meta")) h.meta = j["meta"];
  if (!h.codec_params.is_object() || !h.meta.is_object())
    throw Error(file + ": header fields \"codec_params\" and \"meta\" must be JSON objects");
  return h;
}

// The names of the sections after the tiles, in index order: "vq_codebooks" (first, exactly
// when the codec is vq) and "depth" (optional).
std::vector<std::string> section_names(const PifHeader& h, bool vq, const std::string& file) {
  std::vector<std::string> names;
  if (h.codec_params.contains("sections")) {
    const json& list = h.codec_params["sections"];
    if (!list.is_array()) throw Error(file + ": codec_params.sections must be a list");
    for (const json& n : list) {
      if (!n.is_string() ||
          (n != "vq_codebooks" && n != "depth" && n != "depth_log16" && n != "visibility_hull" &&
           n != "shadow_selector" && n != "ambient_visibility" && n != "static_layer") ||
          std::count(names.begin(), names.end(), n.get<std::string>()))
        throw Error(file + ": codec_params.sections lists an unknown or repeated section " +
                    n.dump());
      names.push_back(n.get<std::string>());
    }
  }
  bool has_books = !names.empty() && names.front() == "vq_codebooks";
  if (has_books != vq || std::count(names.begin(), names.end(), "vq_codebooks") != (vq ? 1 : 0))
    throw Error(file + ": codec_params.sections does not match the " + h.codec + " codec");
  return names;
}

}  // namespace

PifReader::PifReader(const fs::path& path) : path_(path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(file + ": no such .pif file");
  file_size_ = fs::file_size(path, ec);
  if (ec) throw Error(file + ": cannot read its size: " + ec.message());
  in_.open(path, std::ios::binary);
  if (!in_) throw Error(file + ": cannot open");

  auto read_exact = [&](uint64_t at, uint64_t n, const std::string& what) {
    if (at > file_size_ || n > file_size_ - at)
      throw Error(file + ": truncated .pif: the " + what + " needs bytes " + std::to_string(at) +
                  ".." + std::to_string(at + n) + " but the file has " +
                  std::to_string(file_size_));
    std::vector<uint8_t> bytes(n);
    in_.seekg(std::streamoff(at));
    if (!in_.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(n)))
      throw Error(file + ": cannot read the " + what);
    return bytes;
  };

  if (file_size_ < 8) throw Error(file + ": not a .pif file (too short for the magic number)");
  std::vector<uint8_t> fixed = read_exact(0, 8, "magic");
  if (!std::equal(fixed.begin(), fixed.end(), reinterpret_cast<const uint8_t*>(pif::kMagic)))
    throw Error(file + ": not a .pif file (wrong magic number)");
  fixed = read_exact(8, 8, "version and header length");
  uint32_t version = pif::get_u32(fixed.data()), header_len = pif::get_u32(fixed.data() + 4);
  if (version < kPifOldestVersion || version > kPifVersion)
    throw Error(file + ": unsupported .pif version " + std::to_string(version) + " (this build reads " +
                std::to_string(kPifOldestVersion) + ".." + std::to_string(kPifVersion) + ")");
  version_ = version;

  uint64_t at = pif::kFixedHeaderBytes;
  std::vector<uint8_t> text = read_exact(at, uint64_t(header_len) + 4, "JSON header");
  if (pif::crc32_of(text.data(), header_len) != pif::get_u32(text.data() + header_len))
    throw Error(file + ": the header failed its checksum: the file is corrupt");
  header_ = parse_header(std::string(text.begin(), text.begin() + header_len), file);
  codec_ = CodecConfig::from_json(header_.codec_params, header_.channels, sh_count(header_.lmax),
                                  file);
  if (header_.codec_params.contains("constant_pixels")) {
    const json& cp = header_.codec_params["constant_pixels"];
    if (!cp.is_object() || !cp.contains("threshold") || !cp["threshold"].is_number())
      throw Error(file + ": codec_params.constant_pixels must be {\"threshold\": number}, got " +
                  cp.dump());
  }
  if (to_string(codec_.kind) != header_.codec)
    throw Error(file + ": header codec '" + header_.codec + "' and codec_params.kind disagree");
  const std::vector<std::string> names =
      section_names(header_, codec_.kind == CodecKind::vq, file);
  const int sections = int(names.size());
  for (int i = 0; i < sections; ++i) {
    if (names[i] == "depth" || names[i] == "depth_log16") {
      if (depth_entry_ >= 0)
        throw Error(file + ": codec_params.sections lists two depth sections");
      depth_entry_ = header_.tile_count() + i;
      depth_log16_ = names[i] == "depth_log16";
    }
    if (names[i] == "visibility_hull") hull_entry_ = header_.tile_count() + i;
    if (names[i] == "shadow_selector") selector_entry_ = header_.tile_count() + i;
    if (names[i] == "ambient_visibility") {
      if (version_ < 5)
        throw Error(file + ": codec_params.sections lists ambient_visibility, which needs version "
                    "5 (the file is version " + std::to_string(version_) + ")");
      ambient_entry_ = header_.tile_count() + i;
    }
    if (names[i] == "static_layer") {
      if (version_ < 4)
        throw Error(file + ": codec_params.sections lists static_layer, which needs version 4 (the "
                    "file is version " + std::to_string(version_) + ")");
      static_entry_ = header_.tile_count() + i;
    }
  }
  if ((hull_entry_ >= 0) != (selector_entry_ >= 0))
    throw Error(file + ": codec_params.sections has one of visibility_hull and shadow_selector "
                "without the other");
  if (ambient_entry_ >= 0 && hull_entry_ < 0)
    throw Error(file + ": codec_params.sections lists ambient_visibility without a shadow layer "
                "(visibility_hull, shadow_selector)");
  at += uint64_t(header_len) + 4;

  std::vector<uint8_t> count_bytes = read_exact(at, 8, "tile count");
  uint64_t count = pif::get_u64(count_bytes.data());
  if (count > (file_size_ - at - 8) / pif::kIndexEntryBytes || count > uint64_t(INT32_MAX))
    throw Error(file + ": the tile index claims " + std::to_string(count) +
                " tiles, more than the file's " + std::to_string(file_size_) +
                " bytes can hold (truncated or corrupt file)");
  std::vector<uint8_t> index = read_exact(at + 8, count * pif::kIndexEntryBytes + 4, "tile index");
  index.insert(index.begin(), count_bytes.begin(), count_bytes.end());
  const size_t covered = index.size() - 4;
  if (pif::crc32_of(index.data(), covered) != pif::get_u32(index.data() + covered))
    throw Error(file + ": the tile index failed its checksum: the file is corrupt");
  uint64_t expected = uint64_t(header_.tiles_x()) * uint64_t(header_.tiles_y()) + sections;
  if (count != expected)
    throw Error(file + ": the tile index lists " + std::to_string(count) + " tiles but a " +
                std::to_string(header_.width) + "x" + std::to_string(header_.height) +
                " image in tiles of " + std::to_string(header_.tile_size) + " has " +
                std::to_string(expected) + " plus " + std::to_string(sections) + " sections (the file is corrupt)");
  payload_start_ = at + 8 + count * pif::kIndexEntryBytes + 4;

  index_.resize(count);
  for (uint64_t t = 0; t < count; ++t) {
    const uint8_t* e = index.data() + 8 + t * pif::kIndexEntryBytes;
    PifTileEntry& entry = index_[t];
    entry = {pif::get_u64(e), pif::get_u64(e + 8), pif::get_u32(e + 16), pif::get_u32(e + 20)};
    std::string tile = "tile " + std::to_string(t) + " of " + file;
    if (entry.flags != 0)
      throw Error(tile + ": unknown flags " + std::to_string(entry.flags) + " in the index");
    if (entry.offset < payload_start_ || entry.offset > file_size_ ||
        entry.size > file_size_ - entry.offset)
      throw Error(tile + " lies at bytes " + std::to_string(entry.offset) + " + " +
                  std::to_string(entry.size) + ", outside the file's payload area " +
                  std::to_string(payload_start_) + ".." + std::to_string(file_size_) +
                  " (truncated or corrupt file)");
    // Every entry's size is bounded by its tile's size, so no later allocation can exceed
    // what the header's geometry allows (raw tiles have an exact size).
    if (t >= uint64_t(header_.tile_count())) continue;  // sections: checked in read_sections
    const PifTileRect rect = header_.tile_rect(int(t));
    const int K = sh_count(header_.lmax);
    uint64_t most = pif::max_tile_bytes(rect, header_.channels, K, codec_.kind);
    if (entry.size > most || entry.size < pif::kTileHeaderBytes)
      throw Error(tile + ": the index gives " + std::to_string(entry.size) + " bytes, a " +
                  header_.codec + " tile of this size has 8.." + std::to_string(most));
  }
  read_sections();
}

void PifReader::read_sections() {
  if (depth_entry_ >= 0 && !depth_log16_ &&
      index_[depth_entry_].size != uint64_t(header_.width) * uint64_t(header_.height) * 4)
    throw Error("the depth section of " + path_.string() + " has " +
                std::to_string(index_[depth_entry_].size) + " bytes, expected 4 per pixel");
  if (codec_.kind != CodecKind::vq) return;
  const int entry = header_.tile_count();
  const std::string where = "the VQ codebook section of " + path_.string();
  if (index_[entry].size != pif::codebook_section_bytes(codec_.planes()))
    throw Error(where + " has " + std::to_string(index_[entry].size) + " bytes, expected " +
                std::to_string(pif::codebook_section_bytes(codec_.planes())));
  codec_.codebooks = pif::decode_codebooks(read_payload(entry), codec_.planes(), where);
}

std::vector<uint8_t> PifReader::read_payload(int tile) {
  const std::string file = path_.string();
  if (tile < 0 || tile >= int(index_.size()))
    throw Error(file + ": tile " + std::to_string(tile) + " does not exist (the file has " +
                std::to_string(header_.tile_count()) + ")");
  const PifTileEntry& entry = index_[tile];
  const std::string where = "tile " + std::to_string(tile) + " of " + file;
  std::vector<uint8_t> payload(entry.size);
  in_.clear();
  in_.seekg(std::streamoff(entry.offset));
  if (!in_.read(reinterpret_cast<char*>(payload.data()), std::streamsize(entry.size)))
    throw Error(where + ": cannot read its payload (was the file truncated?)");
  if (pif::crc32_of(payload) != entry.crc32)
    throw Error(where + " failed its checksum: the file is corrupt");
  return payload;
}

void PifReader::decode_tile(int tile, CoefficientMaps& maps) {
  const std::string file = path_.string();
  if (tile < 0 || tile >= header_.tile_count())
    throw Error(file + ": tile " + std::to_string(tile) + " does not exist (the file has " +
                std::to_string(header_.tile_count()) + ")");
  if (maps.width != header_.width || maps.height != header_.height || maps.lmax != header_.lmax ||
      maps.channels != header_.channels ||
      maps.data.size() != size_t(maps.channels) * maps.count() * maps.pixels())
    throw Error(file + ": decode_tile needs coefficient maps of the file's size");
  std::vector<uint8_t> payload = read_payload(tile);
  pif::decode_tile_payload(payload.data(), payload.size(), header_.tile_rect(tile), codec_, maps,
                           "tile " + std::to_string(tile) + " of " + file);
}

CoefficientMaps PifReader::read_all() {
  // A small coded file may describe a huge image; failing to hold it is the user's error to
  // read, not a crash.
  CoefficientMaps maps;
  try {
    maps = CoefficientMaps(header_.width, header_.height, header_.lmax, header_.channels);
  } catch (const std::bad_alloc&) {
    throw Error(path_.string() + ": decoding needs " +
                std::to_string(4.0 * header_.channels * sh_count(header_.lmax) * header_.width *
                               header_.height / 1e9) +
                " GB of memory for its coefficient maps, more than this machine can give; "
                "relight it from compressed tiles instead (plenillum relight / view)");
  }
  for (int t = 0; t < header_.tile_count(); ++t) decode_tile(t, maps);
  return maps;
}

std::vector<uint8_t> PifReader::read_hull_section() {
  return hull_entry_ < 0 ? std::vector<uint8_t>{} : read_payload(hull_entry_);
}

std::vector<uint8_t> PifReader::read_selector_section() {
  return selector_entry_ < 0 ? std::vector<uint8_t>{} : read_payload(selector_entry_);
}

std::vector<uint8_t> PifReader::read_ambient_section() {
  return ambient_entry_ < 0 ? std::vector<uint8_t>{} : read_payload(ambient_entry_);
}

std::vector<float> PifReader::read_static_layer() {
  if (static_entry_ < 0) return {};
  return decode_static_layer(read_payload(static_entry_), size_t(header_.width) * header_.height,
                             "the static layer section of " + path_.string());
}

std::vector<float> PifReader::read_depth() {
  if (depth_entry_ < 0) return {};
  std::vector<uint8_t> bytes = read_payload(depth_entry_);
  if (depth_log16_)
    return decode_depth_log16(bytes, size_t(header_.width) * header_.height, header_.width,
                              "the depth section of " + path_.string());
  std::vector<float> depth(bytes.size() / 4);
  for (size_t i = 0; i < depth.size(); ++i) {
    uint32_t u = pif::get_u32(bytes.data() + 4 * i);
    std::memcpy(&depth[i], &u, 4);
  }
  return depth;
}

PifContents read_pif(const fs::path& path) {
  PifReader reader(path);
  PifContents contents{reader.header(), reader.read_all(), reader.read_depth(),
                       reader.read_hull_section(), reader.read_selector_section(),
                       reader.read_ambient_section(), reader.read_static_layer()};
  return contents;
}

}  // namespace plenillum
