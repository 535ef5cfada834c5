// Pinhole projection of the synthetic scene's points and boxes.
#pragma once

#include <opencv2/core.hpp>

#include <optional>

#include "avdet/core/box.h"
#include "avdet/synth/scene.h"

namespace avdet::synth {

// Pixel coordinates of world point `p`, or nullopt behind the camera.
std::optional<cv::Point2d> Project(const CameraIntrinsics& k, const Pose& pose, const cv::Vec3d& p);

// The image box of the vertical rectangle facing the camera with the given
// corners in world coordinates (x from x0 to x1, y from top to bottom, at
// depth z), clipped to the image; nullopt when nothing of it is visible.
// `visible_fraction` receives the share of the unclipped width in view.
std::optional<Box> ProjectFace(const CameraIntrinsics& k, const Pose& pose, double x0, double x1,
                               double y_top, double y_bottom, double z,
                               double* visible_fraction = nullptr);

// The image box of a moving vehicle's near side at time t.
std::optional<Box> VehicleBox(const Scene& scene, const Vehicle& v, double t,
                              double* visible_fraction = nullptr);

// Rotation from yaw (about Y), pitch (about X) and roll (about Z), radians.
cv::Matx33d RotationYawPitchRoll(double yaw, double pitch, double roll);

}  // namespace avdet::synth
