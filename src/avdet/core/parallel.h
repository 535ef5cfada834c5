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
// The helpers are kept for the life of the process. While a FastSession is
// open they wait between jobs spinning, for up to 20 ms, before they sleep:
// on a virtual machine a thread that wakes a sleeping core waits for it for
// milliseconds (about 4 ms measured on the project's machine), once per job,
// which a scoring run of a dozen jobs would pay each time. Outside a session
// they sleep as soon as a job ends, so that a long job of many small ones (a
// table of many rows, the main job) never holds a second core it does not
// use, beside other processes. One job at a time uses them; a call made
// while they are busy (from another thread, or from inside a share) runs its
// shares on threads of its own, as a pool would not help it.
//
// An exception a share throws is rethrown to the caller once every share
// has run (the one of the lowest share, if several throw).
#pragma once

#include <cstddef>
#include <functional>

namespace avdet {

void ParallelFor(size_t shares, int threads, const std::function<void(size_t share)>& fn);

// While one is alive (on any thread), the helpers spin between jobs: for a
// run of jobs one after another, `avdet score` or a scoring call.
class FastSession {
 public:
  FastSession();
  ~FastSession();
  FastSession(const FastSession&) = delete;
  FastSession& operator=(const FastSession&) = delete;
};

}  // namespace avdet
