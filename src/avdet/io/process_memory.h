// The memory this process holds, as the system counts it: for the stages
// of `avdet score --timing`.
#pragma once

namespace avdet {

// The peak resident memory of this process so far (getrusage's
// ru_maxrss), in MiB; 0 when the system does not say.
double PeakResidentMib();

}  // namespace avdet
