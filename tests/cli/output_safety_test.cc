// What commands write, end to end: never one of their own inputs, never
// over a folder avdet did not write, a folder whole or not at all, nothing
// left behind by SIGTERM, file modes from the umask or the replaced file,
// and devices refused before they are read.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include "avdet/io/output_files.h"
#include "test_util.h"

extern char** environ;

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ScratchDir;

using testing::Quote;

using testing::RunAvdet;

using testing::ReadFile;

std::string Sample(const std::string& name) { return testing::DataPath("samples/" + name); }

// Files whose name holds ".tmp." below `dir`, hidden ones included.
std::vector<std::string> Temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path().string());
  }
  return out;
}

// Every regular file below `dir` (hidden ones included) with a hash of its
// bytes, by its path relative to `dir`: what a command must leave as it was.
std::map<std::string, size_t> TreeDigest(const fs::path& dir) {
  std::map<std::string, size_t> out;
  if (fs::is_regular_file(dir)) {
    out[dir.filename().string()] = std::hash<std::string>{}(ReadFile(dir));
    return out;
  }
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = std::hash<std::string>{}(ReadFile(e.path()));
  }
  return out;
}

// The one line of a failed run: "avdet: error: <file>: ...".
void ExpectOneErrorLine(const std::string& output, const std::string& file) {
  EXPECT_THAT(output, ::testing::StartsWith("avdet: error: " + file + ": ")) << output;
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
}

// A tiny synthetic dataset: `scenes` scenes of 6 s.
std::string Synth(const fs::path& where, int scenes) {
  std::string output;
  const std::string path = where.string();
  EXPECT_EQ(RunAvdet("synth --out " + Quote(path) + " --scenes " + std::to_string(scenes) +
                      " --dynamic 0 --minutes 0.1 --seed 3 --quiet",
                  &output),
            0)
      << output;
  return path;
}

TEST(OutputSafety, ScoreNeverWritesOverItsInput) {
  const ScratchDir dir;
  const fs::path pred = dir.path() / "p.json";
  fs::copy_file(Sample("pred.json"), pred);
  const std::string before = ReadFile(pred);
  std::string output;
  EXPECT_EQ(RunAvdet("score --gt " + Quote(Sample("gt_coco.json")) + " --pred " + Quote(pred.string()) + " --out " +
                      Quote(pred.string()),
                  &output),
            1);
  EXPECT_THAT(output, HasSubstr("is an input of this command"));
  // Through a symbolic link and a hard link too.
  fs::create_symlink(pred, dir.path() / "link.json");
  fs::create_hard_link(pred, dir.path() / "hard.json");
  for (const char* alias : {"link.json", "hard.json"}) {
    EXPECT_EQ(RunAvdet("score --gt " + Quote(Sample("gt_coco.json")) + " --pred " + Quote(pred.string()) + " --out " +
                        Quote((dir.path() / alias).string()),
                    &output),
              1)
        << alias;
  }
  EXPECT_EQ(ReadFile(pred), before);
}

TEST(OutputSafety, BaselineNeverWritesOverAFrameOrItsDetections) {
  const ScratchDir dir;
  const fs::path frames = testing::DataPath("bad/frames");
  std::string output;
  // A frame of the run, and a new image file inside the frames folder.
  for (const auto& e : fs::directory_iterator(frames)) {
    const std::string frame = e.path().string();
    const std::string before = ReadFile(frame);
    EXPECT_EQ(RunAvdet("baseline framediff --frames " + Quote(frames.string()) + " --quiet --out " + Quote(frame), &output),
              1);
    EXPECT_THAT(output, HasSubstr("avdet: error: " + frame));
    EXPECT_EQ(ReadFile(frame), before);
    break;
  }
  const fs::path det = dir.path() / "d.json";
  fs::copy_file(Sample("detections.json"), det);
  const std::string before = ReadFile(det);
  EXPECT_EQ(RunAvdet("baseline detector --frames " + Quote(frames.string()) + " --detections " + Quote(det.string()) +
                      " --quiet --out " + Quote(det.string()),
                  &output),
            1);
  EXPECT_EQ(ReadFile(det), before);
}

