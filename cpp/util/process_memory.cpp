// keep_freed_memory (see process_memory.h).
#include "util/process_memory.h"

#include <malloc.h>

namespace plenillum {

void keep_freed_memory() {
  ::mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's cap on 64-bit
  ::mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace plenillum
