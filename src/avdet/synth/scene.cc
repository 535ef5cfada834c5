#include "avdet/synth/scene.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/core/random.h"
#include "avdet/io/json_text.h"
#include "avdet/synth/camera.h"

namespace avdet::synth {
namespace {

using Random = UniformRandom;

cv::Vec3b RandomColor(Random& rng) {
  static const cv::Vec3b palette[] = {{30, 30, 200}, {200, 60, 30}, {230, 230, 230}, {40, 40, 40},
                                      {150, 150, 150}, {30, 160, 220}, {60, 120, 40}, {180, 40, 120},
                                      {20, 60, 110}, {200, 200, 90}};
  return palette[rng.Int(0, 9)];
}

}  // namespace

std::string LightingName(Lighting lighting) {
  switch (lighting) {
    case Lighting::kDay: return "day";
    case Lighting::kOvercast: return "overcast";
    case Lighting::kDusk: return "dusk";
  }
  return "day";
}

cv::Vec3d Vehicle::Center(double t, double camera_height) const {
  return {start_x + direction() * speed * (t - start_time), camera_height - height / 2, lane_z};
}

double Vehicle::EndTime(double x_limit) const {
  return start_time + (x_limit - direction() * start_x) / speed;
}

int Scene::NumFrames() const {
  return static_cast<int>(std::floor(options.duration_s * options.frame_rate + 1e-9));
}

int64_t Scene::FrameTimestampMs(int frame) const {
  return timestamp_origin_ms + static_cast<int64_t>(std::llround(FrameTime(frame) * 1000.0));
}

std::string Scene::FrameName(int frame) const {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "img_%05d_%lld", frame,
                static_cast<long long>(FrameTimestampMs(frame)));
  return buf;
}

int64_t Scene::NumSamples() const {
  return static_cast<int64_t>(std::llround(options.duration_s * options.sample_rate));
}

Pose Scene::PoseAt(double t) const {
  Pose pose;
  if (!shake.enabled) return pose;
  auto wave = [t](const double a[2], const double f[2], const double p[2]) {
    return a[0] * std::sin(2 * std::numbers::pi * f[0] * t + p[0]) + a[1] * std::sin(2 * std::numbers::pi * f[1] * t + p[1]);
  };
  for (int i = 0; i < 3; ++i) {
    pose.position[i] = wave(shake.translation_amplitude[i], shake.translation_frequency[i],
                            shake.translation_phase[i]);
  }
  pose.rotation = RotationYawPitchRoll(
      wave(shake.rotation_amplitude[0], shake.rotation_frequency[0], shake.rotation_phase[0]),
      wave(shake.rotation_amplitude[1], shake.rotation_frequency[1], shake.rotation_phase[1]),
      wave(shake.rotation_amplitude[2], shake.rotation_frequency[2], shake.rotation_phase[2]));
  return pose;
}

cv::Vec3d Scene::MicrophoneAt(int m, double t) const {
  cv::Vec3d local = array_offset;
  if (m < 6) {
    const double angle = m * std::numbers::pi / 3.0;
    local += cv::Vec3d(array_radius * std::cos(angle), 0, array_radius * std::sin(angle));
  }
  const Pose pose = PoseAt(t);
  return pose.rotation * local + pose.position;
}

bool SceneOptions::IsValid(std::string* error) const {
  if (name.empty() || name.find('/') != std::string::npos) return Invalid(error, "a scene name must be non-empty and hold no '/'");
  if (!(frame_rate > 0 && frame_rate <= 1000)) return Invalid(error, "the frame rate must lie in (0, 1000] Hz");
  if (!(duration_s * frame_rate >= 3 && duration_s <= 36000)) {
    return Invalid(error, "a scene must last at least three frames and at most 10 hours");
  }
  if (sample_rate < 8000 || sample_rate > 768000) return Invalid(error, "the sample rate must lie in [8000, 768000] Hz");
  if (!(vehicle_rate >= 0 && vehicle_rate <= 10)) return Invalid(error, "the vehicle rate must lie in [0, 10] per second");
  if (!(test_fraction > 0 && test_fraction <= 1)) return Invalid(error, "the test fraction must lie in (0, 1]");
  if (parked_vehicles < -1 || parked_vehicles > kMaxParkedVehicles) {
    return Invalid(error, "the parked vehicles must number 0 to " + std::to_string(kMaxParkedVehicles) + " (-1: drawn)");
  }
  if (!(shake >= 0 && shake <= kMaxShake)) return Invalid(error, "the shake must lie in [0, 10]");
  return true;
}

