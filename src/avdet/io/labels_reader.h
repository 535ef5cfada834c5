// labels.txt: the hand labels of a recording, one run of images showing a
// moving vehicle per line, "start end", image indices into the recording's
// image sequence sorted by number, both ends inclusive. `base` is the index
// of the first image (0 as avdet synth writes them; 1 for 1-based files).
// Empty lines and lines starting with '#' are skipped.
#pragma once

#include <string>
#include <vector>

namespace avdet {

// has_vehicle[i] for i < num_images; throws InputError naming the file and
// line for a malformed line, start > end, or an index outside the images.
std::vector<bool> ReadLabels(const std::string& path, size_t num_images, int base = 0);

}  // namespace avdet
