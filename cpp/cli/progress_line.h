// A one-line progress display on stderr (\r-updated when stderr is a terminal, a line every few
// percent otherwise), and SIGINT handling so Ctrl-C cancels long work cleanly.
#pragma once

#include <string>

#include "util/progress.h"

namespace plenillum::cli {

// A ProgressFn that prints "what: done/total (pct%)" and returns false once SIGINT arrived.
ProgressFn progress_line(const std::string& label);
// Installs the SIGINT handler the progress line consults.
void install_interrupt_handler();
bool interrupted();

}  // namespace plenillum::cli
