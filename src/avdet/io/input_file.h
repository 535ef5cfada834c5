// Opening an input file with a message that says why it cannot be read.
#pragma once

#include <fstream>
#include <string>

namespace avdet {

// Opens `path` for reading; throws InputError naming it when it does not
// exist, is a directory or a device (/dev/zero), is anything but a regular
// file or a pipe, or cannot be opened. `what` names the expected content ("the labels file").
std::ifstream OpenInputFile(const std::string& path, const std::string& what, bool binary = false);

// The size in bytes of a file opened by OpenInputFile (for checking sizes
// a header claims before allocating them); -1 for a pipe.
long long InputFileSize(const std::string& path);

}  // namespace avdet