Scene GenerateScene(const SceneOptions& options) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  Random rng(options.seed * 0x9E3779B97F4A7C15ULL + 12345);
  Scene scene;
  scene.options = options;
  scene.lighting = static_cast<Lighting>(rng.Int(0, 2));
  scene.near_lane_z = rng.Uniform(18, 30);
  scene.far_lane_z = scene.near_lane_z + 3.5;
  scene.timestamp_origin_ms = 1632732000000 + static_cast<int64_t>(rng.Int(0, 1000000)) * 1000;
  scene.render_seed = rng.Next();
  const double duration = options.duration_s;
  const double f = scene.camera.focal;

  // Moving vehicles: a Poisson stream of centre-crossing times, with quiet
  // stretches; the speed gives 8 to 30 pixels of motion between frames.
  double t = rng.Uniform(0, 6);
  int id = 0;
  while (t < duration) {
    Vehicle v;
    v.id = id++;
    v.lane = rng.Int(0, 1);
    v.lane_z = v.lane == 0 ? scene.near_lane_z : scene.far_lane_z;
    const double pixels_per_frame = rng.Uniform(8, 30);
    v.speed = pixels_per_frame * v.lane_z * options.frame_rate / f;
    const double kind = rng.Uniform(0, 1);
    if (kind < 0.7) {
      v.length = rng.Uniform(3.9, 4.8);
      v.height = rng.Uniform(1.4, 1.6);
      v.loudness = rng.Uniform(0.6, 1.2);
    } else if (kind < 0.9) {
      v.length = rng.Uniform(5.0, 6.0);
      v.height = rng.Uniform(1.9, 2.4);
      v.loudness = rng.Uniform(0.9, 1.5);
    } else {
      v.length = rng.Uniform(7.0, 10.0);
      v.height = rng.Uniform(2.8, 3.4);
      v.loudness = rng.Uniform(1.5, 2.2);
    }
    v.width = rng.Uniform(1.8, 2.5);
    v.color = RandomColor(rng);
    v.engine_hz = rng.Uniform(25, 45);
    v.noise_seed = rng.Next();
    v.start_x = -v.direction() * scene.x_limit;
    v.start_time = t - scene.x_limit / v.speed;  // centre at x = 0 at time t
    scene.vehicles.push_back(v);
    t += rng.Exponential(options.vehicle_rate);
    if (rng.Chance(0.25)) t += rng.Uniform(15, 30);  // a long stretch without traffic
  }
  if (scene.vehicles.empty()) {  // a short recording still gets one pass
    Vehicle v;
    v.lane_z = scene.near_lane_z;
    v.speed = 15 * v.lane_z * options.frame_rate / f;
    v.start_x = -scene.x_limit;
    v.start_time = duration / 2 - scene.x_limit / v.speed;
    v.color = RandomColor(rng);
    v.noise_seed = rng.Next();
    scene.vehicles.push_back(v);
  }

  // Parked vehicles on the far side, in view. The drawn ones come from the
  // scene's stream (so a set count changes nothing else), more than those
  // from a stream of their own.
  auto park = [&](Random& r) {
    ParkedVehicle p;
    p.z = scene.far_lane_z + 3.2;
    p.x = r.Uniform(-0.6, 0.6) * p.z;
    p.length = r.Uniform(4.0, 4.8);
    p.height = r.Uniform(1.4, 1.6);
    p.color = RandomColor(r);
    return p;
  };
  const int drawn = rng.Int(1, 3);
  for (int i = 0; i < drawn; ++i) scene.parked.push_back(park(rng));
  if (options.parked_vehicles >= 0) {
    const size_t wanted = static_cast<size_t>(options.parked_vehicles);
    if (scene.parked.size() > wanted) scene.parked.resize(wanted);
    Random more(DeriveSeed(options.seed, 0x5041524BULL));  // "PARK"
    while (scene.parked.size() < wanted) scene.parked.push_back(park(more));
  }
  const int trees = rng.Int(3, 6);
  for (int i = 0; i < trees; ++i) {
    Tree tree;
    tree.z = scene.far_lane_z + rng.Uniform(6, 10);
    tree.x = rng.Uniform(-1.0, 1.0) * tree.z;
    tree.radius = rng.Uniform(1.5, 3.0);
    tree.trunk_height = rng.Uniform(1.5, 3.0);
    tree.sway_amplitude = rng.Uniform(0.03, 0.12);
    tree.sway_frequency = rng.Uniform(0.2, 0.6);
    tree.sway_phase = rng.Uniform(0, 2 * std::numbers::pi);
    tree.color = cv::Vec3b(static_cast<uchar>(rng.Int(20, 60)), static_cast<uchar>(rng.Int(90, 150)),
                           static_cast<uchar>(rng.Int(20, 60)));
    scene.trees.push_back(tree);
  }
  const int walkers = rng.Int(0, 2);
  for (int i = 0; i < walkers; ++i) {
    Pedestrian p;
    p.z = scene.near_lane_z - 4.5;
    p.speed = rng.Uniform(1.1, 1.6);
    p.start_x = -p.z * 1.2;
    p.start_time = rng.Uniform(0, std::max(1.0, duration - 10));
    scene.pedestrians.push_back(p);
  }
  // Loud sources behind the rig, out of view.
  if (rng.Chance(0.75)) {
    const int events = rng.Int(1, std::max(1, static_cast<int>(duration / 30)));
    for (int i = 0; i < events; ++i) {
      OffscreenSource s;
      s.position = {rng.Uniform(-6, 6), 0.5, rng.Uniform(-12, -5)};
      s.start_time = rng.Uniform(0, std::max(1.0, duration - 8));
      s.duration = rng.Uniform(3, 8);
      s.loudness = rng.Uniform(0.15, 0.35);
      s.tone_hz = rng.Uniform(120, 400);
      s.noise_seed = rng.Next();
      scene.offscreen.push_back(s);
    }
  }
  if (options.dynamic) {
    Shake& s = scene.shake;
    s.enabled = true;
    const double deg = std::numbers::pi / 180.0;
    const double rotation_limit[3] = {7 * deg, 4 * deg, 3 * deg};  // yaw, pitch, roll
    for (int i = 0; i < 3; ++i) {
      s.translation_amplitude[i][0] = rng.Uniform(0.02, 0.05);
      s.translation_amplitude[i][1] = rng.Uniform(0.005, 0.025);
      s.translation_frequency[i][0] = rng.Uniform(0.15, 0.6);
      s.translation_frequency[i][1] = rng.Uniform(0.8, 1.5);
      s.rotation_amplitude[i][0] = rng.Uniform(0.5, 0.8) * rotation_limit[i];
      s.rotation_amplitude[i][1] = rng.Uniform(0.1, 0.2) * rotation_limit[i];
      s.rotation_frequency[i][0] = rng.Uniform(0.1, 0.5);
      s.rotation_frequency[i][1] = rng.Uniform(0.7, 1.4);
      for (int k = 0; k < 2; ++k) {
        s.translation_phase[i][k] = rng.Uniform(0, 2 * std::numbers::pi);
        s.rotation_phase[i][k] = rng.Uniform(0, 2 * std::numbers::pi);
      }
      for (int k = 0; k < 2; ++k) {
        s.translation_amplitude[i][k] *= options.shake;
        s.rotation_amplitude[i][k] *= options.shake;
      }
    }
  }
  return scene;
}

