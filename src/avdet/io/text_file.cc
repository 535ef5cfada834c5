#include "avdet/io/text_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "avdet/core/error.h"
#include "avdet/io/input_file.h"

namespace avdet {

void ReadBoundedTextFile(const std::string& path, const std::string& what, long long max_bytes, std::string* text) {
  const auto too_large = [&](long long bytes) {
    return InputError(path, "", "holds " + std::to_string(bytes) + " bytes or more; " + what +
                                    " is read up to " + std::to_string(max_bytes) + " bytes");
  };
  const auto read_error = [&] { return InputError(path, "", "cannot read " + what + ": " + std::strerror(errno)); };
  if (const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK); fd >= 0) {
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
      struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
      } closer{fd};
      if (st.st_size > max_bytes) throw too_large(st.st_size);
      text->resize(static_cast<size_t>(st.st_size));
      size_t got = 0;
      while (got < text->size()) {
        const ssize_t n = ::read(fd, text->data() + got, text->size() - got);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw read_error();
        if (n == 0) break;  // shrank meanwhile
        got += static_cast<size_t>(n);
      }
      text->resize(got);
      return;
    }
    if (::fstat(fd, &st) == 0 && S_ISFIFO(st.st_mode)) {
      // Opened without blocking: a FIFO no program writes to reads as
      // empty at once instead of waiting for a writer forever.
      struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
      } closer{fd};
      text->clear();
      char chunk[1 << 16];
      for (;;) {
        const ssize_t n = ::read(fd, chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && errno == EAGAIN) {  // a writer, not done yet: wait for it
          ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
          continue;
        }
        if (n < 0) throw read_error();
        if (n == 0) break;  // no writer (left)
        text->append(chunk, static_cast<size_t>(n));
        if (static_cast<long long>(text->size()) > max_bytes) {
          throw too_large(static_cast<long long>(text->size()));
        }
      }
      if (text->empty()) throw InputError(path, "", "is a FIFO that nothing was written to; expected " + what);
      return;
    }
    ::close(fd);
  }
  std::ifstream in = OpenInputFile(path, what, /*binary=*/true);
  text->clear();  // a pipe or a device: read up to the limit
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text->append(chunk, static_cast<size_t>(in.gcount()));
    if (static_cast<long long>(text->size()) > max_bytes) {
      throw too_large(static_cast<long long>(text->size()));
    }
  }
  if (in.bad()) throw read_error();
}

}  // namespace avdet
