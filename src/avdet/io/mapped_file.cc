#include "avdet/io/mapped_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>

#include "avdet/core/error.h"

namespace avdet {
namespace {

// The mappings a SIGBUS may come from: [begin, end) of each one's pages of
// the file, and whether a fault met it. Read by the handler without locks.
struct BusGuardSlot {
  std::atomic<bool> used{false};
  std::atomic<uintptr_t> begin{0}, end{0};
  std::atomic<bool> faulted{false};
};
constexpr int kBusGuardSlots = 256;
BusGuardSlot g_bus_guard_slots[kBusGuardSlots];
struct sigaction g_bus_previous {};
uintptr_t g_bus_page = 4096;

void OnBusError(int signal, siginfo_t* info, void* context) {
  const auto address = reinterpret_cast<uintptr_t>(info->si_addr);
  for (BusGuardSlot& slot : g_bus_guard_slots) {
    const uintptr_t begin = slot.begin.load(std::memory_order_acquire);
    const uintptr_t end = slot.end.load(std::memory_order_acquire);
    if (begin == 0 || address < begin || address >= end) continue;
    // Zero pages from the faulting one to the end of the file's pages: the
    // reader goes on over zeros and CheckUnchanged reports the change.
    const uintptr_t from = address / g_bus_page * g_bus_page;
    if (::mmap(reinterpret_cast<void*>(from), end - from, PROT_READ | PROT_WRITE,
               MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0) != MAP_FAILED) {
      slot.faulted.store(true, std::memory_order_release);
      return;
    }
    break;
  }
  // Not a fault of a mapped input: as the handler before would.
  if ((g_bus_previous.sa_flags & SA_SIGINFO) && g_bus_previous.sa_sigaction) {
    g_bus_previous.sa_sigaction(signal, info, context);
  } else if (g_bus_previous.sa_handler != SIG_DFL && g_bus_previous.sa_handler != SIG_IGN &&
             g_bus_previous.sa_handler) {
    g_bus_previous.sa_handler(signal);
  } else {
    // The default: back to it, and the faulting access, run again, ends
    // the process with SIGBUS as it would have.
    struct sigaction fallback {};
    fallback.sa_handler = SIG_DFL;
    sigemptyset(&fallback.sa_mask);
    ::sigaction(SIGBUS, &fallback, nullptr);
  }
}

void InstallBusGuard() {
  static const bool installed = [] {
    g_bus_page = static_cast<uintptr_t>(::sysconf(_SC_PAGESIZE));
    struct sigaction action {};
    action.sa_sigaction = OnBusError;
    action.sa_flags = SA_SIGINFO | SA_RESTART;
    sigemptyset(&action.sa_mask);
    return ::sigaction(SIGBUS, &action, &g_bus_previous) == 0;
  }();
  static_cast<void>(installed);
}

// A slot for [begin, end); -1 when every slot is taken.
int GuardMapping(const void* begin, size_t bytes) {
  InstallBusGuard();
  for (int k = 0; k < kBusGuardSlots; ++k) {
    BusGuardSlot& slot = g_bus_guard_slots[k];
    bool expected = false;
    if (!slot.used.compare_exchange_strong(expected, true)) continue;
    slot.faulted.store(false, std::memory_order_relaxed);
    slot.end.store(reinterpret_cast<uintptr_t>(begin) + bytes, std::memory_order_release);
    slot.begin.store(reinterpret_cast<uintptr_t>(begin), std::memory_order_release);
    return k;
  }
  return -1;
}

void UnguardMapping(int k) {
  BusGuardSlot& slot = g_bus_guard_slots[k];
  slot.begin.store(0, std::memory_order_release);
  slot.end.store(0, std::memory_order_release);
  slot.used.store(false, std::memory_order_release);
}

}  // namespace

MappedFile::MappedFile(const std::string& path) : path_(path) {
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
    // Reserve zero pages for file and padding, then map the file over the
    // start, its pages guarded against the file's shrinking.
    map_ = ::mmap(nullptr, map_size_, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (map_ != MAP_FAILED) guard_ = GuardMapping(map_, (size_ + page - 1) / page * page);
    if (map_ != MAP_FAILED && guard_ >= 0 &&
        ::mmap(map_, size_, PROT_READ, MAP_PRIVATE | MAP_FIXED, fd, 0) != MAP_FAILED) {
      ::close(fd);
      data_ = static_cast<const char*>(map_);
      return;
    }
    if (guard_ >= 0) UnguardMapping(guard_);
    guard_ = -1;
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

bool MappedFile::Changed() const {
  return guard_ >= 0 && g_bus_guard_slots[guard_].faulted.load(std::memory_order_acquire);
}

void MappedFile::CheckUnchanged() const {
  if (!Changed()) return;
  struct stat st {};
  const std::string now = ::stat(path_.c_str(), &st) == 0 ? ", now " + std::to_string(st.st_size) : "";
  throw InputError(path_, "",
                   "the file shrank while it was read (" + std::to_string(size_) + " bytes when opened" + now +
                       "): another program changed it; read it again once it is complete");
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
  if (guard_ >= 0) UnguardMapping(guard_);
  if (map_) ::munmap(map_, map_size_);
}

}  // namespace avdet
