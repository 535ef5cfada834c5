#include "avdet/core/split.h"

#include <fnmatch.h>

namespace avdet {

bool Split::Contains(const ImageInfo& image) const {
  for (const std::string& pattern : scene_patterns) {
    if (fnmatch(pattern.c_str(), image.scene.c_str(), 0) == 0) return true;
  }
  return false;
}

Split FullSplit() { return Split{"full", {"*"}}; }

}  // namespace avdet
