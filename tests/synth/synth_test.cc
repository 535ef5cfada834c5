// The synthetic dataset held to its physics and to its layout.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "avdet/io/audio_file.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/voc_reader.h"
#include "avdet/metrics/evaluation.h"
#include "avdet/metrics/iou.h"
#include "avdet/synth/audio_synth.h"
#include "avdet/synth/camera.h"
#include "avdet/synth/dataset_writer.h"
#include "avdet/synth/render.h"
#include "avdet/synth/scene.h"
#include "test_util.h"

namespace avdet::synth {
namespace {

namespace fs = std::filesystem;

// A static scene with one vehicle in the near lane whose centre crosses
// x = 0 at `crossing` seconds; nothing else makes a sound.
Scene OneVehicleScene(double crossing, double duration = 20) {
  SceneOptions options;
  options.name = "test";
  options.duration_s = duration;
  options.seed = 7;
  Scene scene = GenerateScene(options);
  scene.vehicles.clear();
  scene.offscreen.clear();
  Vehicle v;
  v.lane = 0;
  v.lane_z = scene.near_lane_z;
  v.speed = 6.0;
  v.start_x = -scene.x_limit;
  v.start_time = crossing - scene.x_limit / v.speed;
  v.noise_seed = 99;
  scene.vehicles.push_back(v);
  return scene;
}

std::vector<float> RenderAudio(const Scene& scene, double t0, double seconds, AudioOptions options) {
  AudioSynthesizer synth(scene, options);
  const int64_t first = static_cast<int64_t>(t0 * scene.options.sample_rate);
  const int64_t n = static_cast<int64_t>(seconds * scene.options.sample_rate);
  std::vector<float> out(static_cast<size_t>(n) * Scene::kMicrophones);
  synth.Render(first, n, out.data());
  return out;
}

TEST(SynthAudio, TimeDifferenceOfArrivalMatchesGeometry) {
  const Scene scene = OneVehicleScene(10.0);
  AudioOptions options;
  options.ambient = false;
  options.offscreen = false;
  const double fs = scene.options.sample_rate;
  double largest = 0;  // the test must see real delays, not only zeros
  // Windows with the vehicle left of, right of and in front of the array.
  for (double t : {7.5, 9.0, 10.0, 11.5, 12.5}) {
    const std::vector<float> a = RenderAudio(scene, t - 0.15, 0.3, options);
    const size_t n = a.size() / Scene::kMicrophones;
    for (const auto& [m1, m2] : {std::pair{0, 3}, {1, 4}, {2, 5}, {0, 6}}) {
      // The geometry at the window's centre: TDOA = (r2 - r1) / c in samples.
      const cv::Vec3d source = scene.vehicles[0].Center(t, scene.camera_height) -
                               cv::Vec3d(0, 0.5 - scene.vehicles[0].height / 2, 0);
      const double r1 = cv::norm(source - scene.MicrophoneAt(m1, t));
      const double r2 = cv::norm(source - scene.MicrophoneAt(m2, t));
      const double expected = (r2 - r1) / kSpeedOfSound * fs;
      // Cross-correlation over lags of +-20 samples.
      int best_lag = 0;
      double best = -1e300;
      for (int lag = -20; lag <= 20; ++lag) {
        double sum = 0;
        for (size_t i = 40; i + 40 < n; ++i) {
          sum += static_cast<double>(a[i * 7 + static_cast<size_t>(m1)]) *
                 a[(i + static_cast<size_t>(lag + 40) - 40) * 7 + static_cast<size_t>(m2)];
        }
        if (sum > best) {
          best = sum;
          best_lag = lag;
        }
      }
      largest = std::max(largest, std::fabs(expected));
      EXPECT_LE(std::fabs(best_lag - expected), 1.0)
          << "t=" << t << " mics " << m1 << "," << m2 << " expected " << expected;
    }
  }
  EXPECT_GT(largest, 3.0);
}

TEST(SynthAudio, LoudnessPeaksWhenTheVehicleIsClosest) {
  const double crossing = 10.0;
  const Scene scene = OneVehicleScene(crossing);
  AudioOptions options;
  options.offscreen = false;
  const double fs = scene.options.sample_rate;
  const std::vector<float> a = RenderAudio(scene, 4.0, 12.0, options);
  const size_t window = static_cast<size_t>(0.1 * fs);
  double best_rms = 0, best_t = 0;
  for (size_t w = 0; (w + 1) * window <= a.size() / 7; ++w) {
    double sum = 0;
    for (size_t i = w * window; i < (w + 1) * window; ++i) sum += a[i * 7 + 6] * a[i * 7 + 6];
    const double rms = std::sqrt(sum / static_cast<double>(window));
    if (rms > best_rms) {
      best_rms = rms;
      best_t = 4.0 + (static_cast<double>(w) + 0.5) * 0.1;
    }
  }
  // Closest approach at the crossing, heard r / c later (25 m: 0.07 s).
  const double delay = scene.near_lane_z / kSpeedOfSound;
  EXPECT_NEAR(best_t, crossing + delay, 0.35);
}

TEST(SynthAudio, DopplerShiftsTheEnginePitch) {
  // The observed engine period is the emitted one divided by d(te)/dt, the
  // rate of emission time at the microphone: shorter while the vehicle
  // approaches, longer once it recedes.
  const Scene scene = OneVehicleScene(10.0);
  const Vehicle& v = scene.vehicles[0];
  const double fs = scene.options.sample_rate;
  auto emission = [&](double t) {
    const cv::Vec3d mic = scene.MicrophoneAt(6, t);
    double te = t;
    for (int i = 0; i < 5; ++i) {
      cv::Vec3d c = v.Center(te, scene.camera_height);
      c[1] = scene.camera_height - 0.5;
      te = t - cv::norm(c - mic) / kSpeedOfSound;
    }
    return te;
  };
  AudioOptions options;
  options.ambient = false;
  options.offscreen = false;
  options.tyre_noise = false;  // a clean periodic signal
  const double period0 = fs / v.engine_hz;  // emitted period in samples
  std::vector<double> measured;
  for (double t : {4.0, 6.0, 8.0, 12.0, 14.0, 16.0}) {
    const std::vector<float> a = RenderAudio(scene, t, 0.6, options);
    const size_t n = a.size() / 7;
    // The autocorrelation's peak near the emitted period, refined by a parabola.
    const int lo = static_cast<int>(0.9 * period0), hi = static_cast<int>(1.1 * period0);
    std::vector<double> r(static_cast<size_t>(hi + 2), 0.0);
    for (int lag = lo - 1; lag <= hi + 1; ++lag) {
      for (size_t i = 0; i + static_cast<size_t>(lag) < n; ++i) {
        r[static_cast<size_t>(lag)] += static_cast<double>(a[i * 7 + 6]) * a[(i + static_cast<size_t>(lag)) * 7 + 6];
      }
      r[static_cast<size_t>(lag)] /= static_cast<double>(n - static_cast<size_t>(lag));  // unbiased
    }
    int best = lo;
    for (int lag = lo; lag <= hi; ++lag) {
      if (r[static_cast<size_t>(lag)] > r[static_cast<size_t>(best)]) best = lag;
    }
    const double y0 = r[static_cast<size_t>(best - 1)], y1 = r[static_cast<size_t>(best)],
                 y2 = r[static_cast<size_t>(best + 1)];
    const double peak = best + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2);
    const double rate = (emission(t + 0.35) - emission(t + 0.25)) / 0.1;
    EXPECT_NEAR(peak, period0 / rate, 0.001 * period0) << "t=" << t;
    measured.push_back(peak);
  }
  EXPECT_LT(measured.front(), period0);  // approaching: higher pitch
  EXPECT_GT(measured.back(), period0);   // receding: lower pitch
}

TEST(SynthImages, BoxCentreMovesAsTheTrackSays) {
  const Scene scene = OneVehicleScene(10.0);
  const Vehicle& v = scene.vehicles[0];
  const CameraIntrinsics& k = scene.camera;
  int checked = 0;
  for (int n = 0; n < scene.NumFrames(); ++n) {
    const auto objects = MovingVehiclesInFrame(scene, n);
    if (objects.empty() || objects[0].truncated) continue;
    const double t = scene.FrameTime(n);
    // Pinhole: the near face at depth z = lane - width / 2.
    const double z = v.lane_z - v.width / 2;
    const double x = v.start_x + v.speed * (t - v.start_time);
    const double u = k.cx + k.focal * x / z;
    EXPECT_NEAR(objects[0].box.CenterX(), u, 1e-6) << "frame " << n;
    const double bottom = k.cy + k.focal * scene.camera_height / z;
    EXPECT_NEAR(objects[0].box.Bottom(), bottom, 1e-6);
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

TEST(SynthImages, VehiclePixelsMoveBetweenFramesAndHandheldBackgroundShakes) {
  SceneOptions options;
  options.duration_s = 10;
  options.dynamic = true;
  options.seed = 3;
  const Scene handheld = GenerateScene(options);
  options.dynamic = false;
  const Scene fixed = GenerateScene(options);
  auto background_change = [](const Scene& s) {
    const FrameRenderer r(s);
    cv::Mat a, b, d;
    cv::cvtColor(r.Render(10), a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(r.Render(11), b, cv::COLOR_BGR2GRAY);
    cv::absdiff(a, b, d);
    return cv::mean(d(cv::Rect(0, 0, 1200, 120)))[0];  // the sky and buildings
  };
  // A fixed rig changes only by sensor noise; a handheld one moves the view.
  EXPECT_LT(background_change(fixed), 3.0);
  EXPECT_GT(background_change(handheld), 2 * background_change(fixed));
  // Rotation stays within 10 degrees, translation within 15 cm.
  for (int n = 0; n < handheld.NumFrames(); ++n) {
    const Pose p = handheld.PoseAt(handheld.FrameTime(n));
    const double angle = std::acos(std::clamp((cv::trace(p.rotation) - 1) / 2, -1.0, 1.0));
    EXPECT_LE(angle, 10.0 * 3.14159265358979 / 180.0);
    for (int i = 0; i < 3; ++i) EXPECT_LE(std::fabs(p.position[i]), 0.075);
  }
}

// --shake scales the handheld motion: the frame-to-frame image motion grows
// with it (mean over the first 20 pairs of the sky's change, and the
// largest rotation), a still rig (0) shakes as little as a fixed one, and
// the traffic stays the same.
TEST(SynthImages, ShakeScalesTheHandheldMotion) {
  SceneOptions options;
  options.duration_s = 6;
  options.dynamic = true;
  options.seed = 3;
  auto largest_angle = [](const Scene& s) {
    double largest = 0;
    for (int n = 0; n < s.NumFrames(); ++n) {
      const Pose p = s.PoseAt(s.FrameTime(n));
      largest = std::max(largest, std::acos(std::clamp((cv::trace(p.rotation) - 1) / 2, -1.0, 1.0)));
    }
    return largest;
  };
  const Scene mild = GenerateScene(options);
  options.shake = 3;
  const Scene strong = GenerateScene(options);
  options.shake = 0;
  const Scene still = GenerateScene(options);
  EXPECT_NEAR(largest_angle(strong), 3 * largest_angle(mild), 0.1 * largest_angle(mild));
  EXPECT_EQ(largest_angle(still), 0);
  ASSERT_EQ(strong.vehicles.size(), mild.vehicles.size());
  for (size_t i = 0; i < mild.vehicles.size(); ++i) EXPECT_EQ(strong.vehicles[i].start_time, mild.vehicles[i].start_time);
  auto sky_change = [](const Scene& s) {
    const FrameRenderer r(s);
    double sum = 0;
    cv::Mat previous;
    cv::cvtColor(r.Render(0), previous, cv::COLOR_BGR2GRAY);
    for (int n = 1; n <= 20; ++n) {
      cv::Mat current, d;
      cv::cvtColor(r.Render(n), current, cv::COLOR_BGR2GRAY);
      cv::absdiff(previous, current, d);
      sum += cv::mean(d(cv::Rect(0, 0, 1200, 120)))[0];
      previous = current;
    }
    return sum / 20;
  };
  EXPECT_GT(sky_change(strong), 1.5 * sky_change(mild));
  EXPECT_LT(sky_change(still), 3.0);
  options.shake = 10.5;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

DatasetOptions Tiny(const std::string& dir) {
  DatasetOptions o;
  o.out_dir = dir;
  o.scenes = 2;
  o.dynamic_scenes = 1;
  o.minutes = 0.25;
  o.seed = 11;
  o.test_fraction = 0.3;
  return o;
}

TEST(SynthDataset, LayoutReadsBackAndAgreesWithItself) {
  testing::ScratchDir dir;
  const std::string out = (dir.path() / "ds").string();
  const auto scenes = WriteSyntheticDataset(Tiny(out));
  ASSERT_EQ(scenes.size(), 2u);
  EXPECT_EQ(scenes[1].name, "street02_handheld");
  for (const auto& s : scenes) {
    const fs::path train = fs::path(out) / "train";
    // Audio: 7 channels at 44.1 kHz, 15 s.
    AudioReader audio((train / (s.name + ".wav")).string());
    EXPECT_EQ(audio.channels(), 7);
    EXPECT_EQ(audio.sample_rate(), 44100);
    EXPECT_EQ(audio.frames(), 15 * 44100);
    // Every frame, 5 Hz.
    size_t frames = 0;
    for (const auto& e : fs::directory_iterator(train / s.name / "eval" / "cam0_rectified")) {
      frames += e.path().extension() == ".jpg";
    }
    EXPECT_EQ(frames, 75u);
    // labels.txt: ordered, inclusive, 0-based runs.
    std::istringstream labels(ReadAll(train / s.name / "eval" / "labels.txt"));
    int a, b, last = -2, covered = 0;
    while (labels >> a >> b) {
      EXPECT_LE(a, b);
      EXPECT_GT(a, last + 1);  // runs neither touch nor overlap
      last = b;
      covered += b - a + 1;
    }
    EXPECT_EQ(covered, s.frames_with_vehicle);
    const auto scene_json = nlohmann::json::parse(ReadAll(train / s.name / "scene.json"));
    EXPECT_EQ(scene_json["dynamic"].get<bool>(), s.dynamic);
    EXPECT_EQ(scene_json["microphones"]["rest_positions_m"].size(), 7u);
  }
  // The VOC test split and the COCO file hold the same boxes: scoring one
  // against the other gives AP 1 and CD 0.
  const GroundTruthSet voc = ReadVocDirectory(out + "/test");
  const GroundTruthSet coco = ReadCocoGroundTruth(out + "/test/coco_gt.json");
  ASSERT_EQ(voc.NumImages(), coco.NumImages());
  ASSERT_EQ(voc.NumBoxes(), coco.NumBoxes());
  ASSERT_GT(voc.NumBoxes(), 0u);
  std::vector<Detection> boxes;
  std::vector<uint32_t> image_of;
  for (size_t i = 0; i < coco.NumImages(); ++i) {
    const auto at = voc.FindByKey(coco.images()[i].key);
    ASSERT_TRUE(at) << coco.images()[i].key;
    for (const Detection& d : coco.BoxesOf(i)) {
      boxes.push_back(Detection{d.box, 0.9});
      image_of.push_back(static_cast<uint32_t>(*at));
    }
  }
  PredictionSet preds;
  preds.Assign(voc.NumImages(), boxes, image_of);
  const auto result = Evaluate(preds, voc, {FullSplit()}, EvaluationOptions{});
  EXPECT_NEAR(*result.splits[0].ap[0].ap, 1.0, 1e-12);
  EXPECT_NEAR(*result.splits[0].center_distance.cd, 0.0, 1e-12);
}

TEST(SynthDataset, SameSeedSameBytes) {
  testing::ScratchDir dir;
  DatasetOptions a = Tiny((dir.path() / "a").string());
  DatasetOptions b = Tiny((dir.path() / "b").string());
  a.minutes = b.minutes = 0.1;
  b.threads = 1;  // thread count must not change the output
  WriteSyntheticDataset(a);
  WriteSyntheticDataset(b);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a.out_dir)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a.out_dir);
    ASSERT_TRUE(fs::exists(fs::path(b.out_dir) / rel)) << rel;
    EXPECT_TRUE(ReadAll(e.path()) == ReadAll(fs::path(b.out_dir) / rel)) << rel << " differs";
    ++files;
  }
  EXPECT_GT(files, 20u);
  // A different seed gives a different dataset.
  DatasetOptions c = Tiny((dir.path() / "c").string());
  c.minutes = 0.1;
  c.seed = 12;
  WriteSyntheticDataset(c);
  EXPECT_NE(ReadAll(fs::path(a.out_dir) / "train/street01.wav"),
            ReadAll(fs::path(c.out_dir) / "train/street01.wav"));
}

TEST(SynthDataset, RejectsBadOptions) {
  DatasetOptions o;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));  // no output directory
  o.out_dir = "/tmp/x";
  o.dynamic_scenes = o.scenes + 1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("--dynamic"), std::string::npos);
  o.dynamic_scenes = 1;
  o.shake = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("--shake"), std::string::npos);
  o.shake = 1;
  o.dynamic_scenes = 1;
  o.minutes = 0;
  EXPECT_FALSE(o.IsValid(&error));
  o.minutes = 1e-300;  // once a scene without frames
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("--minutes must lie in [0.01, 600]"), std::string::npos) << error;
  o.minutes = kMinSceneMinutes;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.scenes = kMaxScenes + 1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("--scenes"), std::string::npos);
  o.scenes = 3;
  for (const double rate : {-1.0, 601.0, std::nan("")}) {
    o.vehicles_per_minute = rate;
    EXPECT_FALSE(o.IsValid(&error)) << rate;
    EXPECT_NE(error.find("--vehicles-per-minute must lie in [0, 600]"), std::string::npos) << error;
  }
  o.vehicles_per_minute = 3.75;
  for (const int parked : {-2, kMaxParkedVehicles + 1}) {
    o.parked_vehicles = parked;
    EXPECT_FALSE(o.IsValid(&error)) << parked;
    EXPECT_NE(error.find("--parked-vehicles must lie in [0, 50]"), std::string::npos) << error;
  }
}

