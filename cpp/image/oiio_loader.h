// Finds and loads libplenillum_oiio.so (image/oiio_module_api.h) the first time a non-EXR image
// is read or written. Looked for at $PLENILLUM_OIIO_MODULE (the file itself) only, when that is
// set; otherwise beside the binary or Python extension that holds the core, in its ../lib,
// ../lib/plenillum and ../../lib, then in the build tree it was built in.
#pragma once

#include <filesystem>

#include "image/oiio_module_api.h"

namespace plenillum {

// The module's functions. Throws Error naming `for_file` and every place looked in if the
// module is missing or of another ABI version.
const PlenillumOiioApi& oiio_module(const std::filesystem::path& for_file);

// True once the module has been loaded in this process (tests check that EXR work never loads it).
bool oiio_module_loaded();

}  // namespace plenillum
