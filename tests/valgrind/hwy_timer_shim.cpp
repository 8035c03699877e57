// Preloaded only when the tests run plenillum under valgrind. Highway (libhwy, which OpenImageIO
// pulls in through libjxl) measures its timer's resolution with RDTSCP while it loads. valgrind
// 3.19's synthetic CPU advertises RDTSCP even on hosts without it (cloud VMs often mask it), and
// then stops the program with SIGILL before main. plenillum never uses Highway's timers, so this
// replaces that one function, by symbol interposition, with a constant.
#include <cstdint>

namespace hwy::platform {
uint64_t TimerResolution() { return 1; }
}  // namespace hwy::platform
