// The synthetic scene model: a pinhole camera looking across a two-lane
// road, moving vehicles on straight tracks, parked vehicles, swaying trees,
// a pedestrian, loud sound sources outside the camera's view, and a 7-
// microphone array stacked below the camera. Everything is a function of
// time on one clock (t = 0 at frame 0 and audio sample 0), so images,
// boxes, audio and labels come from the same tracks.
//
// World frame (metres): the rig's rest position at the origin, X to the
// right, Y down, Z forward (OpenCV's camera convention). The road surface
// is the plane Y = camera_height. Vehicles in the near lane drive towards
// +X (left to right), in the far lane towards -X.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace avdet::synth {

enum class Lighting { kDay, kOvercast, kDusk };
std::string LightingName(Lighting lighting);

struct CameraIntrinsics {
  int width = 1200;
  int height = 400;
  double focal = 600.0;  // pixels; about 90 degrees horizontal field of view
  double cx = 600.0;
  double cy = 200.0;
};

// The rig's pose: camera-to-world rotation and camera centre.
struct Pose {
  cv::Matx33d rotation = cv::Matx33d::eye();
  cv::Vec3d position = {0, 0, 0};
};

// Handheld motion: per axis a sum of two sinusoids (translation in metres,
// rotation angles in radians: yaw about Y, pitch about X, roll about Z).
struct Shake {
  bool enabled = false;
  double translation_amplitude[3][2] = {};
  double translation_frequency[3][2] = {};
  double translation_phase[3][2] = {};
  double rotation_amplitude[3][2] = {};
  double rotation_frequency[3][2] = {};
  double rotation_phase[3][2] = {};
};

struct Vehicle {
  int id = 0;
  int lane = 0;              // 0 near (+X), 1 far (-X)
  double lane_z = 0;         // depth of the lane centre
  double speed = 0;          // m/s along the direction of travel
  double start_time = 0;     // s, when its centre is at start_x
  double start_x = 0;        // m
  double length = 4.5, height = 1.5, width = 1.8;
  cv::Vec3b color = {0, 0, 255};  // BGR
  double engine_hz = 30;     // engine fundamental
  double loudness = 1.0;     // source amplitude at 1 m
  uint64_t noise_seed = 0;

  double direction() const { return lane == 0 ? 1.0 : -1.0; }
  // Centre of the vehicle at time t (its body spans centre.x +- length/2).
  cv::Vec3d Center(double t, double camera_height) const;
  double EndTime(double x_limit) const;  // when it leaves |x| <= x_limit
};

struct ParkedVehicle {
  double x = 0, z = 0, length = 4.4, height = 1.5, width = 1.8;
  cv::Vec3b color = {128, 128, 128};
};

struct Tree {
  double x = 0, z = 0, radius = 2.0, trunk_height = 2.0;
  double sway_amplitude = 0.15;  // m
  double sway_frequency = 0.5;   // Hz
  double sway_phase = 0;
  cv::Vec3b color = {40, 120, 40};
};

struct Pedestrian {
  double start_time = 0, start_x = 0, z = 0, speed = 1.3;  // walks towards +X
  double EndTime(double x_limit) const { return start_time + (x_limit - start_x) / speed; }
};

// A loud source outside the camera's field of view (machinery, a horn).
struct OffscreenSource {
  cv::Vec3d position = {0, 0, 0};
  double start_time = 0, duration = 5;
  double loudness = 1.0;
  double tone_hz = 180;
  uint64_t noise_seed = 0;
};

inline constexpr int kMaxParkedVehicles = 50;
inline constexpr double kMaxShake = 10;

struct SceneOptions {
  std::string name = "scene";   // the scene's folder name: non-empty, no '/'
  double duration_s = 60.0;     // seconds, at least three frames, at most 10 hours
  bool dynamic = false;         // handheld: the rig shakes
  // Handheld scenes: a multiple of the drawn sway and jitter (rotation and
  // translation amplitudes), [0, kMaxShake]; 1 is the paper-like mild
  // handheld motion, 3 a shaking mast, 0 a still rig. The draws are the
  // same at any value, so a scene differs only in its motion.
  double shake = 1.0;
  uint64_t seed = 1;
  double frame_rate = 5.0;      // Hz, (0, 1000]
  int sample_rate = 44100;      // Hz, 8000..768000
  double vehicle_rate = 1.0 / 16.0;  // mean arrivals per second, both lanes together, [0, 10]
  double test_fraction = 0.12;  // share of frames in the annotated test split, (0, 1]
  // Parked vehicles on the far sidewalk, 0..kMaxParkedVehicles; -1: 1 to 3,
  // drawn from the seed. Any count leaves the rest of the scene as the
  // drawn count would: the first of the drawn ones are kept, further ones
  // come from a stream of their own.
  int parked_vehicles = -1;

  bool IsValid(std::string* error) const;
};

struct Scene {
  SceneOptions options;
  CameraIntrinsics camera;
  Lighting lighting = Lighting::kDay;
  double camera_height = 1.2;      // above the road surface
  double near_lane_z = 25, far_lane_z = 28.5;
  double x_limit = 80;             // tracks run over |x| <= x_limit
  double array_radius = 0.045;     // microphone circle radius (m)
  cv::Vec3d array_offset = {0, 0.07, 0};  // array centre in camera coordinates
  Shake shake;
  std::vector<Vehicle> vehicles;
  std::vector<ParkedVehicle> parked;
  std::vector<Tree> trees;
  std::vector<Pedestrian> pedestrians;
  std::vector<OffscreenSource> offscreen;
  int64_t timestamp_origin_ms = 1632732000000;  // image timestamps: origin + t in ms
  uint64_t render_seed = 0;

  int NumFrames() const;
  double FrameTime(int frame) const { return frame / options.frame_rate; }
  int64_t FrameTimestampMs(int frame) const;
  std::string FrameName(int frame) const;  // img_<number>_<timestamp>
  int64_t NumSamples() const;

  Pose PoseAt(double t) const;
  // Microphone m in world coordinates at time t: m = 0..5 on the circle at
  // 60 degree steps (0 along the camera's +X), m = 6 the centre.
  cv::Vec3d MicrophoneAt(int m, double t) const;
  static constexpr int kMicrophones = 7;
};

// A random scene for `options` (deterministic in options.seed).
Scene GenerateScene(const SceneOptions& options);

// Everything the generator knew, as JSON text (scene.json).
std::string SceneJson(const Scene& scene);

}  // namespace avdet::synth
