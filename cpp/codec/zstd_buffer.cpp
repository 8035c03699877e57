// zstd_compress / zstd_decompress (see zstd_buffer.h).
#include "codec/zstd_buffer.h"

#include <zstd.h>

#include "util/error.h"

namespace plenillum {

std::vector<uint8_t> zstd_compress(const uint8_t* data, size_t size, int level) {
  std::vector<uint8_t> out(ZSTD_compressBound(size));
  size_t n = ZSTD_compress(out.data(), out.size(), data, size, level);
  if (ZSTD_isError(n)) throw Error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::vector<uint8_t> zstd_decompress(const uint8_t* data, size_t size, size_t expected_size,
                                     const std::string& where) {
  unsigned long long content = ZSTD_getFrameContentSize(data, size);
  if (content == ZSTD_CONTENTSIZE_ERROR || content == ZSTD_CONTENTSIZE_UNKNOWN ||
      content != expected_size)
    throw Error(where + ": compressed data does not hold the expected " +
                std::to_string(expected_size) + " bytes");
  std::vector<uint8_t> out(expected_size);
  size_t n = ZSTD_decompress(out.data(), out.size(), data, size);
  if (ZSTD_isError(n) || n != expected_size)
    throw Error(where + ": compressed data is corrupt (" +
                std::string(ZSTD_isError(n) ? ZSTD_getErrorName(n) : "short") + ")");
  return out;
}

}  // namespace plenillum
