// report_progress (see progress.h).
#include "util/progress.h"

#include "util/error.h"

namespace plenillum {

void report_progress(const ProgressFn& progress, long done, long total, const std::string& what) {
  if (progress && !progress(done, total, what)) throw Cancelled();
}

}  // namespace plenillum