TEST(OutputSafety, ReproduceChecksItsOptionsAndNeverDeletesWhatItDidNotWrite) {
  const ScratchDir dir;
  fs::create_directories(dir.path() / "x" / "dataset");
  std::ofstream(dir.path() / "x" / "dataset" / "precious.txt") << "keep";
  std::string output;
  EXPECT_EQ(RunAvdet("reproduce --out " + Quote((dir.path() / "x").string()) + " --resamples 0", &output), 1);
  EXPECT_THAT(output, HasSubstr("--resamples"));
  EXPECT_EQ(RunAvdet("reproduce --out " + Quote((dir.path() / "x").string()) + " --row foo", &output), 1);
  EXPECT_THAT(output, HasSubstr("NAME=FILE"));
  EXPECT_EQ(RunAvdet("reproduce --out " + Quote((dir.path() / "x").string()) + " --row Nope=f.json", &output), 1);
  EXPECT_THAT(output, HasSubstr("no row is named \"Nope\""));
  EXPECT_EQ(RunAvdet("reproduce --out " + Quote((dir.path() / "x").string()) + " --threads -1", &output), 1);
  // --seeds: none, too many, a list with a repeat, not a number.
  for (const auto& [seeds, message] : {std::pair<const char*, const char*>{"0", "a count of seeds is 1 to 100, found 0"},
                                       {"100000", "a count of seeds is 1 to 100"},
                                       {"1,2,1", "seed 1 is listed twice"},
                                       {"3,x", "found \"x\""},
                                       {"99999999999999999999", "found \"99999999999999999999\""}}) {
    EXPECT_EQ(RunAvdet("reproduce --out " + Quote((dir.path() / "y").string()) + " --seeds " + seeds, &output), 1) << seeds;
    EXPECT_THAT(output, HasSubstr(message)) << seeds;
    EXPECT_FALSE(fs::exists(dir.path() / "y")) << seeds;
  }
  // The dataset's size: bounded before anything is written.
  for (const auto& [size, message] : {std::pair<const char*, const char*>{"--scenes 0", "--scenes must lie in [1, 1000]"},
                                      {"--scenes 2000", "--scenes must lie in [1, 1000]"},
                                      {"--scenes 3 --dynamic 4", "--dynamic must lie in [0, --scenes]"},
                                      {"--minutes 1e9", "--minutes must lie in [0.01, 600]"}}) {
    EXPECT_EQ(RunAvdet("reproduce --out " + Quote((dir.path() / "y").string()) + " " + size, &output), 1) << size;
    EXPECT_THAT(output, HasSubstr(message)) << size;
    EXPECT_FALSE(fs::exists(dir.path() / "y")) << size;
  }
  // Valid options, a folder avdet did not write: refused, untouched.
  EXPECT_EQ(RunAvdet("reproduce --out " + Quote((dir.path() / "x").string()), &output), 1);
  EXPECT_THAT(output, HasSubstr("was not written by avdet"));
  EXPECT_EQ(ReadFile(dir.path() / "x" / "dataset" / "precious.txt"), "keep");
}

TEST(OutputSafety, SynthReplacesOnlyItsOwnFolderAndLeavesNoStaleScenes) {
  const ScratchDir dir;
  const fs::path out = dir.path() / "ds";
  Synth(out, 2);
  EXPECT_TRUE(fs::exists(out / "train" / "street02"));
  Synth(out, 1);  // an earlier avdet dataset: replaced whole
  EXPECT_TRUE(fs::exists(out / "train" / "street01"));
  EXPECT_FALSE(fs::exists(out / "train" / "street02")) << "a stale scene was kept";
  EXPECT_TRUE(Temporaries(dir.path()).empty());
  // A folder avdet did not write is refused and kept as it was.
  fs::create_directories(dir.path() / "mine");
  std::ofstream(dir.path() / "mine" / "notes.txt") << "mine";
  std::string output;
  EXPECT_EQ(RunAvdet("synth --out " + Quote((dir.path() / "mine").string()) + " --scenes 1 --dynamic 0 --minutes 0.1 --quiet", &output),
            1);
  EXPECT_THAT(output, HasSubstr("was not written by avdet"));
  EXPECT_EQ(ReadFile(dir.path() / "mine" / "notes.txt"), "mine");
}

