#pragma once

namespace uwsfm {

// Peak resident memory of this process since the last reset, MB (Linux: VmHWM of
// /proc/self/status; the reset writes 5 to /proc/self/clear_refs). Where the reset is refused,
// the peak is the whole process's so far.
void ResetPeakMemory();
double PeakMemoryMb();

}  // namespace uwsfm
