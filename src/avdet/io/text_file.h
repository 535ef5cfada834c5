// Reading a whole text file, bounded: the readers of small text formats
// (YOLO label and names files, data.yaml).
#pragma once

#include <string>

namespace avdet {

// The whole file at `path` into *text, whose capacity is reused; refuses
// anything over `max_bytes`. A regular file is read with
// open/fstat/read (the fewest system calls: a dataset is a file per image);
// a FIFO or pipe is read from that descriptor, opened without blocking, up
// to the limit (one nothing writes to is an error at once, never a wait);
// anything else goes through OpenInputFile, which refuses directories and
// other non-regular files with its message.
// Throws InputError naming `path` (too large, unreadable, a directory).
void ReadBoundedTextFile(const std::string& path, const std::string& what, long long max_bytes, std::string* text);

}  // namespace avdet
