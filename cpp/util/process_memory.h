// Process-wide allocator settings for commands that relight and view many times in one process.
#pragma once

namespace plenillum {

// malloc keeps freed blocks of up to 32 MiB (its largest heap block) in its heap and does not
// hand freed memory back to the system below 1 GiB, so a second relight or view in the process
// reuses pages instead of faulting fresh ones in: on this VM a fresh 4 KiB page costs several
// microseconds (a new 50 MB buffer took 250-500 ms to zero under load, a reused one 3-7 ms).
// It also reserves the heap's next 512 MiB of address space and marks it for transparent huge
// pages, so fresh buffers fault in 2 MiB at a time: a 512×256 relight of a .pif with a shadow
// layer took 3 650 page faults and 86 ms of CPU, now 815 faults and 52 ms.
// For the CLI's relight, view and bench only: the library leaves a host process's (Python's)
// allocator alone, and the encoder tunes its own.
void keep_freed_memory();

}  // namespace plenillum
