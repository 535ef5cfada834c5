// The program's allocator is jemalloc (linked by src/CMakeLists.txt); this
// is its configuration, which jemalloc reads from this symbol when it
// starts (MALLOC_CONF in the environment still overrides it).
//
// thp:always: jemalloc marks its arenas for transparent huge pages
// (madvise), so that the tens of megabytes a scoring run touches once (the
// JSON parser's index, the flat box arrays) cost a few hundred page faults
// instead of tens of thousands: on the 50,000-image case, 108 ms against
// 141 ms for the hand-written huge-page operator new it replaced and 250 ms
// for glibc's malloc, on two threads (results/bench/README.md). Freed pages
// stay with jemalloc for its decay time, so frame loops and training steps
// do not fault the same buffers in again.
extern "C" {
// NOLINTNEXTLINE: the name and type jemalloc looks for.
const char* malloc_conf = "thp:always,metadata_thp:always";
}
