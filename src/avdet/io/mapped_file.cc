#include "avdet/io/mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "avdet/core/error.h"

namespace avdet {

MappedFile::MappedFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, "", std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    throw InputError(path, "", std::string("cannot stat: ") + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw InputError(path, "", "is a directory, expected a file");
  }
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) {
    ::close(fd);
    throw InputError(path, "", "is a device, not a file");
  }
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
    size_ = static_cast<size_t>(st.st_size);
    map_size_ = (size_ + simdjson::SIMDJSON_PADDING + page - 1) / page * page;
    // Reserve zero pages for file and padding, then map the file over the start.
    map_ = ::mmap(nullptr, map_size_, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (map_ != MAP_FAILED &&
        ::mmap(map_, size_, PROT_READ, MAP_PRIVATE | MAP_FIXED, fd, 0) != MAP_FAILED) {
      ::close(fd);
      data_ = static_cast<const char*>(map_);
      return;
    }
    if (map_ != MAP_FAILED) ::munmap(map_, map_size_);
    map_ = nullptr;
    size_ = 0;
  }
  // Not mappable: read it all.
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n < 0) {
      ::close(fd);
      throw InputError(path, "", std::string("read failed: ") + std::strerror(errno));
    }
    if (n == 0) break;
    if (text.size() + static_cast<size_t>(n) > kMaxStreamedInputBytes) {
      ::close(fd);
      throw InputError(path, "", "holds more than " + std::to_string(kMaxStreamedInputBytes >> 20) +
                                     " MiB, the most avdet reads from a pipe; give it as a file");
    }
    text.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  copy_ = simdjson::padded_string(text);
  data_ = copy_.data();
  size_ = copy_.size();
}

bool MappedFile::SetByte(size_t offset, char c) {
  if (offset >= size_) return false;
  if (!map_) {
    copy_.data()[offset] = c;
    return true;
  }
  const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
  char* base = static_cast<char*>(map_);
  char* start = base + offset / page * page;
  if (::mprotect(start, page, PROT_READ | PROT_WRITE) != 0) return false;
  base[offset] = c;
  return true;
}

void MappedFile::Release(size_t begin, size_t end) const {
  if (!map_) return;
  end = std::min(end, size_);
  const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
  const size_t first = (begin + page - 1) / page * page, last = end / page * page;
  if (first < last) ::madvise(static_cast<char*>(map_) + first, last - first, MADV_DONTNEED);
}

MappedFile::~MappedFile() {
  if (map_) ::munmap(map_, map_size_);
}

}  // namespace avdet
