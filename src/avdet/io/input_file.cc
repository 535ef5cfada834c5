#include "avdet/io/input_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "avdet/core/error.h"

namespace avdet {

std::ifstream OpenInputFile(const std::string& path, const std::string& what, bool binary) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(path, "", "cannot open " + what + ": " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path, "", "is a directory; expected " + what);
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) {
    // /dev/zero and /dev/urandom never end: refused before anything is read.
    throw InputError(path, "", "is a device, not a file; expected " + what);
  }
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {
    throw InputError(path, "", "is not a regular file; expected " + what);
  }
  std::ifstream in(path, binary ? std::ios::in | std::ios::binary : std::ios::in);
  if (!in) throw InputError(path, "", "cannot open " + what + ": " + std::strerror(errno));
  return in;
}

long long InputFileSize(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return -1;
  return static_cast<long long>(st.st_size);
}

}  // namespace avdet
