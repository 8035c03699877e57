// zstd compression of byte buffers with errors that name what was being decoded.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace plenillum {

std::vector<uint8_t> zstd_compress(const uint8_t* data, size_t size, int level);
// Decompresses a frame whose content size must be exactly `expected_size` bytes.
std::vector<uint8_t> zstd_decompress(const uint8_t* data, size_t size, size_t expected_size,
                                     const std::string& where);
// The same into `out` (resized), with a per-thread decompression context: no allocation when
// `out` already has the capacity, for hot relight loops.
void zstd_decompress_into(const uint8_t* data, size_t size, size_t expected_size,
                          std::vector<uint8_t>& out, const std::string& where);

}  // namespace plenillum