// A set number of parked vehicles changes them alone: the moving vehicles,
// trees and the rest of the scene are those of the drawn count, and the
// drawn ones come first.
TEST(SynthDataset, ParkedVehiclesChangeNothingElse) {
  DatasetOptions o;
  const Scene drawn = GenerateScene(SceneOptionsFor(o, 0));
  ASSERT_GE(drawn.parked.size(), 1u);
  ASSERT_LE(drawn.parked.size(), 3u);
  for (const int count : {0, 1, 7}) {
    o.parked_vehicles = count;
    const Scene scene = GenerateScene(SceneOptionsFor(o, 0));
    ASSERT_EQ(scene.parked.size(), static_cast<size_t>(count));
    for (size_t i = 0; i < std::min(scene.parked.size(), drawn.parked.size()); ++i) {
      EXPECT_EQ(scene.parked[i].x, drawn.parked[i].x);
      EXPECT_EQ(scene.parked[i].color, drawn.parked[i].color);
    }
    ASSERT_EQ(scene.vehicles.size(), drawn.vehicles.size());
    for (size_t i = 0; i < scene.vehicles.size(); ++i) {
      EXPECT_EQ(scene.vehicles[i].start_time, drawn.vehicles[i].start_time);
      EXPECT_EQ(scene.vehicles[i].color, drawn.vehicles[i].color);
    }
    ASSERT_EQ(scene.trees.size(), drawn.trees.size());
    for (size_t i = 0; i < scene.trees.size(); ++i) EXPECT_EQ(scene.trees[i].x, drawn.trees[i].x);
    EXPECT_EQ(scene.render_seed, drawn.render_seed);
  }
}

