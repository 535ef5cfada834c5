#include "avdet/io/output_files.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string_view>
#include <thread>

#include "avdet/core/error.h"
#include "avdet/core/output_error.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

std::mutex& RegistryMutex() {
  static std::mutex mutex;
  return mutex;
}

std::set<std::string>& Registry() {
  static std::set<std::string> paths;
  return paths;
}

// `inner` is `outer` or lies below it (both normalized, absolute).
bool PathWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

// True if `inner` is `outer` or lies below it (both made absolute, links resolved
// where they exist).
bool IsInside(const fs::path& inner, const fs::path& outer) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(fs::absolute(inner, ec), ec);
  const fs::path b = fs::weakly_canonical(fs::absolute(outer, ec), ec);
  if (ec) return false;
  return PathWithin(a, b);  // an empty component (a trailing separator) is skipped
}

void RemoveQuietly(const std::string& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
}

}  // namespace

void RefuseOutputOverInput(const std::string& output, const std::vector<std::string>& inputs,
                           const std::vector<InputDirectory>& directories) {
  std::error_code ec;
  const bool exists = fs::exists(output, ec);
  // Every file under an input folder is an input, whatever its kind.
  std::vector<std::string> all = inputs;
  for (const InputDirectory& dir : directories) all.push_back(dir.path);
  const bool folder = exists && fs::is_directory(output, ec);
  for (const std::string& input : exists ? all : std::vector<std::string>{}) {
    if (input.empty() || !fs::exists(input, ec)) continue;
    if (fs::is_directory(input, ec)) {
      if (IsInside(output, input)) {
        throw InputError(output, "", std::string(folder ? "lies" : "is a file") + " inside " + input +
                                         ", an input of this command; write the output elsewhere");
      }
    } else if (fs::equivalent(output, input, ec)) {
      throw InputError(output, "", "is an input of this command (" + input + "); write the output elsewhere");
    }
    // An output folder is replaced whole: it must not hold an input.
    if (folder && IsInside(input, output)) {
      throw InputError(output, "", "holds " + input +
                                       ", an input of this command, and would be replaced; write the output elsewhere");
    }
  }
  std::string extension = fs::path(output).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const InputDirectory& dir : directories) {
    if (dir.path.empty() || !fs::is_directory(dir.path, ec) || !IsInside(output, dir.path)) continue;
    for (const std::string& e : dir.extensions) {
      if (e == extension) {
        throw InputError(output, "", "would be read as an input: it is a " + e + " file inside " + dir.path +
                                         ", which this command reads; write the output elsewhere");
      }
    }
  }
}

namespace {

// The paths an output stands for, made absolute and compared component by
// component: with every link resolved (a file's own link followed even
// where it leads nowhere yet, as it is written), and the entry itself with
// only its folder resolved (a folder's swap replaces the entry, not what a
// link there leads to).
std::vector<fs::path> OutputForms(const NamedOutput& output) {
  std::error_code ec;
  std::string path = output.path;
  if (!output.folder) {
    try {
      path = ResolveOutputFile(output.path).path;
    } catch (const std::exception&) {
      // refused where it is written, with its own message
    }
  }
  fs::path absolute = fs::absolute(path, ec);
  if (absolute.filename().empty()) absolute = absolute.parent_path();  // a trailing separator
  std::vector<fs::path> forms;
  const fs::path resolved = fs::weakly_canonical(absolute, ec);
  forms.push_back(ec ? absolute.lexically_normal() : resolved);
  const fs::path name = absolute.filename();
  if (name != "." && name != "..") {
    const fs::path parent = fs::weakly_canonical(absolute.parent_path(), ec);
    if (!ec) forms.push_back(parent / name);
  }
  return forms;
}

// `inner` (or a folder above it) is the existing file or folder `outer`,
// by device and inode: hard links, bind mounts.
bool SameObjectOrWithin(const std::string& inner, const std::string& outer, bool outer_folder) {
  struct stat o {};
  if (::stat(outer.c_str(), &o) != 0) return false;
  std::error_code ec;
  fs::path p = fs::absolute(inner, ec);
  if (ec) return false;
  for (;;) {
    struct stat st {};
    if (::stat(p.c_str(), &st) == 0 && st.st_dev == o.st_dev && st.st_ino == o.st_ino) return true;
    if (!outer_folder || !p.has_relative_path()) return false;
    p = p.parent_path();
  }
}

}  // namespace

