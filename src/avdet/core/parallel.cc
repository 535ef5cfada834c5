#include "avdet/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace avdet {
namespace {

constexpr int kMaxHelpers = 255;
// How long a helper waits spinning for the next job before it sleeps, in a
// FastSession.
constexpr auto kSpin = std::chrono::milliseconds(20);

std::atomic<int> open_sessions{0};

// One ParallelFor: its shares, taken in order by whoever is free.
struct Job {
  const std::function<void(size_t)>* fn = nullptr;
  size_t shares = 0;
  std::atomic<size_t> next{0};
  std::mutex error_mutex;
  size_t error_share = 0;
  std::exception_ptr error;

  // Runs shares until none is left.
  void Work() {
    for (size_t s = next.fetch_add(1); s < shares; s = next.fetch_add(1)) {
      try {
        (*fn)(s);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error || s < error_share) {
          error = std::current_exception();
          error_share = s;
        }
      }
    }
  }
};

class Pool {
 public:
  // Runs `job` on the caller and up to `helpers` helpers; false (nothing
  // run) when another job holds the pool.
  bool TryRun(Job* job, int helpers) {
    std::unique_lock<std::mutex> running(run_mutex_, std::try_to_lock);
    if (!running.owns_lock()) return false;
    Spawn(helpers);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      wanted_ = helpers;
      current_.store(job);
      generation_.fetch_add(1);
    }
    wake_.notify_all();
    job->Work();
    // No helper takes the job from here on; wait for those inside it.
    current_.store(nullptr);
    while (inside_.load() != 0) std::this_thread::yield();
    return true;
  }

 private:
  void Spawn(int helpers) {
    // A helper starts from the generation before the job it is spawned
    // for, which it then takes however late it starts.
    const uint64_t before = generation_.load();
    while (spawned_ < std::min(helpers, kMaxHelpers)) {
      const int index = ++spawned_;
      std::thread([this, index, before] { Help(index, before); }).detach();
    }
  }

  void Help(int index, uint64_t seen) {
    for (;;) {
      // Spin a while for the next job, then sleep until one comes.
      const auto until = std::chrono::steady_clock::now() + kSpin;
      uint64_t now = generation_.load();
      for (int k = 0; now == seen; ++k, now = generation_.load()) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();  // a spinning thread lets its core's other thread run
#endif
        if ((k & 1023) == 0 && (open_sessions.load() == 0 || std::chrono::steady_clock::now() > until)) {
          std::unique_lock<std::mutex> lock(mutex_);
          wake_.wait(lock, [&] { return generation_.load() != seen; });
          now = generation_.load();
          break;
        }
      }
      seen = now;
      if (index > wanted_.load()) continue;
      // Counted inside before the job is read: the caller clears the job,
      // then waits for the count, so it never ends a job a helper holds.
      inside_.fetch_add(1);
      if (Job* job = current_.load()) job->Work();
      inside_.fetch_sub(1);
    }
  }

  std::mutex run_mutex_;  // one job at a time
  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<uint64_t> generation_{0};
  std::atomic<Job*> current_{nullptr};
  std::atomic<int> inside_{0};
  std::atomic<int> wanted_{0};
  int spawned_ = 0;  // under run_mutex_
};

Pool& SharedPool() {
  static Pool* pool = new Pool;  // never destroyed: its helpers outlive main
  return *pool;
}

}  // namespace

FastSession::FastSession() { open_sessions.fetch_add(1); }
FastSession::~FastSession() { open_sessions.fetch_sub(1); }

void ParallelFor(size_t shares, int threads, const std::function<void(size_t share)>& fn) {
  if (shares == 0) return;
  const int helpers = static_cast<int>(std::min<size_t>(shares, static_cast<size_t>(std::max(threads, 1)))) - 1;
  Job job;
  job.fn = &fn;
  job.shares = shares;
  if (helpers <= 0) {
    job.Work();
  } else if (!SharedPool().TryRun(&job, helpers)) {
    // The pool is busy: threads of this call's own.
    std::vector<std::thread> own;
    for (int h = 0; h < helpers; ++h) own.emplace_back([&job] { job.Work(); });
    job.Work();
    for (std::thread& t : own) t.join();
  }
  if (job.error) std::rethrow_exception(job.error);
}

}  // namespace avdet
