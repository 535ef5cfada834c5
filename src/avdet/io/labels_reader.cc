#include "avdet/io/labels_reader.h"

#include <fstream>
#include <sstream>

#include "avdet/core/error.h"
#include "avdet/io/input_file.h"

namespace avdet {

std::vector<bool> ReadLabels(const std::string& path, size_t num_images, int base) {
  std::ifstream in = OpenInputFile(path, "a labels file");
  std::vector<bool> has_vehicle(num_images, false);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string where = "line " + std::to_string(number);
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    long long start, end;
    std::string extra;
    if (!(fields >> start >> end) || (fields >> extra)) {
      throw InputError(path, where, "expected two image indices \"start end\", found \"" + PrintableText(line.substr(0, 80)) + "\"");
    }
    if (start > end) throw InputError(path, where, "start " + std::to_string(start) + " is after end " + std::to_string(end));
    if (start < base || end - base >= static_cast<long long>(num_images)) {
      throw InputError(path, where, "indices " + std::to_string(start) + ".." + std::to_string(end) +
                                        " lie outside the " + std::to_string(num_images) +
                                        " images (first index " + std::to_string(base) + ")");
    }
    for (long long i = start; i <= end; ++i) has_vehicle[static_cast<size_t>(i - base)] = true;
  }
  return has_vehicle;
}

}  // namespace avdet