void RefuseOverlappingOutputs(const std::vector<NamedOutput>& outputs) {
  for (size_t b = 0; b < outputs.size(); ++b) {
    const NamedOutput& later = outputs[b];
    if (later.path.empty()) continue;
    const std::vector<fs::path> later_forms = OutputForms(later);
    for (size_t a = 0; a < b; ++a) {
      const NamedOutput& earlier = outputs[a];
      if (earlier.path.empty()) continue;
      const std::string other = earlier.option + " " + earlier.path;
      bool same = SameObjectOrWithin(later.path, earlier.path, false);
      bool inside = false, holds = false;
      for (const fs::path& x : OutputForms(earlier)) {
        for (const fs::path& y : later_forms) {
          same = same || x == y;
          inside = inside || (earlier.folder && PathWithin(y, x));
          holds = holds || (later.folder && PathWithin(x, y));
        }
      }
      inside = inside || (earlier.folder && SameObjectOrWithin(later.path, earlier.path, true));
      holds = holds || (later.folder && SameObjectOrWithin(earlier.path, later.path, true));
      if (same) {
        throw InputError(later.path, "", "is the same " + std::string(later.folder || earlier.folder ? "path" : "file") +
                                             " as " + other + ", another output of this command; give each output its own path");
      }
      if (inside) {
        throw InputError(later.path, "", "lies inside " + other +
                                             ", an output folder that this command replaces whole; write it elsewhere");
      }
      if (holds) {
        throw InputError(later.path, "", "holds " + other +
                                             ", another output of this command, and would be replaced whole; write them apart");
      }
    }
  }
}

namespace {

// Why the folder `path` may not be replaced: "" when it may (absent, an
// empty folder, or one that holds kOutputMarker).
std::string WhyNotReplaceable(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return "";
  if (!fs::is_directory(path, ec)) return "exists and is not a folder; expected the path of a folder to write";
  if (!fs::is_empty(path, ec) && !fs::exists(fs::path(path) / kOutputMarker, ec)) {
    return "exists and was not written by avdet (no " + std::string(kOutputMarker) +
           " inside); choose another output folder, or remove this one yourself";
  }
  return "";
}

}  // namespace

void RefuseForeignFolder(const std::string& path, const std::string& command) {
  if (const std::string why = WhyNotReplaceable(path); !why.empty()) throw InputError(path, "", why);
  std::error_code ec;
  const fs::path marker = fs::path(path) / kOutputMarker;
  if (!command.empty() && fs::exists(marker, ec)) {
    std::ifstream in(marker);
    std::string line;
    std::getline(in, line);
    const std::string expected = "written by avdet " + command;
    if (line != expected) {
      throw InputError(path, "",
                       "holds the output of another command (" + PrintableText(line) + "), not of avdet " + command +
                           ", whose files would mix with it; choose another output folder");
    }
  }
}

std::string TemporarySiblingName(const std::string& dir, const std::string& name, const std::string& suffix,
                                 size_t reserve) {
  long limit = ::pathconf(dir.empty() ? "." : dir.c_str(), _PC_NAME_MAX);
  if (limit <= 0) limit = 255;  // POSIX names no limit here: the common one
  const size_t fixed = 1 + suffix.size() + reserve;
  size_t keep = static_cast<size_t>(limit) > fixed ? static_cast<size_t>(limit) - fixed : 0;
  if (keep >= name.size()) return "." + name + suffix;
  // Never half a UTF-8 character: back to the start of the one cut.
  while (keep > 0 && (static_cast<unsigned char>(name[keep]) & 0xC0) == 0x80) --keep;
  return "." + name.substr(0, keep) + suffix;
}

OutputFolder::OutputFolder(std::string path, std::string command)
    : path_(std::move(path)), command_(std::move(command)) {
  std::error_code ec;
  const fs::path target(path_);
  if (target.filename().empty()) throw InputError(path_, "", "expected the path of a folder to write");
  RefuseForeignFolder(path_);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(path_, "", "cannot create the folder it goes in: " + ec.message());
  static std::atomic<int> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    // Room for ".old", the earlier output's name where it is moved aside.
    const fs::path work =
        parent / TemporarySiblingName(parent.string(), target.filename().string(),
                                      ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++), 4);
    if (::mkdir(work.c_str(), 0777) == 0) {
      work_ = work.string();
      RegisterTemporary(work_);
      return;
    }
    if (errno != EEXIST) {
      throw InputError(path_, "", std::string("cannot write here: ") + std::strerror(errno) + " in " +
                                      parent.string());
    }
  }
  throw InputError(path_, "", "cannot create a temporary folder beside it");
}

