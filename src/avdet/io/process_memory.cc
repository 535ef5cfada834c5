#include "avdet/io/process_memory.h"

#include <sys/resource.h>

namespace avdet {

double PeakResidentMib() {
  struct rusage usage {};
  if (::getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

}  // namespace avdet
