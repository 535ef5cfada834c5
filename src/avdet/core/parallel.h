// Running the shares of one job on several threads at once.
//
// ParallelFor(shares, threads, fn) calls fn(s) once for every share s in
// [0, shares), on the calling thread and on up to threads - 1 helper
// threads, and returns when every call has returned. Each thread takes the
// next share no thread has taken, so the caller never waits for a helper
// that has not started: a share a helper does not take, the caller runs.
// What a share computes must not depend on the thread that runs it (each
// writes its own slots): the results are then the same for any count.
//
// The helpers are kept for the life of the process and, between jobs, wait
// spinning for a few milliseconds before they sleep: on a virtual machine a
// thread that wakes a sleeping core waits for it for milliseconds (about 4
// ms measured on the project's machine), once per job, which a scoring run
// of a dozen jobs would pay each time. One job at a time uses them; a call
// made while they are busy (from another thread, or from inside a share)
// runs its shares on threads of its own, as a pool would not help it.
//
// An exception a share throws is rethrown to the caller once every share
// has run (the one of the lowest share, if several throw).
#pragma once

#include <cstddef>
#include <functional>

namespace avdet {

void ParallelFor(size_t shares, int threads, const std::function<void(size_t share)>& fn);

}  // namespace avdet