OutputFolder::~OutputFolder() {
  if (!committed_ && !work_.empty()) {
    RemoveQuietly(work_);
    UnregisterTemporary(work_);
  }
}

namespace {

// rename(2) with renameat2's flags; -1 with errno ENOSYS where the C
// library has none.
int RenameWithFlags(const std::string& from, const std::string& to, unsigned flags) {
#if defined(RENAME_NOREPLACE) && defined(RENAME_EXCHANGE)
  return ::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), flags);
#else
  (void)from, (void)to, (void)flags;
  errno = ENOSYS;
  return -1;
#endif
}

#if defined(RENAME_NOREPLACE) && defined(RENAME_EXCHANGE)
constexpr unsigned kNoReplace = RENAME_NOREPLACE, kExchange = RENAME_EXCHANGE;
#else
constexpr unsigned kNoReplace = 1, kExchange = 2;
#endif

// The file system (or the kernel) has no renameat2 flags.
bool NoRenameFlags(int error) { return error == ENOSYS || error == EINVAL || error == ENOTSUP || error == EOPNOTSUPP; }

}  // namespace

void OutputFolder::Commit() {
  {
    std::ofstream marker(fs::path(work_) / kOutputMarker);
    marker << "written by avdet " << command_ << "\n";
    if (!marker) throw InputError(path_, "", "cannot write the output marker");
  }
  const auto done = [&] {
    committed_ = true;
    UnregisterTemporary(work_);
  };
  // Where nothing stands: into place, never over what came meanwhile.
  if (RenameWithFlags(work_, path_, kNoReplace) == 0) return done();
  int error = errno;
  if (error == EEXIST) {
    // Something stands there now: replaced only if it may be, checked again.
    if (const std::string why = WhyNotReplaceable(path_); !why.empty()) throw InputError(path_, "", why);
    // Until what was moved aside is known to be replaceable, an interruption
    // must not remove it: work_ is not a temporary meanwhile.
    UnregisterTemporary(work_);
    if (RenameWithFlags(work_, path_, kExchange) == 0) {
      // work_ now holds what stood at path_: checked once more, swapped back
      // if it was changed between the check and the exchange.
      if (const std::string why = WhyNotReplaceable(work_); !why.empty()) {
        if (RenameWithFlags(work_, path_, kExchange) != 0) {
          const std::string reason = std::strerror(errno);
          committed_ = true;  // work_ is not ours to remove now
          throw InputError(path_, "", "was replaced while the output was written, and what stood there is now " +
                                          work_ + " (it could not be moved back: " + reason + ")");
        }
        RegisterTemporary(work_);  // the new output again
        throw InputError(path_, "", why);
      }
      RegisterTemporary(work_);
      RemoveQuietly(work_);  // the earlier output
      return done();
    }
    error = errno;
    RegisterTemporary(work_);
  }
  if (!NoRenameFlags(error)) {
    throw InputError(path_, "", std::string("cannot move the new output into place: ") + std::strerror(error));
  }
  // No renameat2 flags here: the earlier output moved aside, checked, and
  // moved back if it is not one; rename(2) never replaces a folder that
  // holds anything.
  if (const std::string why = WhyNotReplaceable(path_); !why.empty()) throw InputError(path_, "", why);
  std::error_code ec;
  std::string old;
  if (fs::exists(fs::symlink_status(path_, ec))) {
    old = work_ + ".old";
    RegisterTemporary(old);
    if (::rename(path_.c_str(), old.c_str()) != 0) {
      const std::string reason = std::strerror(errno);
      UnregisterTemporary(old);
      throw InputError(path_, "", "cannot move the earlier output aside: " + reason);
    }
    if (const std::string why = WhyNotReplaceable(old); !why.empty()) {
      UnregisterTemporary(old);
      if (::rename(old.c_str(), path_.c_str()) != 0) {
        throw InputError(path_, "", "was replaced while the output was written, and what stood there is now " + old +
                                        " (it could not be moved back: " + std::strerror(errno) + ")");
      }
      throw InputError(path_, "", why);
    }
  }
  if (::rename(work_.c_str(), path_.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    if (!old.empty()) {
      ::rename(old.c_str(), path_.c_str());  // put the earlier output back
      UnregisterTemporary(old);
    }
    throw InputError(path_, "", "cannot move the new output into place: " + reason);
  }
  done();
  if (!old.empty()) {
    RemoveQuietly(old);
    UnregisterTemporary(old);
  }
}

namespace {

TemporaryRegistryHooks& ForwardedRegistry() {
  static TemporaryRegistryHooks hooks;
  return hooks;
}

void AddLocal(const std::string& path) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry().insert(path);
}

void RemoveLocal(const std::string& path) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry().erase(path);
}

}  // namespace

