#include "avdet/pipelines/reproduce_models.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "avdet/pipelines/models.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

// A value made once, by whichever job asks first (the others wait for it).
template <typename T>
class Shared {
 public:
  explicit Shared(std::function<T()> make) : make_(std::move(make)) {}
  const T& Get() {
    std::call_once(once_, [&] { value_ = make_(); });
    return value_;
  }

 private:
  std::once_flag once_;
  std::function<T()> make_;
  T value_;
};

// Jobs run by a fixed number of workers; a job may queue more. The first
// failure stops what has not started and is rethrown by Run.
class JobQueue {
 public:
  void Push(std::function<void()> job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.push_back(std::move(job));
    }
    wake_.notify_all();
  }

  bool failed() const { return failed_.load(); }

  void Run(int workers) {
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) threads.emplace_back([this] { Work(); });
    for (std::thread& t : threads) t.join();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void Work() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return failed_ || !jobs_.empty() || running_ == 0; });
        if (failed_ || jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
        ++running_;
      }
      try {
        job();
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!error_) error_ = std::current_exception();
        failed_ = true;
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --running_;
      }
      wake_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  int running_ = 0;
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
};

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

std::string Loss(double loss) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", loss);
  return buf;
}

// The model behind each row of the tables (kAvDetRows, kStudentRows).
const std::pair<const char*, const char*> kTeacherIds[] = {{"AV-Det 6-channel Oracle", "teacher-6ch-oracle"},
                                                           {"AV-Det 1-channel", "teacher-1ch"},
                                                           {"AV-Det 2-channel", "teacher-2ch"},
                                                           {"AV-Det 4-channel", "teacher-4ch"},
                                                           {"AV-Det 6-channel", "teacher-6ch"}};
const std::pair<const char*, const char*> kStudentIds[] = {{"Student 1-channel", "student-1ch"},
                                                           {"Student 2-channel", "student-2ch"},
                                                           {"Student 4-channel", "student-4ch"},
                                                           {"Student 6-channel", "student-6ch"},
                                                           {"Student 6-channel (constant input)", "student-6ch-constant"},
                                                           {"Student 6-channel (other recording's audio)", "student-6ch-other"},
                                                           {"Student 2-channel (GCC-PHAT)", "student-2ch-gcc"},
                                                           {"Student 4-channel (GCC-PHAT)", "student-4ch-gcc"},
                                                           {"Student 6-channel (GCC-PHAT)", "student-6ch-gcc"},
                                                           {"Student 6-channel (GCC-PHAT, other recording's audio)", "student-6ch-gcc-other"},
                                                           {"Student RGB Image", "student-rgb"}};

// The models of seeds[i] end in "-seed<S>", those of the first seed in nothing.
std::string SeedSuffix(const std::vector<uint64_t>& seeds, size_t i) {
  return i == 0 ? std::string() : "-seed" + std::to_string(seeds[i]);
}

std::string ChannelsId(int count) { return std::to_string(count) + "ch"; }

// The Fig. 4 teacher trained at `snr` dB.
std::string SnrTeacherId(double snr) {
  char id[64];
  std::snprintf(id, sizeof id, "teacher-6ch-snr%g", snr);
  return id;
}

}  // namespace