TEST(OutputSafety, AFailedHeuristicLeavesTheEarlierOutputAsItWas) {
  const ScratchDir dir;
  const std::string ds = Synth(dir.path() / "ds", 2);
  const fs::path out = dir.path() / "h";
  std::string output;
  ASSERT_EQ(RunAvdet("heuristic --dataset " + Quote(ds + "/train") + " --out " + Quote(out.string()), &output), 0) << output;
  const std::string before = ReadFile(out / "heuristic.json");
  // The second recording breaks: the run fails after the first one is done.
  std::ofstream(ds + "/train/street02.wav", std::ios::trunc) << "not audio";
  EXPECT_EQ(RunAvdet("heuristic --dataset " + Quote(ds + "/train") + " --out " + Quote(out.string()), &output), 1);
  EXPECT_EQ(ReadFile(out / "heuristic.json"), before);
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

TEST(OutputSafety, SigtermLeavesNoTemporaryAndNoPartialDataset) {
  const ScratchDir dir;
  const fs::path out = dir.path() / "big";
  std::string output;
  // A dataset that takes a while; terminated after a second.
  const int status = testing::RunCommand(Quote(AVDET_BINARY) + " synth --out " + Quote(out.string()) +
                                             " --scenes 2 --minutes 2 --quiet & pid=$!; sleep 1; kill -TERM $pid; "
                                             "wait $pid",
                                         &output);
  EXPECT_EQ(status, 128 + 15) << output;
  EXPECT_FALSE(fs::exists(out)) << "a partial dataset was left";
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

TEST(OutputSafety, FileModesFollowTheUmaskOrTheReplacedFile) {
  const ScratchDir dir;
  const fs::path report = dir.path() / "r.txt";
  std::string output;
  const std::string score = " score --gt " + Quote(Sample("gt_coco.json")) + " --pred " + Quote(Sample("pred.json")) +
                            " --out " + Quote(report.string());
  ASSERT_EQ(testing::RunCommand("umask 077; " + Quote(AVDET_BINARY) + score, &output), 0) << output;
  EXPECT_EQ(fs::status(report).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  fs::permissions(report, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  ASSERT_EQ(testing::RunCommand("umask 022; " + Quote(AVDET_BINARY) + score, &output), 0) << output;
  EXPECT_EQ(fs::status(report).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);  // kept, not widened
}

TEST(OutputSafety, DevicesAreRefusedBeforeTheyAreRead) {
  std::string output;
  EXPECT_EQ(RunAvdet("score --gt " + Quote(Sample("gt_coco.json")) + " --pred /dev/zero", &output), 1);
  EXPECT_THAT(output, HasSubstr("/dev/zero: is a device"));
  EXPECT_EQ(RunAvdet("score --gt /dev/zero --pred " + Quote(Sample("pred.json")), &output), 1);
  EXPECT_THAT(output, HasSubstr("/dev/zero"));
  EXPECT_EQ(RunAvdet("score --gt " + Quote(Sample("gt_coco.json")) + " --pred /dev/urandom", &output), 1);
}

// Inputs and options that once made avdet allocate gigabytes fail with their
// message inside a 1.5 GB address space (a regression then fails here
// instead of swapping).
TEST(OutputSafety, SizesAreBoundedBeforeTheyAreAllocated) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves more address space than the limit";
#endif
  const std::string bad = testing::DataPath("bad");
  const ScratchDir out;
  const std::string o = Quote((out.path() / "o").string());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"score --gt " + Quote(Sample("gt_coco.json")) + " --pred /dev/zero", "is a device"},
      {"heuristic --audio " + Quote(Sample("audio.wav")) + " --frames " + Quote(bad + "/frames") +
           " --fps 100 --window 0.004 --labels /dev/zero --out " + o,
       "is a device"},
      {"tune framediff --dataset " + Quote(bad + "/frames") + " --param threshold=20:30:1e-300", "more than 200"},
      {"noise " + Quote(bad + "/audio_huge_rate.wav") + " " + o + ".wav --snr 20", "2147483647 Hz"},
      {"baseline framediff --frames " + Quote(bad + "/frames_huge_png") + " --quiet --out " + o + ".json",
       "64 megapixels"},
      {"baseline framediff --video " + Quote(bad + "/video_huge_frame_count.avi") + " --quiet --out " + o + ".json",
       "claims 2147483648 frames"},
      {"tables --manifest " + Quote(bad + "/tables_huge_image/manifest.json") + " --out " + o, "64 megapixels"},
      {"score --gt " + Quote(Sample("gt_coco.json")) + " --pred " + Quote(Sample("pred.json")) +
           " --iou 0.5:0.95:1e-300",
       "more than 1000"},
  };
  for (const auto& [args, message] : cases) {
    std::string output;
    EXPECT_EQ(testing::RunCommand("prlimit --as=1500000000 " + Quote(AVDET_BINARY) + " " + args, &output), 1) << args;
    EXPECT_THAT(output, HasSubstr(message)) << args;
  }
  // noise --per-window beyond the recording: the buffer is the file, not the window.
  std::string output;
  EXPECT_EQ(testing::RunCommand("prlimit --as=1500000000 " + Quote(AVDET_BINARY) + " noise " +
                                    Quote(Sample("audio.wav")) + " " + o + ".wav --snr 20 --per-window 3600",
                                &output),
            0)
      << output;
}

// A FIFO at --out is written through (a reader gets the report) and stays a
// FIFO; the reader gives up after 30 s, so a writer that never opens it
// fails the test instead of hanging it.
TEST(OutputSafety, AFifoIsWrittenThroughNotReplaced) {
  const ScratchDir dir;
  const fs::path fifo = dir.path() / "report.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  const std::string inputs = " --gt " + Quote(Sample("gt_coco.json")) + " --pred " + Quote(Sample("pred.json"));
  const auto before = TreeDigest(testing::DataPath("samples"));
  const int fd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // before the writer: its open never blocks
  ASSERT_GE(fd, 0) << std::strerror(errno);
  std::atomic<bool> writer_done{false};
  std::string received;
  std::thread reader([&] {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    char buffer[4096];
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd, POLLIN, 0};
      ::poll(&p, 1, 100);
      const ssize_t n = ::read(fd, buffer, sizeof(buffer));
      if (n > 0) received.append(buffer, static_cast<size_t>(n));
      if (n == 0 && writer_done) break;  // no writer left and nothing buffered
    }
  });
  std::string output;
  const int status = RunAvdet("score" + inputs + " --out " + Quote(fifo.string()), &output);
  writer_done = true;
  reader.join();
  ::close(fd);
  EXPECT_EQ(status, 0) << output;
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
  const fs::path file = dir.path() / "report.txt";
  ASSERT_EQ(RunAvdet("score" + inputs + " --out " + Quote(file.string()), &output), 0) << output;
  EXPECT_EQ(received, ReadFile(file));
  EXPECT_EQ(TreeDigest(testing::DataPath("samples")), before);
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