std::string SceneJson(const Scene& scene) {
  using Json = nlohmann::ordered_json;
  auto vec = [](const cv::Vec3d& v) { return Json::array({v[0], v[1], v[2]}); };
  auto color = [](const cv::Vec3b& c) { return Json::array({c[2], c[1], c[0]}); };  // RGB
  Json j;
  j["name"] = scene.options.name;
  j["seed"] = scene.options.seed;
  j["duration_s"] = scene.options.duration_s;
  j["dynamic"] = scene.options.dynamic;
  if (scene.options.dynamic && scene.options.shake != 1.0) j["shake"] = scene.options.shake;
  j["lighting"] = LightingName(scene.lighting);
  j["clock"] = {{"frame_rate_hz", scene.options.frame_rate},
                {"sample_rate_hz", scene.options.sample_rate},
                {"frames", scene.NumFrames()},
                {"samples", scene.NumSamples()},
                {"timestamp_origin_ms", scene.timestamp_origin_ms},
                {"note", "frame n is at t = n / frame_rate s, audio sample k at t = k / sample_rate s; "
                         "image names carry origin + t in milliseconds"}};
  j["coordinates"] = "metres; X right, Y down, Z forward; road surface at Y = camera_height";
  j["camera"] = {{"width", scene.camera.width},   {"height", scene.camera.height},
                 {"focal_px", scene.camera.focal}, {"cx", scene.camera.cx},
                 {"cy", scene.camera.cy},          {"height_above_road_m", scene.camera_height}};
  Json mics = Json::array();
  for (int m = 0; m < Scene::kMicrophones; ++m) {
    Scene rest = scene;
    rest.shake.enabled = false;
    mics.push_back(vec(rest.MicrophoneAt(m, 0)));
  }
  j["microphones"] = {{"channels", Scene::kMicrophones},
                      {"radius_m", scene.array_radius},
                      {"layout", "channels 0-5 on the circle at 0, 60, ..., 300 degrees from +X "
                                 "in the horizontal plane, channel 6 the centre"},
                      {"rest_positions_m", mics}};
  j["road"] = {{"near_lane_z_m", scene.near_lane_z}, {"far_lane_z_m", scene.far_lane_z},
               {"x_limit_m", scene.x_limit}};
  Json vehicles = Json::array();
  for (const Vehicle& v : scene.vehicles) {
    vehicles.push_back({{"id", v.id}, {"lane", v.lane}, {"lane_z_m", v.lane_z},
                        {"direction", v.direction()}, {"speed_mps", v.speed},
                        {"start_time_s", v.start_time}, {"start_x_m", v.start_x},
                        {"center_crossing_time_s", v.start_time + scene.x_limit / v.speed},
                        {"length_m", v.length}, {"height_m", v.height}, {"width_m", v.width},
                        {"color_rgb", color(v.color)}, {"engine_hz", v.engine_hz},
                        {"loudness", v.loudness}});
  }
  j["vehicles"] = vehicles;
  Json parked = Json::array();
  for (const ParkedVehicle& p : scene.parked) {
    parked.push_back({{"x_m", p.x}, {"z_m", p.z}, {"length_m", p.length}, {"height_m", p.height}});
  }
  j["parked_vehicles"] = parked;
  Json trees = Json::array();
  for (const Tree& t : scene.trees) {
    trees.push_back({{"x_m", t.x}, {"z_m", t.z}, {"radius_m", t.radius},
                     {"sway_amplitude_m", t.sway_amplitude}, {"sway_hz", t.sway_frequency}});
  }
  j["trees"] = trees;
  Json walkers = Json::array();
  for (const Pedestrian& p : scene.pedestrians) {
    walkers.push_back({{"start_time_s", p.start_time}, {"start_x_m", p.start_x}, {"z_m", p.z},
                       {"speed_mps", p.speed}});
  }
  j["pedestrians"] = walkers;
  Json sources = Json::array();
  for (const OffscreenSource& s : scene.offscreen) {
    sources.push_back({{"position_m", vec(s.position)}, {"start_time_s", s.start_time},
                       {"duration_s", s.duration}, {"loudness", s.loudness}, {"tone_hz", s.tone_hz}});
  }
  j["offscreen_sources"] = sources;
  if (scene.shake.enabled) {
    Json poses = Json::array();
    for (int n = 0; n < scene.NumFrames(); ++n) {
      const Pose p = scene.PoseAt(scene.FrameTime(n));
      Json r = Json::array();
      for (int i = 0; i < 9; ++i) r.push_back(p.rotation.val[i]);
      poses.push_back({{"frame", n}, {"position_m", vec(p.position)}, {"rotation", r}});
    }
    j["rig_poses"] = poses;
  }
  return JsonText(j, 1) + "\n";
}

}  // namespace avdet::synth
