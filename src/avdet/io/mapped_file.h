// A read-only view of a whole input file, padded for simdjson.
//
// Regular files are memory-mapped (the page cache is read in place: no
// copy, no fresh memory; pages are mapped as they are first read), with at least SIMDJSON_PADDING readable zero
// bytes after the end; pipes (/dev/stdin) are read into a padded buffer,
// at most kMaxStreamedInputBytes. Devices (/dev/zero) are refused.
//
// A mapped file that shrinks while it is read (another program truncates or
// rewrites it) would end the process with SIGBUS at the first page past its
// new end. A SIGBUS handler (installed with the first mapping, on whatever
// thread) maps zero pages over the rest of the mapping that faulted and
// notes it; the reading goes on over zeros (no jump out of the parser, which
// may run on any thread), and CheckUnchanged, which every reader calls
// before it reports an error or returns, turns it into an InputError naming
// the file. A fault outside every mapping goes to the handler installed
// before (or the default: the process ends as it would have). When the
// handler's table of mappings is full, a file is read into memory instead.
#pragma once

#include <simdjson.h>

#include <string>

namespace avdet {

// The most bytes read from a pipe, which has no size to check beforehand.
inline constexpr size_t kMaxStreamedInputBytes = size_t{1} << 30;

class MappedFile {
 public:
  // Throws InputError naming `path` when it cannot be opened or read.
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const char* data() const { return data_; }
  size_t size() const { return size_; }
  std::string_view view() const { return {data_, size_}; }
  simdjson::padded_string_view padded() const {
    return simdjson::padded_string_view(data_, size_, size_ + simdjson::SIMDJSON_PADDING);
  }

  // Whether a page of the mapping was gone when read: the file shrank while
  // mapped, and what was read past its new end reads as zeros.
  bool Changed() const;
  // Throws InputError naming the file when Changed().
  void CheckUnchanged() const;

  // Writes `c` over byte `offset` of this process's view (never the file:
  // the mapping is private, and only the page holding the byte is copied).
  // False when the page cannot be made writable.
  bool SetByte(size_t offset, char c);
  // Lets the system reclaim the whole pages inside [begin, end) of a mapped
  // file, which read back from the file if touched again; pages holding a
  // byte SetByte wrote must not be released while it is needed. Nothing for
  // a file read into memory.
  void Release(size_t begin, size_t end) const;

 private:
  std::string path_;
  int guard_ = -1;  // the handler's slot for this mapping; -1: none
  const char* data_ = nullptr;
  size_t size_ = 0;
  void* map_ = nullptr;  // the whole reservation when mapped
  size_t map_size_ = 0;
  simdjson::padded_string copy_;  // when not mapped
};

}  // namespace avdet