// A character device at --out (made here, never in /dev: the null device's
// numbers, so nothing is kept) is written through and stays a device.
TEST(OutputSafety, ADeviceIsWrittenThroughNotReplaced) {
  const ScratchDir dir;
  const fs::path device = dir.path() / "null";
  if (::mknod(device.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) {
    GTEST_SKIP() << "cannot create a device node here: " << std::strerror(errno);
  }
  std::string output;
  const std::string to = Quote(device.string());
  for (const std::string& line : {"score --gt " + Quote(Sample("gt_coco.json")) + " --pred " +
                                      Quote(Sample("pred.json")) + " --out " + to,
                                  "noise " + Quote(Sample("audio.wav")) + " " + to + " --snr 20"}) {
    EXPECT_EQ(RunAvdet(line, &output), 0) << line << "\n" << output;
    struct stat st {};
    ASSERT_EQ(::lstat(device.c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode)) << line << ": the device was replaced by a file";
  }
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

// A symbolic link at --out is followed: its file is written, the link kept
// (one that leads nowhere yet creates its file); a socket is refused.
TEST(OutputSafety, ALinkIsFollowedAndASocketRefused) {
  const ScratchDir dir;
  const std::string score = "score --gt " + Quote(Sample("gt_coco.json")) + " --pred " + Quote(Sample("pred.json"));
  std::string output;
  std::ofstream(dir.path() / "target.txt") << "old";
  fs::create_symlink("target.txt", dir.path() / "link.txt");
  fs::create_symlink(dir.path() / "new.txt", dir.path() / "dangling.txt");
  for (const char* link : {"link.txt", "dangling.txt"}) {
    ASSERT_EQ(RunAvdet(score + " --out " + Quote((dir.path() / link).string()), &output), 0) << output;
    EXPECT_TRUE(fs::is_symlink(dir.path() / link)) << link << " was replaced";
  }
  EXPECT_THAT(ReadFile(dir.path() / "target.txt"), HasSubstr("AP@"));
  EXPECT_THAT(ReadFile(dir.path() / "new.txt"), HasSubstr("AP@"));
  const fs::path socket_path = dir.path() / "s.sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, socket_path.c_str(), sizeof(address.sun_path) - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0) << std::strerror(errno);
  EXPECT_EQ(RunAvdet(score + " --out " + Quote(socket_path.string()), &output), 1);
  ExpectOneErrorLine(output, socket_path.string());
  ::close(fd);
  struct stat st {};
  ASSERT_EQ(::lstat(socket_path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

TEST(OutputSafety, AReplacedFileLosesItsSetuidAndSetgidBits) {
  const ScratchDir dir;
  const fs::path report = dir.path() / "r.txt";
  std::ofstream(report) << "old";
  ASSERT_EQ(::chmod(report.c_str(), 06755), 0);
  std::string output;
  ASSERT_EQ(RunAvdet("score --gt " + Quote(Sample("gt_coco.json")) + " --pred " + Quote(Sample("pred.json")) +
                         " --out " + Quote(report.string()),
                     &output),
            0)
      << output;
  struct stat st {};
  ASSERT_EQ(::stat(report.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0755u);
}

// Every file under a dataset a command reads is an input: its ground truth,
// dataset.json, an annotation, whatever the output's kind.
TEST(OutputSafety, EveryFileOfADatasetIsAnInput) {
  const ScratchDir dir;
  const std::string ds = Synth(dir.path() / "ds", 1);
  const auto before = TreeDigest(ds);
  std::string xml;
  for (const auto& e : fs::recursive_directory_iterator(ds)) {
    if (e.path().extension() == ".xml") {
      xml = e.path().string();
      break;
    }
  }
  ASSERT_FALSE(xml.empty());
  std::string output;
  for (const std::string& target : {ds + "/test/coco_gt.json", ds + "/dataset.json", xml}) {
    EXPECT_EQ(RunAvdet("baseline framediff --dataset " + Quote(ds) + " --quiet --out " + Quote(target), &output), 1)
        << target;
    ExpectOneErrorLine(output, target);
    EXPECT_THAT(output, HasSubstr("an input of this command"));
    EXPECT_EQ(RunAvdet("tune framediff --dataset " + Quote(ds) + " --param threshold=15:35:10 --preset-out " +
                           Quote(target),
                       &output),
              1)
        << target;
    ExpectOneErrorLine(output, target);
  }
  EXPECT_EQ(TreeDigest(ds), before);
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

// An output folder that would be replaced must not hold an input: refused
// before any work, the dataset (and a model) kept.
TEST(OutputSafety, AnOutputFolderHoldingAnInputIsRefused) {
  const ScratchDir dir;
  const std::string ds = Synth(dir.path() / "ds", 1);
  const auto before = TreeDigest(ds);
  std::string output;
  EXPECT_EQ(RunAvdet("heuristic --dataset " + Quote(ds + "/train") + " --out " + Quote(ds), &output), 1);
  ExpectOneErrorLine(output, ds);
  EXPECT_THAT(output, HasSubstr("holds " + ds + "/train, an input of this command"));
  EXPECT_EQ(TreeDigest(ds), before);
#if AVDET_WITH_MODELS
  // A --model inside the heatmap folder predict would replace (an earlier
  // avdet output): refused before the model is even read.
  const fs::path r = dir.path() / "r";
  fs::create_directories(r);
  std::ofstream(r / kOutputMarker) << "written by avdet predict teacher\n";
  std::ofstream(r / "t.pt") << "a model";
  const auto kept = TreeDigest(r);
  EXPECT_EQ(RunAvdet("predict teacher --model " + Quote((r / "t.pt").string()) + " --dataset " + Quote(ds + "/test") +
                         " --out " + Quote(r.string()),
                     &output),
            1);
  ExpectOneErrorLine(output, r.string());
  EXPECT_THAT(output, HasSubstr("an input of this command"));
  EXPECT_EQ(TreeDigest(r), kept);
#endif
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

// What a command prints must reach standard output: a full device fails
// the run, in every format.
TEST(OutputSafety, AFailedWriteToStandardOutputFails) {
  for (const char* format : {"table", "markdown", "csv", "json"}) {
    std::string output;
    // In a group, so that only its standard output goes to /dev/full.
    EXPECT_EQ(testing::RunCommand("{ " + Quote(AVDET_BINARY) + " score --gt " + Quote(Sample("gt_coco.json")) +
                                      " --pred " + Quote(Sample("pred.json")) + " --format " + format +
                                      " >/dev/full; }",
                                  &output),
              1)
        << format;
    ExpectOneErrorLine(output, "standard output");
    EXPECT_THAT(output, HasSubstr("standard output: write failed"));
  }
}

// spectrograms: an image time outside the recording is an error naming the
// recording and the image (as heuristic), before any folder is written.
TEST(OutputSafety, SpectrogramsRefuseImageTimesOutsideTheRecording) {
  const ScratchDir dir;
  const std::string ds = Synth(dir.path() / "ds", 1);
  const std::string wav = ds + "/train/street01.wav";
  std::string output;
  auto before = TreeDigest(ds);
  EXPECT_EQ(RunAvdet("spectrograms --dataset " + Quote(ds + "/train") + " --offset 1e6 --quiet", &output), 1);
  ExpectOneErrorLine(output, wav);
  EXPECT_THAT(output, HasSubstr("s lies outside the recording"));
  EXPECT_EQ(TreeDigest(ds), before);
  // A WAV with only its header (44 bytes: no frame at all).
  const std::string header = ReadFile(wav).substr(0, 44);
  std::ofstream(wav, std::ios::binary | std::ios::trunc) << header;
  before = TreeDigest(ds);
  EXPECT_EQ(RunAvdet("spectrograms --dataset " + Quote(ds + "/train") + " --quiet", &output), 1);
  ExpectOneErrorLine(output, wav);
  EXPECT_THAT(output, HasSubstr("is shorter than the"));
  EXPECT_EQ(TreeDigest(ds), before);
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

// A snippet folder's name gives its window back exactly: two windows never
// share a folder (1.04 s is not the 1.0 s that training reads).
TEST(OutputSafety, SnippetFoldersNameTheirWindowExactly) {
  const ScratchDir dir;
  const std::string ds = Synth(dir.path() / "ds", 1);
  std::string output;
  ASSERT_EQ(RunAvdet("spectrograms --dataset " + Quote(ds + "/train") + " --window 1.04 --channels 0 --no-wav --quiet",
                     &output),
            0)
      << output;
  EXPECT_THAT(output, HasSubstr("spec<k>-1.04"));
  const fs::path eval = fs::path(ds) / "train" / "street01" / "eval";
  EXPECT_TRUE(fs::is_directory(eval / "spec0-1.04"));
  EXPECT_FALSE(fs::exists(eval / "spec0-1.0"));
  ASSERT_EQ(RunAvdet("spectrograms --dataset " + Quote(ds + "/train") + " --window 0.001 --channels 0 --no-wav --quiet",
                     &output),
            0)
      << output;
  EXPECT_TRUE(fs::is_directory(eval / "spec0-0.001"));
  EXPECT_FALSE(fs::exists(eval / "spec0-0.0"));
}

// --yolo-names naming a FIFO nothing writes to fails at once, never waits
// for a writer (the shell's timeout would end a run that hangs: 124).
TEST(OutputSafety, AYoloNamesFifoNeverBlocks) {
  const ScratchDir dir;
  const fs::path fifo = dir.path() / "names.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  const std::string bad = testing::DataPath("bad");
  std::string output;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(testing::RunCommand("timeout 20 " + Quote(AVDET_BINARY) + " score --gt " +
                                    Quote(bad + "/yolo_names_gap/labels/test") + " --yolo-names " +
                                    Quote(fifo.string()) + " --pred " + Quote(Sample("pred.json")),
                                &output),
            1)
      << output;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(15));
  ExpectOneErrorLine(output, fifo.string());
  EXPECT_THAT(output, HasSubstr("is a FIFO that nothing was written to"));
}

// reproduce writes into its folder rather than replacing it whole: the
// folder of another command (an avdet synth dataset) is refused untouched.
TEST(OutputSafety, ReproduceNeverWritesIntoAnotherCommandsFolder) {
  const ScratchDir dir;
  const std::string ds = Synth(dir.path() / "ds", 1);
  const auto before = TreeDigest(ds);
  std::string output;
  EXPECT_EQ(RunAvdet("reproduce --no-models --out " + Quote(ds), &output), 1);
  ExpectOneErrorLine(output, ds);
  EXPECT_THAT(output, HasSubstr("holds the output of another command (written by avdet synth)"));
  EXPECT_EQ(TreeDigest(ds), before);
}

// Two outputs of one run that are one file (however spelled, through a
// link) are refused before anything is written.
TEST(OutputSafety, TwoOutputsOfOneRunAreNeverOneFile) {
  const ScratchDir dir;
  const std::string inputs = " --gt " + Quote(Sample("gt_coco.json")) + " --pred " + Quote(Sample("pred.json"));
  const std::string d = dir.path().string();
  fs::create_symlink("r.csv", dir.path() / "link.csv");
  for (const auto& [out, per_image] : std::vector<std::pair<std::string, std::string>>{
           {"r.csv", "./r.csv"}, {"r.csv", d + "/r.csv"}, {d + "/r.csv", "sub/../r.csv"}, {"r.csv", "link.csv"}}) {
    std::string output;
    EXPECT_EQ(testing::RunCommand("cd " + Quote(d) + " && " + Quote(AVDET_BINARY) + " score" + inputs + " --out " +
                                      Quote(out) + " --per-image " + Quote(per_image),
                                  &output),
              1)
        << out << " " << per_image;
    ExpectOneErrorLine(output, per_image);
    EXPECT_THAT(output, HasSubstr("is the same file as --out " + out));
    EXPECT_FALSE(fs::exists(dir.path() / "r.csv")) << per_image;
  }
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

// Runs `args` (the program first) with every signal at its default action
// and none blocked, as a terminal would; its pid.
pid_t SpawnWithDefaultSignals(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t all, none;
  sigfillset(&all);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], nullptr, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  return rc == 0 ? pid : -1;
}

// Every signal whose default action ends the process, sent while synth
// writes its temporary folder: the temporary removed, status 128 + signal.
TEST(OutputSafety, EverySignalThatEndsTheProcessLeavesNoTemporary) {
  const std::vector<std::pair<int, const char*>> signals = {
      {SIGHUP, "HUP"},       {SIGINT, "INT"},         {SIGQUIT, "QUIT"},    {SIGTERM, "TERM"},    {SIGPIPE, "PIPE"},
      {SIGUSR1, "USR1"},     {SIGUSR2, "USR2"},       {SIGALRM, "ALRM"},    {SIGVTALRM, "VTALRM"}, {SIGPROF, "PROF"},
      {SIGIO, "IO"},         {SIGXCPU, "XCPU"},       {SIGXFSZ, "XFSZ"},    {SIGSTKFLT, "STKFLT"}, {SIGPWR, "PWR"},
      {SIGRTMIN, "RTMIN"},   {SIGRTMIN + 1, "RTMIN+1"}, {SIGRTMAX, "RTMAX"}};
  for (const auto& [signal, name] : signals) {
    const ScratchDir dir;
    const fs::path out = dir.path() / "big";
    const pid_t pid = SpawnWithDefaultSignals(
        {AVDET_BINARY, "synth", "--out", out.string(), "--scenes", "2", "--minutes", "2", "--quiet"});
    ASSERT_GT(pid, 0) << name;
    // Once its temporary folder exists (the handler is in place by then).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (Temporaries(dir.path()).empty() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_FALSE(Temporaries(dir.path()).empty()) << name << ": no temporary folder appeared";
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ::kill(pid, signal);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid) << name;
    EXPECT_TRUE(WIFEXITED(status)) << name << " ended it without the cleanup (status " << status << ")";
    if (WIFEXITED(status)) EXPECT_EQ(WEXITSTATUS(status), 128 + signal) << name;
    EXPECT_FALSE(fs::exists(out)) << name << ": a partial dataset was left";
    EXPECT_TRUE(Temporaries(dir.path()).empty()) << name << ": a temporary was left";
  }
}

// `avdet synth ... | head -1`: the first write to the closed pipe stops the
// run (no dataset, no temporary, a failed status).
TEST(OutputSafety, AClosedPipeStopsTheRunAndLeavesNoTemporary) {
  const ScratchDir dir;
  const fs::path out = dir.path() / "S";
  const fs::path status = dir.path() / "status";
  std::string output;
  EXPECT_EQ(testing::RunCommand("{ " + Quote(AVDET_BINARY) + " synth --out " + Quote(out.string()) +
                                    " --scenes 3 --minutes 1 2>&1; echo $? > " + Quote(status.string()) +
                                    "; } | head -1",
                                &output),
            0)
      << output;
  EXPECT_THAT(output, HasSubstr("avdet synth"));
  EXPECT_EQ(ReadFile(status), std::to_string(128 + SIGPIPE) + "\n");
  EXPECT_FALSE(fs::exists(out)) << "the run went on after its output was closed";
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

// A 250-byte output name: a file and a folder are written (their
// temporaries' names fit the file system's limit).
TEST(OutputSafety, ALongOutputNameIsWritten) {
  const ScratchDir dir;
  std::string output;
  const fs::path report = dir.path() / std::string(250, 'r');
  ASSERT_EQ(RunAvdet("score --gt " + Quote(Sample("gt_coco.json")) + " --pred " + Quote(Sample("pred.json")) +
                         " --out " + Quote(report.string()),
                     &output),
            0)
      << output;
  EXPECT_THAT(ReadFile(report), HasSubstr("AP@"));
  const fs::path data = dir.path() / std::string(250, 'd');
  Synth(data, 1);
  EXPECT_TRUE(fs::exists(data / kOutputMarker));
  Synth(data, 1);  // replacing it
  EXPECT_TRUE(fs::exists(data / kOutputMarker));
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

// Plots whatever their path ("%n", which PLplot reads as a family number)
// or their split's name ("a/b" never makes a folder): written, no
// temporary left, two splits never one file.
TEST(OutputSafety, PlotsAreWrittenWhateverTheirPathOrSplitName) {
  const ScratchDir dir;
  fs::copy_file(Sample("gt_coco.json"), dir.path() / "gt.json");
  fs::copy_file(Sample("pred.json"), dir.path() / "pred.json");
  std::ofstream(dir.path() / "splits.json") << R"({"splits": {"a/b": ["*"], "a%2Fb": ["*"], "c%n": ["*"]}})";
  std::ofstream(dir.path() / "m.json") << R"({"table": "teacher", "ground_truth": "gt.json", "splits": "splits.json",
    "columns": {"splits": ["a/b", "a%2Fb", "c%n"], "metrics": ["AP@0.1"]},
    "rows": [{"name": "Mine", "group": "baseline", "predictions": "pred.json"}]})";
  const fs::path out = dir.path() / "x%n%s";
  std::string output;
  ASSERT_EQ(RunAvdet("tables --manifest " + Quote((dir.path() / "m.json").string()) + " --out " + Quote(out.string()) +
                         " --resamples 10",
                     &output),
            0)
      << output;
  EXPECT_THAT(output, ::testing::Not(HasSubstr("PLPLOT")));
  for (const char* stem : {"pr_a_b_iou0.1", "pr_a_2Fb_iou0.1", "pr_c_n_iou0.1"}) {
    for (const char* extension : {".png", ".svg", ".tex", ".csv"}) {
      EXPECT_TRUE(fs::is_regular_file(out / (std::string(stem) + extension))) << stem << extension;
    }
  }
  EXPECT_FALSE(fs::exists(out / "pr_a")) << "a split name made a folder";
  EXPECT_TRUE(Temporaries(dir.path()).empty());
}

#if AVDET_WITH_MODELS
// A teacher file with four bytes overwritten in the middle: refused with one
// line naming it (the archive's CRC), not all-NaN heatmaps at exit 0.
TEST(OutputSafety, ACorruptedModelIsRefused) {
  const ScratchDir dir;
  const fs::path data = dir.path() / "ds";
  std::string output;
  ASSERT_EQ(RunAvdet("synth --out " + Quote(data.string()) +
                         " --scenes 1 --dynamic 0 --minutes 0.1 --seed 3 --quiet --spectrograms --no-snippet-wav",
                     &output),
            0)
      << output;
  const fs::path model = dir.path() / "t.pt";
  ASSERT_EQ(RunAvdet("train teacher --dataset " + Quote(data.string()) + " --out " + Quote(model.string()) +
                         " --epochs 1 --image-width 32 --image-height 32 --spec-bins 32 --spec-frames 16 --quiet",
                     &output),
            0)
      << output;
  std::string bytes = ReadFile(model);
  ASSERT_GT(bytes.size(), 5004u);
  bytes.replace(5000, 4, "\xff\xff\xff\xff");
  std::ofstream(model, std::ios::binary | std::ios::trunc) << bytes;
  const auto before = TreeDigest(dir.path());
  const fs::path out = dir.path() / "h";
  EXPECT_EQ(RunAvdet("predict teacher --model " + Quote(model.string()) + " --dataset " + Quote(data.string()) +
                         " --out " + Quote(out.string()),
                     &output),
            1);
  ExpectOneErrorLine(output, model.string());
  EXPECT_THAT(output, HasSubstr("the file is corrupted"));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(TreeDigest(dir.path()), before);
}
#endif

}  // namespace
}  // namespace avdet