void RegisterTemporary(const std::string& path) {
  const TemporaryRegistryHooks& forward = ForwardedRegistry();
  forward.add ? forward.add(path) : AddLocal(path);
}

void UnregisterTemporary(const std::string& path) {
  const TemporaryRegistryHooks& forward = ForwardedRegistry();
  forward.remove ? forward.remove(path) : RemoveLocal(path);
}

TemporaryRegistryHooks ThisTemporaryRegistry() { return TemporaryRegistryHooks{&AddLocal, &RemoveLocal}; }

void UseTemporaryRegistry(const TemporaryRegistryHooks& hooks) { ForwardedRegistry() = hooks; }

namespace {

// The signals that end the process by default and come from outside it
// (not those a fault raises: SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP,
// SIGABRT, SIGSYS), but SIGPIPE and SIGXFSZ (below).
std::vector<int> WaitedSignals() {
  std::vector<int> signals = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF, SIGIO,
                              SIGXCPU};
#ifdef SIGSTKFLT
  signals.push_back(SIGSTKFLT);
#endif
#ifdef SIGPWR
  signals.push_back(SIGPWR);
#endif
  for (int s = SIGRTMIN; s <= SIGRTMAX; ++s) signals.push_back(s);
  return signals;
}

// SIGPIPE (a write to a closed pipe or socket) and SIGXFSZ (a write past
// the file size limit) go to the thread that wrote, where the waiting
// thread cannot see them: caught there and passed on to it.
constexpr int kForwardedSignals[] = {SIGPIPE, SIGXFSZ};

std::atomic<bool> cleanup_thread_ready{false};
pthread_t cleanup_thread;

void ForwardToCleanupThread(int signal) {
  if (cleanup_thread_ready.load()) ::pthread_kill(cleanup_thread, signal);  // async-signal-safe
}

bool IgnoredAtStart(int signal) {
  struct sigaction current {};
  return ::sigaction(signal, nullptr, &current) == 0 && current.sa_handler == SIG_IGN;
}

}  // namespace

void InstallInterruptCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    // A signal ignored when the program starts (nohup, a shell's background
    // job) stays ignored.
    sigset_t waited, forwarded;
    sigemptyset(&waited);
    sigemptyset(&forwarded);
    for (int signal : WaitedSignals()) {
      if (!IgnoredAtStart(signal)) sigaddset(&waited, signal);
    }
    for (int signal : kForwardedSignals) {
      if (!IgnoredAtStart(signal)) sigaddset(&forwarded, signal);
    }
    // The waiting thread starts with the forwarded signals blocked too, so
    // that they are only ever waited for there.
    sigset_t all = waited;
    for (int signal : kForwardedSignals) {
      if (sigismember(&forwarded, signal)) sigaddset(&all, signal);
    }
    sigset_t before;
    if (pthread_sigmask(SIG_BLOCK, &all, &before) != 0) return;
    std::thread waiter([all] {
      int signal = 0;
      if (sigwait(&all, &signal) != 0) return;
      {
        std::lock_guard<std::mutex> lock(RegistryMutex());
        for (const std::string& path : Registry()) RemoveQuietly(path);
        // A thread still writing may have recreated a file: once more.
        for (const std::string& path : Registry()) RemoveQuietly(path);
      }
      ::_exit(128 + signal);
    });
    cleanup_thread = waiter.native_handle();
    waiter.detach();
    cleanup_thread_ready = true;
    // This thread (and those it starts) keeps the waited signals blocked and
    // catches the forwarded ones (unless they were blocked at the start).
    sigset_t unblock;
    sigemptyset(&unblock);
    for (int signal : kForwardedSignals) {
      if (sigismember(&forwarded, signal) && !sigismember(&before, signal)) sigaddset(&unblock, signal);
    }
    pthread_sigmask(SIG_UNBLOCK, &unblock, nullptr);
    for (int signal : kForwardedSignals) {
      if (!sigismember(&forwarded, signal)) continue;
      struct sigaction action {};
      action.sa_handler = &ForwardToCleanupThread;
      sigemptyset(&action.sa_mask);
      action.sa_flags = SA_RESTART;
      ::sigaction(signal, &action, nullptr);
    }
  });
}

