// Splits: named subsets of a dataset's images, chosen by scene patterns.
//
// A pattern is a shell glob (fnmatch, without FNM_PATHNAME) matched against
// an image's scene, the directory part of its key; "*" matches every
// image, including images whose key has no directory. An image belongs to a
// split when any of the split's patterns matches.
#pragma once

#include <string>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet {

struct Split {
  std::string name;
  std::vector<std::string> scene_patterns;

  bool Contains(const ImageInfo& image) const;
  friend bool operator==(const Split&, const Split&) = default;
};

// The split used when none is given: "full", every image.
Split FullSplit();

}  // namespace avdet
