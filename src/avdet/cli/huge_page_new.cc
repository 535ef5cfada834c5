// Global operator new/delete for the avdet program: blocks of 1 MiB and
// more are mapped directly and marked for transparent huge pages.
//
// Why: scoring a large prediction file touches tens of megabytes of fresh
// memory (the JSON parser's structural index, the flat box arrays), and on
// virtual machines every first touch of a 4 KiB page is expensive; with
// 2 MiB pages the same memory costs a few hundred faults instead of tens of
// thousands. Smaller blocks go to malloc as usual. Only the command-line
// program replaces the operators; the library never does.
//
// A freed mapped block is kept (up to kCacheBlocks of them, kCacheBytes in
// all) and handed to the next request it fits, the smallest that fits
// first: its pages are resident already, so the stages of a run that free
// and allocate arrays of like sizes (a reader's raw records, then the sets
// built from them) touch fresh memory once rather than each time.
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <new>

namespace {

constexpr size_t kHugeThreshold = size_t{1} << 20;
constexpr size_t kHugePage = size_t{2} << 20;
constexpr uint64_t kMagicMapped = 0x6176646574686d70ULL;  // "avdethmp"
constexpr uint64_t kMagicMalloc = 0x617664657461636dULL;  // "avdetacm"

// Every block carries a 16-byte header, which keeps the 16-byte alignment
// of max_align_t and tells delete how the block was obtained.
struct alignas(16) Header {
  uint64_t magic;
  uint64_t mapped_size;  // 0 for malloc'd blocks
};

constexpr size_t kCacheBlocks = 16;
constexpr size_t kCacheBytes = size_t{256} << 20;

// The freed mapped blocks kept for reuse.
struct BlockCache {
  std::mutex mutex;
  Header* blocks[kCacheBlocks] = {};
  size_t bytes = 0;

  // The smallest kept block of at least `mapped` bytes, taken out; null if none.
  Header* Take(size_t mapped) {
    std::lock_guard<std::mutex> lock(mutex);
    size_t best = kCacheBlocks;
    for (size_t k = 0; k < kCacheBlocks; ++k) {
      if (blocks[k] && blocks[k]->mapped_size >= mapped &&
          (best == kCacheBlocks || blocks[k]->mapped_size < blocks[best]->mapped_size)) {
        best = k;
      }
    }
    if (best == kCacheBlocks) return nullptr;
    Header* h = blocks[best];
    blocks[best] = nullptr;
    bytes -= h->mapped_size;
    return h;
  }
  // Keeps `h` if there is room; false if not (the caller unmaps it).
  bool Keep(Header* h) {
    std::lock_guard<std::mutex> lock(mutex);
    if (bytes + h->mapped_size > kCacheBytes) return false;
    for (Header*& slot : blocks) {
      if (!slot) {
        slot = h;
        bytes += h->mapped_size;
        return true;
      }
    }
    return false;
  }
};

BlockCache& Cache() {
  static BlockCache* cache = new BlockCache;  // never destroyed: delete may run during exit
  return *cache;
}

void* Allocate(size_t size) noexcept {
  const size_t total = size + sizeof(Header);
  if (total < size) return nullptr;  // overflow
  Header* header;
  if (total >= kHugeThreshold) {
    const size_t mapped = (total + kHugePage - 1) / kHugePage * kHugePage;
    if (Header* kept = Cache().Take(mapped)) return kept + 1;  // its mapped_size stays its own
    void* p = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) return nullptr;
    madvise(p, mapped, MADV_HUGEPAGE);
    header = static_cast<Header*>(p);
    *header = Header{kMagicMapped, mapped};
  } else {
    header = static_cast<Header*>(std::malloc(total));
    if (header == nullptr) return nullptr;
    *header = Header{kMagicMalloc, 0};
  }
  return header + 1;
}

void Release(void* p) noexcept {
  if (p == nullptr) return;
  Header* header = static_cast<Header*>(p) - 1;
  if (header->magic == kMagicMapped) {
    if (!Cache().Keep(header)) munmap(header, header->mapped_size);
  } else {
    std::free(header);
  }
}

void* AllocateOrThrow(size_t size) {
  for (;;) {
    if (void* p = Allocate(size == 0 ? 1 : size)) return p;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

}  // namespace

void* operator new(size_t size) { return AllocateOrThrow(size); }
void* operator new[](size_t size) { return AllocateOrThrow(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept { return Allocate(size == 0 ? 1 : size); }
void* operator new[](size_t size, const std::nothrow_t&) noexcept { return Allocate(size == 0 ? 1 : size); }
void operator delete(void* p) noexcept { Release(p); }
void operator delete[](void* p) noexcept { Release(p); }
void operator delete(void* p, size_t) noexcept { Release(p); }
void operator delete[](void* p, size_t) noexcept { Release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { Release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { Release(p); }
