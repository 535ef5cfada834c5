#include "avdet/synth/render.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "avdet/synth/camera.h"

namespace avdet::synth {
namespace {

cv::Scalar Bgr(const cv::Vec3b& c) { return cv::Scalar(c[0], c[1], c[2]); }

// Fills the projection of the vertical rectangle [x0, x1] x [y0, y1] at depth z.
void FillFace(cv::Mat& img, const Scene& s, const Pose& pose, double x0, double x1, double y0,
              double y1, double z, const cv::Scalar& color) {
  cv::Point pts[4];
  const double xs[4] = {x0, x1, x1, x0}, ys[4] = {y0, y0, y1, y1};
  for (int i = 0; i < 4; ++i) {
    const auto p = Project(s.camera, pose, cv::Vec3d(xs[i], ys[i], z));
    if (!p) return;
    pts[i] = cv::Point(static_cast<int>(std::lround(p->x * 8)), static_cast<int>(std::lround(p->y * 8)));
  }
  cv::fillConvexPoly(img, pts, 4, color, cv::LINE_AA, 3);
}

void FillDisc(cv::Mat& img, const Scene& s, const Pose& pose, const cv::Vec3d& c, double radius,
              const cv::Scalar& color) {
  const auto p = Project(s.camera, pose, c);
  if (!p) return;
  const cv::Vec3d cam = pose.rotation.t() * (c - pose.position);
  const double r = s.camera.focal * radius / cam[2];
  cv::circle(img, cv::Point(static_cast<int>(std::lround(p->x * 8)), static_cast<int>(std::lround(p->y * 8))),
             std::max(1, static_cast<int>(std::lround(r * 8))), color, cv::FILLED, cv::LINE_AA, 3);
}

// A vehicle's near side: body, cabin, windows, wheels. `front` is +1 when
// the front is towards +X.
void DrawVehicleSide(cv::Mat& img, const Scene& s, const Pose& pose, double cx, double length,
                     double height, double z, double front, const cv::Vec3b& color, bool lights) {
  const double ground = s.camera_height;
  const double x0 = cx - length / 2, x1 = cx + length / 2;
  const double body_top = ground - height * 0.55;
  const cv::Scalar body = Bgr(color);
  const cv::Scalar dark(30, 30, 30), glass(200, 170, 140);
  FillFace(img, s, pose, x0, x1, body_top, ground - 0.25, z, body);
  const bool tall = height > 2.3;  // trucks and vans: a box body
  double c0 = tall ? x0 : cx - front * length * 0.05 - length * 0.3;
  double c1 = tall ? x1 : cx - front * length * 0.05 + length * 0.3;
  FillFace(img, s, pose, c0, c1, ground - height, body_top, z, body * (tall ? 0.9 : 1.0));
  // Windows.
  if (tall) {
    const double w0 = front > 0 ? x1 - length * 0.22 : x0 + length * 0.05;
    FillFace(img, s, pose, w0, w0 + length * 0.17, ground - height * 0.9, body_top + 0.1, z - 0.01, glass);
  } else {
    const double m = (c0 + c1) / 2;
    FillFace(img, s, pose, c0 + 0.15, m - 0.08, ground - height + 0.12, body_top - 0.05, z - 0.01, glass);
    FillFace(img, s, pose, m + 0.08, c1 - 0.15, ground - height + 0.12, body_top - 0.05, z - 0.01, glass);
  }
  // Body detail that moves with the vehicle: a light reflection band, door
  // seams and sills, as a real vehicle's side has.
  FillFace(img, s, pose, x0 + 0.05 * length, x1 - 0.05 * length, body_top + 0.12, body_top + 0.22, z - 0.005,
           body * 1.35 + cv::Scalar(25, 25, 25));
  for (double f : {0.3, 0.5, 0.7}) {
    FillFace(img, s, pose, x0 + f * length - 0.03, x0 + f * length + 0.03, body_top, ground - 0.3, z - 0.006, body * 0.5);
  }
  FillFace(img, s, pose, x0 + 0.02 * length, x1 - 0.02 * length, ground - 0.36, ground - 0.3, z - 0.006, body * 0.55);
  // Wheels with hubcaps.
  for (double f : {0.18, 0.82}) {
    FillDisc(img, s, pose, cv::Vec3d(x0 + f * length, ground - 0.33, z - 0.02), 0.33, dark);
    FillDisc(img, s, pose, cv::Vec3d(x0 + f * length, ground - 0.33, z - 0.03), 0.14, cv::Scalar(170, 170, 170));
  }
  if (lights) {
    const double xf = front > 0 ? x1 - 0.1 : x0 + 0.1;
    FillDisc(img, s, pose, cv::Vec3d(xf, body_top + 0.2, z - 0.03), 0.18, cv::Scalar(190, 250, 255));
  }
}

}  // namespace

std::vector<FrameObject> MovingVehiclesInFrame(const Scene& scene, int frame) {
  const double t = scene.FrameTime(frame);
  std::vector<const Vehicle*> order;
  for (const Vehicle& v : scene.vehicles) order.push_back(&v);
  std::stable_sort(order.begin(), order.end(),
                   [](const Vehicle* a, const Vehicle* b) { return a->lane_z > b->lane_z; });
  std::vector<FrameObject> out;
  for (const Vehicle* v : order) {
    if (t < v->start_time || t > v->EndTime(scene.x_limit)) continue;
    double visible = 0;
    const auto box = VehicleBox(scene, *v, t, &visible);
    if (!box || visible < kMinVisibleFraction || box->w < 8 || box->h < 6) continue;
    out.push_back(FrameObject{v->id, *box, visible, visible < 0.999});
  }
  return out;
}

std::vector<Box> ParkedVehiclesInFrame(const Scene& scene, int frame) {
  const Pose pose = scene.PoseAt(scene.FrameTime(frame));
  std::vector<Box> out;
  for (const ParkedVehicle& p : scene.parked) {
    double visible = 0;
    const auto box = ProjectFace(scene.camera, pose, p.x - p.length / 2, p.x + p.length / 2,
                                 scene.camera_height - p.height, scene.camera_height, p.z - p.width / 2, &visible);
    if (box && visible >= kMinVisibleFraction && box->w >= 8 && box->h >= 6) out.push_back(*box);
  }
  return out;
}

FrameRenderer::FrameRenderer(const Scene& scene) : scene_(scene) {
  const CameraIntrinsics& k = scene.camera;
  const int w = k.width + 2 * margin_, h = k.height + 2 * margin_;
  canvas_ = cv::Mat(h, w, CV_8UC3);
  const double cx = k.cx + margin_, cy = k.cy + margin_, f = k.focal;
  auto row = [&](double z) { return cy + f * scene.camera_height / z; };
  // Sky.
  for (int y = 0; y < h; ++y) {
    const double a = std::clamp(y / cy, 0.0, 1.0);
    canvas_.row(y).setTo(cv::Scalar(235 - 40 * (1 - a), 215 - 50 * (1 - a), 190 - 70 * (1 - a)));
  }
  cv::RNG rng(scene.render_seed);
  // Buildings behind the far sidewalk.
  const double zb = scene.far_lane_z + 14;
  for (double x = -zb * 1.8; x < zb * 1.8;) {
    const double width = rng.uniform(6.0, 15.0), height = rng.uniform(4.0, 12.0);
    const int gray = rng.uniform(90, 200);
    const cv::Point p0(static_cast<int>(cx + f * x / zb), static_cast<int>(row(zb) - f * height / zb));
    const cv::Point p1(static_cast<int>(cx + f * (x + width) / zb), static_cast<int>(row(zb)));
    cv::rectangle(canvas_, p0, p1, cv::Scalar(gray, gray + rng.uniform(-20, 20), gray + 15), cv::FILLED);
    for (int wy = p0.y + 4; wy < p1.y - 6; wy += 10) {
      for (int wx = p0.x + 3; wx < p1.x - 5; wx += 9) {
        cv::rectangle(canvas_, cv::Point(wx, wy), cv::Point(wx + 4, wy + 5), cv::Scalar(80, 70, 60), cv::FILLED);
      }
    }
    x += width + rng.uniform(0.5, 4.0);
  }
  // Ground strips, far to near.
  const double road0 = scene.near_lane_z - 2.0, road1 = scene.far_lane_z + 2.0;
  auto strip = [&](double z_far, double z_near, const cv::Scalar& color) {
    const int y0 = static_cast<int>(std::floor(row(z_far)));
    const int y1 = z_near <= 0 ? h : static_cast<int>(std::ceil(row(z_near)));
    cv::rectangle(canvas_, cv::Point(0, y0), cv::Point(w, std::min(h, y1)), color, cv::FILLED);
  };
  strip(zb, road1, cv::Scalar(150, 160, 160));                     // far sidewalk
  strip(road1, road0, cv::Scalar(85, 85, 88));                      // road
  strip(road0, road0 - 4, cv::Scalar(165, 170, 172));               // near sidewalk
  strip(road0 - 4, 0, cv::Scalar(70, 120, 80));                     // verge
  // Lane marking: dashes along X in the middle of the road.
  const double zm = (scene.near_lane_z + scene.far_lane_z) / 2;
  for (double x = -200; x < 200; x += 6) {
    const double x0 = cx + f * x / zm, x1 = cx + f * (x + 3) / zm;
    if (x1 < 0 || x0 > w) continue;
    cv::rectangle(canvas_, cv::Point(static_cast<int>(x0), static_cast<int>(row(zm + 0.08))),
                  cv::Point(static_cast<int>(x1), static_cast<int>(row(zm - 0.08))),
                  cv::Scalar(220, 220, 220), cv::FILLED);
  }
  // Texture, so that optical flow has something to hold on to.
  cv::Mat noise(h, w, CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 9);
  cv::Mat textured;
  canvas_.convertTo(textured, CV_16SC3);
  textured += noise;
  textured.convertTo(canvas_, CV_8UC3);
  cv::GaussianBlur(canvas_, canvas_, cv::Size(3, 3), 0.8);
}

cv::Mat FrameRenderer::Render(int frame) const {
  const Scene& s = scene_;
  const CameraIntrinsics& k = s.camera;
  const double t = s.FrameTime(frame);
  const Pose pose = s.PoseAt(t);
  cv::Mat img;
  if (!s.shake.enabled) {
    canvas_(cv::Rect(margin_, margin_, k.width, k.height)).copyTo(img);
  } else {
    // Distant background: the homography of the rotation, K_canvas R K^-1.
    const cv::Matx33d kc(k.focal, 0, k.cx + margin_, 0, k.focal, k.cy + margin_, 0, 0, 1);
    const cv::Matx33d ki(1 / k.focal, 0, -k.cx / k.focal, 0, 1 / k.focal, -k.cy / k.focal, 0, 0, 1);
    const cv::Matx33d frame_to_canvas = kc * pose.rotation * ki;
    cv::warpPerspective(canvas_, img, cv::Mat(frame_to_canvas), cv::Size(k.width, k.height),
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
  }
  // Trees, far to near, crowns swaying.
  std::vector<const Tree*> trees;
  for (const Tree& tree : s.trees) trees.push_back(&tree);
  std::sort(trees.begin(), trees.end(), [](const Tree* a, const Tree* b) { return a->z > b->z; });
  for (const Tree* tree : trees) {
    const double ground = s.camera_height;
    FillFace(img, s, pose, tree->x - 0.2, tree->x + 0.2, ground - tree->trunk_height - 0.5, ground,
             tree->z, cv::Scalar(40, 60, 80));
    const double sway = tree->sway_amplitude * std::sin(2 * std::numbers::pi * tree->sway_frequency * t + tree->sway_phase);
    const double top = ground - tree->trunk_height - tree->radius;
    FillDisc(img, s, pose, cv::Vec3d(tree->x + sway, top, tree->z), tree->radius, Bgr(tree->color));
    FillDisc(img, s, pose, cv::Vec3d(tree->x + 0.5 * tree->radius + 1.4 * sway, top - 0.3 * tree->radius, tree->z - 0.1),
             0.6 * tree->radius, Bgr(tree->color) * 1.25);
  }
  const bool dusk = s.lighting == Lighting::kDusk;
  for (const ParkedVehicle& p : s.parked) {
    DrawVehicleSide(img, s, pose, p.x, p.length, p.height, p.z - p.width / 2, 1, p.color, false);
  }
  for (const Pedestrian& p : s.pedestrians) {
    if (t < p.start_time || t > p.EndTime(p.z * 1.2)) continue;
    const double x = p.start_x + p.speed * (t - p.start_time);
    const double g = s.camera_height;
    const double swing = 0.15 * std::sin(2 * std::numbers::pi * 1.8 * (t - p.start_time));
    FillFace(img, s, pose, x - 0.09 + swing, x + 0.02 + swing, g - 0.85, g, p.z, cv::Scalar(60, 50, 50));
    FillFace(img, s, pose, x - 0.02 - swing, x + 0.09 - swing, g - 0.85, g, p.z, cv::Scalar(60, 50, 50));
    FillFace(img, s, pose, x - 0.22, x + 0.22, g - 1.5, g - 0.8, p.z, cv::Scalar(40, 90, 170));
    FillDisc(img, s, pose, cv::Vec3d(x, g - 1.62, p.z), 0.12, cv::Scalar(120, 150, 200));
  }
  std::vector<const Vehicle*> moving;
  for (const Vehicle& v : s.vehicles) {
    if (t >= v.start_time && t <= v.EndTime(s.x_limit)) moving.push_back(&v);
  }
  std::sort(moving.begin(), moving.end(), [](const Vehicle* a, const Vehicle* b) { return a->lane_z > b->lane_z; });
  for (const Vehicle* v : moving) {
    const cv::Vec3d c = v->Center(t, s.camera_height);
    DrawVehicleSide(img, s, pose, c[0], v->length, v->height, v->lane_z - v->width / 2,
                    v->direction(), v->color, false);
  }
  // Lighting, then headlights at dusk, then sensor noise.
  if (s.lighting == Lighting::kOvercast) {
    cv::Mat gray, gray3;
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    cv::cvtColor(gray, gray3, cv::COLOR_GRAY2BGR);
    cv::addWeighted(img, 0.6, gray3, 0.4, -15, img);
  } else if (dusk) {
    cv::multiply(img, cv::Scalar(0.45, 0.42, 0.5), img);
    for (const Vehicle* v : moving) {
      const cv::Vec3d c = v->Center(t, s.camera_height);
      const double xf = c[0] + v->direction() * (v->length / 2 - 0.1);
      FillDisc(img, s, pose, cv::Vec3d(xf, s.camera_height - v->height * 0.4, v->lane_z - v->width / 2 - 0.05),
               0.2, cv::Scalar(180, 240, 255));
    }
  }
  cv::Mat noise(img.size(), CV_16SC3);
  cv::RNG rng(s.render_seed ^ (static_cast<uint64_t>(frame) * 0x9E3779B97F4A7C15ULL));
  rng.fill(noise, cv::RNG::NORMAL, 0, 2.5);
  cv::Mat noisy;
  img.convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(img, CV_8UC3);
  return img;
}

cv::Mat ContactSheet(const Scene& scene, const FrameRenderer& renderer,
                     const std::vector<int>& frames) {
  const int w = scene.camera.width / 2, h = scene.camera.height / 2;
  const int rows = static_cast<int>((frames.size() + 1) / 2);
  cv::Mat sheet(std::max(1, rows) * (h + 24), 2 * w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat img = renderer.Render(frames[i]);
    for (const FrameObject& o : MovingVehiclesInFrame(scene, frames[i])) {
      cv::rectangle(img, cv::Rect(static_cast<int>(o.box.x), static_cast<int>(o.box.y),
                                  static_cast<int>(o.box.w), static_cast<int>(o.box.h)),
                    cv::Scalar(0, 255, 0), 2);
      cv::putText(img, "v" + std::to_string(o.vehicle_id), cv::Point(static_cast<int>(o.box.x), std::max(12, static_cast<int>(o.box.y) - 4)),
                  cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 255, 0), 2);
    }
    cv::Mat small;
    cv::resize(img, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    const int x = static_cast<int>(i % 2) * w, y = static_cast<int>(i / 2) * (h + 24);
    small.copyTo(sheet(cv::Rect(x, y + 24, w, h)));
    cv::putText(sheet, scene.options.name + " frame " + std::to_string(frames[i]) + "  t=" +
                           std::to_string(scene.FrameTime(frames[i])).substr(0, 5) + " s",
                cv::Point(x + 6, y + 17), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  }
  return sheet;
}

}  // namespace avdet::synth