unsigned OutputFileMode(const std::string& target) {
  struct stat existing {};
  if (::stat(target.c_str(), &existing) == 0) return existing.st_mode & 07777u & ~static_cast<unsigned>(S_ISUID | S_ISGID);
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666u & ~static_cast<unsigned>(mask);
}

OutputFileTarget ResolveOutputFile(const std::string& path) {
  OutputFileTarget target{path, false};
  for (int links = 0;; ++links) {
    struct stat st {};
    if (::lstat(target.path.c_str(), &st) != 0) return target;  // a file to create
    if (S_ISREG(st.st_mode)) return target;
    if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) || S_ISFIFO(st.st_mode)) {
      target.write_through = true;
      return target;
    }
    if (S_ISDIR(st.st_mode)) {
      throw OutputError(path, target.path == path ? "is a directory; expected the path of a file to write"
                                                  : "leads to the directory " + target.path +
                                                        "; expected the path of a file to write");
    }
    if (!S_ISLNK(st.st_mode)) throw OutputError(path, "is not a regular file (a socket?); expected a file to write");
    if (links == 40) throw OutputError(path, "too many levels of symbolic links");
    std::error_code ec;
    const fs::path to = fs::read_symlink(target.path, ec);
    if (ec) throw OutputError(path, "cannot read the symbolic link: " + ec.message());
    target.path = (to.is_absolute() ? to : fs::path(target.path).parent_path() / to).string();
  }
}

std::string OutputFileTarget::TemporaryName() const {
  static std::atomic<int> counter{0};
  std::error_code ec;
  const fs::path target(path);
  const fs::path dir = write_through ? fs::temp_directory_path(ec)
                       : target.has_parent_path() ? target.parent_path()
                                                  : fs::path(".");
  return (dir / TemporarySiblingName(dir.string(), target.filename().string(),
                                     ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++)))
      .string();
}

namespace {

// Writes all of `content` to `fd`; false (errno set) on failure.
bool WriteAll(int fd, const char* content, size_t size) {
  size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd, content + written, size - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    written += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

void WriteThrough(const std::string& device, std::string_view content, const std::string& named) {
  const int fd = ::open(device.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw OutputError(named, std::string("cannot open for writing: ") + std::strerror(errno));
  if (!WriteAll(fd, content.data(), content.size())) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    throw OutputError(named, "write failed: " + reason);
  }
  if (::close(fd) != 0) throw OutputError(named, std::string("close failed: ") + std::strerror(errno));
}

void CommitTemporaryFile(const std::string& temp, const OutputFileTarget& target, const std::string& named) {
  if (target.write_through) {
    std::string content;
    {
      std::ifstream in(temp, std::ios::binary);
      std::ostringstream bytes;
      bytes << in.rdbuf();
      content = bytes.str();
      if (!in) {
        std::remove(temp.c_str());
        throw OutputError(named, "cannot read back the temporary file " + temp);
      }
    }
    std::remove(temp.c_str());
    WriteThrough(target.path, content, named);
    return;
  }
  if (::chmod(temp.c_str(), static_cast<mode_t>(OutputFileMode(target.path))) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temp.c_str());
    throw OutputError(named, "cannot set permissions: " + reason);
  }
  std::error_code ec;
  fs::rename(temp, target.path, ec);
  if (ec) {
    std::remove(temp.c_str());
    throw OutputError(named, "cannot rename the temporary file: " + ec.message());
  }
}

}  // namespace avdet
