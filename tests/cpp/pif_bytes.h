// Byte-level helpers for the tests that corrupt .pif files: a file's bytes, writing them back,
// patching a little-endian u32, and the Error read_pif gives ("(no error)" when it reads fine).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "container/pif.h"
#include "util/error.h"

namespace plenillum {

inline std::vector<uint8_t> file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void put_bytes(const std::filesystem::path& p, const std::vector<uint8_t>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

inline void set_u32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = uint8_t(v >> (8 * i));
}

inline std::string read_error(const std::filesystem::path& p) {
  try {
    read_pif(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace plenillum