// test/static_vehicles.json: the parked vehicles' boxes of every test image,
// as ParkedVehiclesInFrame projects them, with coco_gt.json's images; none is
// a moving vehicle's box.
TEST(SynthDataset, StaticVehiclesAreTheParkedOnesOfEveryTestImage) {
  testing::ScratchDir dir;
  DatasetOptions o = Tiny((dir.path() / "ds").string());
  o.minutes = 0.1;
  o.parked_vehicles = 3;
  WriteSyntheticDataset(o);
  const GroundTruthSet moving = ReadGroundTruth(o.out_dir + "/test/coco_gt.json");
  const GroundTruthSet statics = ReadGroundTruth(o.out_dir + "/test/static_vehicles.json");
  ASSERT_EQ(statics.NumImages(), moving.NumImages());
  ASSERT_GT(statics.NumImages(), 0u);
  size_t expected_boxes = 0;
  for (int k = 0; k < o.scenes; ++k) {
    const Scene scene = GenerateScene(SceneOptionsFor(o, k));
    for (int n = 0; n < scene.NumFrames(); ++n) {
      const std::string key = scene.options.name + "/" + scene.FrameName(n);
      const auto at = statics.FindByKey(key);
      if (!at) continue;  // not a test image
      ASSERT_EQ(statics.images()[*at].id, moving.images()[*at].id) << key;
      ASSERT_EQ(statics.images()[*at].key, moving.images()[*at].key) << key;
      const std::vector<Box> parked = ParkedVehiclesInFrame(scene, n);
      const auto boxes = statics.BoxesOf(*at);
      ASSERT_EQ(boxes.size(), parked.size()) << key;
      expected_boxes += parked.size();
      for (size_t i = 0; i < parked.size(); ++i) {
        EXPECT_EQ(boxes[i].box.x, std::round(parked[i].x)) << key;
        EXPECT_EQ(boxes[i].box.Right(), std::round(parked[i].Right())) << key;
        EXPECT_EQ(boxes[i].box.y, std::round(parked[i].y)) << key;
        EXPECT_EQ(boxes[i].box.Bottom(), std::round(parked[i].Bottom())) << key;
        for (const Detection& m : moving.BoxesOf(*at)) EXPECT_LT(Iou(boxes[i].box, m.box, IouConvention::kContinuous), 0.9) << key;
      }
    }
  }
  EXPECT_EQ(statics.NumBoxes(), expected_boxes);
  EXPECT_GT(expected_boxes, 0u);
}

// The traffic follows vehicles_per_minute; the default is the scenes' own
// rate (1/16 per second), so a dataset with it is the one written before.
TEST(SynthDataset, VehiclesPerMinuteSetsTheTraffic) {
  DatasetOptions o;
  o.minutes = 4;
  EXPECT_EQ(SceneOptionsFor(o, 0).vehicle_rate, SceneOptions{}.vehicle_rate);
  o.vehicles_per_minute = 30;
  const size_t dense = GenerateScene(SceneOptionsFor(o, 0)).vehicles.size();
  o.vehicles_per_minute = 3.75;
  const size_t sparse = GenerateScene(SceneOptionsFor(o, 0)).vehicles.size();
  EXPECT_GT(dense, 2 * sparse) << dense << " against " << sparse;
  o.vehicles_per_minute = 0;
  EXPECT_EQ(GenerateScene(SceneOptionsFor(o, 0)).vehicles.size(), 1u);  // a recording still gets one pass
}

}  // namespace
}  // namespace avdet::synth
