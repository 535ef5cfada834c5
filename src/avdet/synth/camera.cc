#include "avdet/synth/camera.h"

#include <algorithm>
#include <cmath>

namespace avdet::synth {

cv::Matx33d RotationYawPitchRoll(double yaw, double pitch, double roll) {
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cr = std::cos(roll), sr = std::sin(roll);
  const cv::Matx33d ry(cy, 0, sy, 0, 1, 0, -sy, 0, cy);
  const cv::Matx33d rx(1, 0, 0, 0, cp, -sp, 0, sp, cp);
  const cv::Matx33d rz(cr, -sr, 0, sr, cr, 0, 0, 0, 1);
  return ry * rx * rz;
}

std::optional<cv::Point2d> Project(const CameraIntrinsics& k, const Pose& pose, const cv::Vec3d& p) {
  const cv::Vec3d c = pose.rotation.t() * (p - pose.position);
  if (c[2] <= 0.1) return std::nullopt;
  return cv::Point2d(k.focal * c[0] / c[2] + k.cx, k.focal * c[1] / c[2] + k.cy);
}

std::optional<Box> ProjectFace(const CameraIntrinsics& k, const Pose& pose, double x0, double x1,
                               double y_top, double y_bottom, double z, double* visible_fraction) {
  double min_x = 1e18, max_x = -1e18, min_y = 1e18, max_y = -1e18;
  for (double x : {x0, x1}) {
    for (double y : {y_top, y_bottom}) {
      const auto q = Project(k, pose, cv::Vec3d(x, y, z));
      if (!q) return std::nullopt;
      min_x = std::min(min_x, q->x);
      max_x = std::max(max_x, q->x);
      min_y = std::min(min_y, q->y);
      max_y = std::max(max_y, q->y);
    }
  }
  const double cx0 = std::clamp(min_x, 0.0, static_cast<double>(k.width));
  const double cx1 = std::clamp(max_x, 0.0, static_cast<double>(k.width));
  const double cy0 = std::clamp(min_y, 0.0, static_cast<double>(k.height));
  const double cy1 = std::clamp(max_y, 0.0, static_cast<double>(k.height));
  if (cx1 <= cx0 || cy1 <= cy0) return std::nullopt;
  if (visible_fraction) *visible_fraction = (cx1 - cx0) / (max_x - min_x);
  return Box::FromCorners(cx0, cy0, cx1, cy1);
}

std::optional<Box> VehicleBox(const Scene& scene, const Vehicle& v, double t,
                              double* visible_fraction) {
  const cv::Vec3d c = v.Center(t, scene.camera_height);
  return ProjectFace(scene.camera, scene.PoseAt(t), c[0] - v.length / 2, c[0] + v.length / 2,
                     scene.camera_height - v.height, scene.camera_height, v.lane_z - v.width / 2,
                     visible_fraction);
}

}  // namespace avdet::synth
