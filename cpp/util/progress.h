// Progress reporting and cancellation for long work. The core calls the callback with
// (done, total, what); a callback that returns false asks the work to stop (throws Cancelled).
#pragma once

#include <functional>
#include <string>

namespace plenillum {

using ProgressFn = std::function<bool(long done, long total, const std::string& what)>;

// Reports progress, throwing Cancelled when the callback asks to stop. A null callback is silent.
void report_progress(const ProgressFn& progress, long done, long total, const std::string& what);

}  // namespace plenillum
