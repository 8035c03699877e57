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

void zstd_decompress_into(const uint8_t* data, size_t size, size_t expected_size,
                          std::vector<uint8_t>& out, const std::string& where) {
  unsigned long long content = ZSTD_getFrameContentSize(data, size);
  if (content == ZSTD_CONTENTSIZE_ERROR || content == ZSTD_CONTENTSIZE_UNKNOWN ||
      content != expected_size)
    throw Error(where + ": compressed data does not hold the expected " +
                std::to_string(expected_size) + " bytes");
  // One context per thread, kept: ZSTD_decompress would allocate and free one per call.
  struct Context {
    ZSTD_DCtx* ctx = ZSTD_createDCtx();
    ~Context() { ZSTD_freeDCtx(ctx); }
  };
  static thread_local Context context;
  out.resize(expected_size);
  size_t n = context.ctx ? ZSTD_decompressDCtx(context.ctx, out.data(), out.size(), data, size)
                         : ZSTD_decompress(out.data(), out.size(), data, size);
  if (ZSTD_isError(n) || n != expected_size)
    throw Error(where + ": compressed data is corrupt (" +
                std::string(ZSTD_isError(n) ? ZSTD_getErrorName(n) : "short") + ")");
}

std::vector<uint8_t> zstd_decompress(const uint8_t* data, size_t size, size_t expected_size,
                                     const std::string& where) {
  std::vector<uint8_t> out;
  zstd_decompress_into(data, size, expected_size, out, where);
  return out;
}

}  // namespace plenillum