ModelStageResult RunReproduceModels(const ModelStageRequest& request,
                                    const std::function<void(const std::string&)>& progress) {
  if (request.dataset.empty() || request.out.empty()) throw std::invalid_argument("a dataset and a folder are required");
  if (request.threads < 1 || request.threads > 64) throw std::invalid_argument("threads: expected 1 to 64");
  if (request.seeds.empty()) throw std::invalid_argument("at least one seed is required");
  if (std::string error; !request.epochs.IsValid(&error)) throw std::invalid_argument(error);
  if (!(request.min_teacher_score >= 0 && request.min_teacher_score <= 1)) {
    throw std::invalid_argument("min teacher score: expected a number in [0, 1]");
  }
  const fs::path out(request.out);
  std::mutex report_mutex;
  ModelStageResult result;
  const auto say = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(report_mutex);
    if (progress) progress(line);
  };
  const auto record = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(report_mutex);
    result.models.push_back(line);
    if (progress) progress(line);
  };
  JobQueue queue;
  // A job's epochs stop at the first failure elsewhere.
  const auto epochs_check = [&](const models::EpochProgress&) {
    if (queue.failed()) throw std::runtime_error("stopped: another model failed");
    if (request.stop && request.stop->load()) throw std::runtime_error("stopped: the main job failed");
  };

  models::InputOptions all;  // six microphones, spectrograms from the recordings
  all.spectra_from_audio = true;
  const auto pairs_options = [&](const models::InputOptions& input, bool oracle) {
    models::PairSetOptions o;
    o.dataset = request.dataset;
    o.input = input;
    o.oracle = oracle;
    return o;
  };
  Shared<models::PairSet> heuristic([&] { return models::LoadTrainingPairs(pairs_options(all, false)); });
  // The Oracle's pairs are every training frame: the students' frames too.
  Shared<models::PairSet> frames([&] { return models::LoadTrainingPairs(pairs_options(all, true)); });
  Shared<models::PairSet> test([&] { return models::LoadTestInputs(request.dataset, all); });
  // The GCC-PHAT students' frames and test inputs: the spectrograms and
  // the maps of every pair of the six microphones (fewer: SelectChannels).
  models::InputOptions all_gcc = all;
  all_gcc.audio_features = models::AudioFeatures::kGccPhat;
  Shared<models::PairSet> gcc_frames([&] {
    models::PairSetOptions o = pairs_options(all_gcc, true);
    o.with_images = false;  // the audio students read no image (its size alone)
    return models::LoadTrainingPairs(o);
  });
  Shared<models::PairSet> gcc_test([&] { return models::LoadTestInputs(request.dataset, all_gcc); });

  models::TrainOptions teacher_train;  // the defaults, one thread
  teacher_train.threads = 1;

  // One teacher: trained, saved, its heatmaps of the test images written
  // (and with `boxes`, their boxes); returns it for the students' targets.
  const auto train_teacher = [&](const std::string& id, uint64_t seed, const models::PairSet& pairs,
                                 const models::PairSet& inputs, bool oracle, int epochs, bool boxes) {
    const auto start = std::chrono::steady_clock::now();
    say(id + ": training on " + std::to_string(pairs.size()) + " pairs, " + std::to_string(epochs) + " epochs");
    models::TrainOptions t = teacher_train;
    t.seed = seed;
    t.epochs = epochs;
    TrainTeacherOptions meta;
    meta.pairs = pairs_options(pairs.input, oracle);
    meta.train = t;
    meta.out = (out / (id + ".pt")).string();
    models::Teacher teacher(pairs.input, meta.embedding, t.seed);
    const double loss = teacher.Train(pairs, t, epochs_check);
    teacher.Save(meta.out, TeacherMetadata(meta, pairs, teacher, loss));
    const std::vector<cv::Mat> maps = teacher.Heatmaps(inputs, 1);
    WriteHeatmapFiles((out / "heatmaps" / id).string(), inputs, maps);
    if (boxes) WriteResultsFile((out / (id + ".boxes.json")).string(), inputs, HeatmapBoxesOf(maps, inputs, {}));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    record(id + ".pt: " + std::to_string(pairs.size()) + " pairs (" + std::to_string(pairs.positives()) +
           " Positive), " + std::to_string(epochs) + " epochs, final loss " + Loss(loss) +
           (teacher.restarts() > 0 ? " (" + std::to_string(teacher.restarts()) +
                                         (teacher.restarts() > 1 ? " restarts" : " restart") + " off the audio-only plateau, " +
                                         Loss(teacher.audio_only_loss()) + ")"
                                   : std::string()) +
           ", " + Seconds(s));
    return teacher;
  };

  // Each seed's students train on that seed's 6-channel teacher's boxes of
  // every training frame: written once, before any of its students is queued.
  struct SeedTargets {
    std::vector<std::vector<Box>> boxes;
    TrainStudentResult counts;  // their frames and boxes
  };
  std::deque<SeedTargets> seed_targets;  // one per seed, stable addresses
  // One student on the teacher's boxes of every training frame.
  const auto train_student = [&](const std::string& id, uint64_t seed, const SeedTargets& targets,
                                 const std::string& targets_file, const models::PairSet& set,
                                 const models::PairSet& inputs, models::StudentInput kind, int epochs) {
    const auto start = std::chrono::steady_clock::now();
    say(id + ": training on " + std::to_string(set.size()) + " frames, " + std::to_string(epochs) + " epochs");
    TrainStudentOptions meta;
    meta.dataset = request.dataset;
    meta.input = set.input;
    meta.student.input = kind;
    meta.train.epochs = epochs;
    meta.train.seed = seed;
    meta.train.threads = 1;
    meta.teacher_boxes = (out / targets_file).string();
    meta.min_teacher_score = request.min_teacher_score;
    meta.out = (out / (id + ".pt")).string();
    models::Student student(set.input, meta.student, meta.train.seed);
    TrainStudentResult r = targets.counts;
    r.loss = student.Train(set, targets.boxes, meta.train, epochs_check);
    student.Save(meta.out, StudentMetadata(meta, set, r));
    WriteResultsFile((out / (id + ".results.json")).string(), inputs, student.Predict(inputs, {}, 1));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    record(id + ".pt: " + std::to_string(set.size()) + " frames (" + std::to_string(r.frames_with_boxes) +
           " with the teacher's " + std::to_string(r.boxes) + " boxes), " + std::to_string(epochs) +
           " epochs, final loss " + Loss(r.loss) + ", " + Seconds(s));
  };

  const std::vector<int> counts = request.quick ? std::vector<int>{6} : std::vector<int>{6, 1, 2, 4};
  // Every model of one seed; ids end in `suffix` ("" for the first seed).
  const auto queue_seed = [&](uint64_t seed, const std::string& suffix) {
    SeedTargets* targets = &seed_targets.emplace_back();  // captured by value: queue_seed returns first
    const std::string targets_file = "teacher-6ch" + suffix + ".train_boxes.json";
    // The students after the teachers, the longest first (measured: queued
    // ahead of the waiting teachers, the job took 8 min 21 s instead of 7 min
    // 33 s here).
    const auto queue_students = [&, targets, seed, suffix, targets_file] {
      std::vector<std::function<void()>> jobs;
      if (!request.quick) {
        jobs.push_back([&, targets, seed, suffix, targets_file] {
          train_student("student-rgb" + suffix, seed, *targets, targets_file, frames.Get(), test.Get(),
                        models::StudentInput::kImage, request.epochs.image_student);
        });
      }
      // The GCC-PHAT students, trained as the spectrogram students are.
      for (const int k : counts) {
        if (k < 2) continue;  // a map needs a pair
        jobs.push_back([&, targets, k, seed, suffix, targets_file] {
          const std::vector<int> channels = models::ChannelsForCount(k);
          train_student("student-" + ChannelsId(k) + "-gcc" + suffix, seed, *targets, targets_file,
                        models::SelectChannels(gcc_frames.Get(), channels),
                        models::SelectChannels(gcc_test.Get(), channels), models::StudentInput::kAudio,
                        request.quick ? request.epochs.quick_student : request.epochs.student);
        });
      }
      if (!request.quick) {
        // The controls: the 6-channel students on inputs that say nothing of
        // where the vehicle is (models/pairs.h).
        const int epochs = request.epochs.student;
        jobs.push_back([&, targets, seed, suffix, targets_file, epochs] {
          train_student("student-6ch-gcc-other" + suffix, seed, *targets, targets_file,
                        models::OtherRecordingsAudio(gcc_frames.Get()), models::OtherRecordingsAudio(gcc_test.Get()),
                        models::StudentInput::kAudio, epochs);
        });
        jobs.push_back([&, targets, seed, suffix, targets_file, epochs] {
          train_student("student-6ch-other" + suffix, seed, *targets, targets_file,
                        models::OtherRecordingsAudio(frames.Get()), models::OtherRecordingsAudio(test.Get()),
                        models::StudentInput::kAudio, epochs);
        });
        jobs.push_back([&, targets, seed, suffix, targets_file, epochs] {
          train_student("student-6ch-constant" + suffix, seed, *targets, targets_file, models::ConstantAudio(frames.Get()),
                        models::ConstantAudio(test.Get()), models::StudentInput::kAudio, epochs);
        });
      }
      for (const int k : counts) {
        jobs.push_back([&, targets, k, seed, suffix, targets_file] {
          const std::vector<int> channels = models::ChannelsForCount(k);
          train_student("student-" + ChannelsId(k) + suffix, seed, *targets, targets_file,
                        models::SelectChannels(frames.Get(), channels), models::SelectChannels(test.Get(), channels),
                        models::StudentInput::kAudio, request.quick ? request.epochs.quick_student : request.epochs.student);
        });
      }
      for (auto& job : jobs) queue.Push(std::move(job));
    };
    // The 6-channel teacher first: the students wait for its boxes.
    queue.Push([&, targets, seed, suffix, targets_file, queue_students] {
      const models::Teacher teacher =
          train_teacher("teacher-6ch" + suffix, seed, heuristic.Get(), test.Get(), false, request.epochs.teacher, true);
      const models::PairSet& f = frames.Get();
      const std::vector<cv::Mat> maps = teacher.Heatmaps(f, 1);
      const std::vector<std::vector<Detection>> boxes = HeatmapBoxesOf(maps, f, {});
      WriteResultsFile((out / targets_file).string(), f, boxes);
      targets->boxes.assign(boxes.size(), {});
      // The students' targets: the confident boxes (TrainStudentOptions::min_teacher_score).
      for (size_t i = 0; i < boxes.size(); ++i) {
        for (const Detection& d : boxes[i]) {
          if (d.score >= request.min_teacher_score) targets->boxes[i].push_back(d.box);
        }
        targets->counts.boxes += targets->boxes[i].size();
        targets->counts.frames_with_boxes += targets->boxes[i].empty() ? 0 : 1;
      }
      targets->counts.frames = f.size();
      queue_students();
    });
    if (suffix.empty()) {
      // The training frames and the test images load beside the first teacher.
      queue.Push([&] {
        (void)frames.Get();
        (void)test.Get();
      });
      queue.Push([&] {
        (void)gcc_frames.Get();
        (void)gcc_test.Get();
      });
    }
    if (!request.quick) {
      queue.Push([&, seed, suffix] {
        train_teacher("teacher-6ch-oracle" + suffix, seed, frames.Get(), test.Get(), true, request.epochs.oracle, false);
      });
      for (const int k : {1, 2, 4}) {
        queue.Push([&, k, seed, suffix] {
          const std::vector<int> channels = models::ChannelsForCount(k);
          train_teacher("teacher-" + ChannelsId(k) + suffix, seed, models::SelectChannels(heuristic.Get(), channels),
                        models::SelectChannels(test.Get(), channels), false, request.epochs.teacher, false);
        });
      }
    }
  };
  for (size_t i = 0; i < request.seeds.size(); ++i) queue_seed(request.seeds[i], SeedSuffix(request.seeds, i));
  // The Fig. 4 teachers, of the first seed only.
  if (!request.quick) {
    for (const double snr : request.snr_db) {
      queue.Push([&, snr] {
        models::InputOptions noisy = all;
        noisy.snr_db = snr;
        noisy.noise_seed = request.seeds[0];
        train_teacher(SnrTeacherId(snr), request.seeds[0], models::LoadTrainingPairs(pairs_options(noisy, false)),
                      models::LoadTestInputs(request.dataset, noisy), false, request.epochs.teacher, true);
      });
    }
  }
  queue.Run(request.threads);

  // The rows, in the tables' order.
  for (size_t i = 0; i < request.seeds.size(); ++i) {
    const std::string suffix = SeedSuffix(request.seeds, i);
    ModelStageResult::SeedFiles files;
    files.seed = request.seeds[i];
    for (const auto& [row, id] : kTeacherIds) {
      const std::string name = id + suffix;
      if (fs::exists(out / "heatmaps" / name)) files.teachers.emplace_back(row, "heatmaps/" + name);
    }
    for (const auto& [row, id] : kStudentIds) {
      const std::string file = id + suffix + ".results.json";
      if (fs::exists(out / file)) files.students.emplace_back(row, file);
    }
    if (i == 0) {
      result.teachers = files.teachers;
      result.students = files.students;
    } else {
      result.other_seeds.push_back(std::move(files));
    }
  }
  if (!request.quick) {
    for (const double snr : request.snr_db) result.snr.emplace_back(snr, SnrTeacherId(snr) + ".boxes.json");
  }
  result.snr.emplace_back(std::nullopt, "teacher-6ch.boxes.json");
  return result;
}

}  // namespace avdet
