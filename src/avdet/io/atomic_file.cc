#include "avdet/io/atomic_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "avdet/core/output_error.h"
#include "avdet/io/output_files.h"

namespace avdet {

void WriteFileAtomically(const std::string& path, std::string_view content) {
  namespace fs = std::filesystem;
  if (fs::path(path).filename().empty()) throw OutputError(path, "is a directory; expected the path of a file to write");
  // Links followed, devices and FIFOs written through, never replaced.
  const OutputFileTarget target = ResolveOutputFile(path);
  if (target.write_through) {
    WriteThrough(target.path, content, path);
    return;
  }
  const fs::path resolved(target.path);
  const fs::path dir = resolved.has_parent_path() ? resolved.parent_path() : fs::path(".");
  // Hidden, marked ".tmp.", within the file system's limit for a name.
  std::string temp = (dir / TemporarySiblingName(dir.string(), resolved.filename().string(), ".tmp.XXXXXX")).string();
  const unsigned mode = OutputFileMode(target.path);
  const int fd = mkstemp(temp.data());
  if (fd < 0) {
    throw OutputError(path, std::string("cannot write here (") + std::strerror(errno) + " in " + dir.string() + ")");
  }
  RegisterTemporary(temp);
  auto fail = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    std::remove(temp.c_str());
    UnregisterTemporary(temp);
    throw OutputError(path, what + ": " + reason);
  };
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail("write failed");
    written += static_cast<size_t>(n);
  }
  if (::fchmod(fd, static_cast<mode_t>(mode)) != 0) fail("cannot set permissions");
  if (::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temp.c_str());
    UnregisterTemporary(temp);
    throw OutputError(path, "close failed: " + reason);
  }
  std::error_code ec;
  fs::rename(temp, resolved, ec);
  UnregisterTemporary(temp);
  if (ec) {
    std::remove(temp.c_str());
    throw OutputError(path, "cannot rename the temporary file: " + ec.message());
  }
}

}  // namespace avdet
