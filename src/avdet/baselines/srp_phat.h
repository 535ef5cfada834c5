// The audio-only baseline `srp-phat`, the audio counterpart of frame
// differencing: for each test image, the steered response power of the
// array's snippet around the image's time (audio/srp_phat.h, run by
// pipelines/baseline.h), its peaks mapped to image columns through the
// pinhole camera, each peak a box over the road's image band.
//
// What this file holds: the parameters, the array's geometry (from the
// synthetic dataset's scene.json or a calibration file, docs/formats.md)
// and the steered power's peaks as boxes.
//
// Boxes (SrpPhatBoxes): the local maxima of the steered power over the
// circle of azimuths (a strict maximum over its neighbours `peak_width`
// degrees either side) at least `threshold` and at least `relative` times
// the highest power on the circle (a loud source's sidelobes are not
// sources; one behind the camera peaks there), in front of the camera
// (|azimuth| < 90) and projecting inside the image, strongest first, at
// most `max_peaks`, each at least a box width in columns from every
// stronger one kept. A peak's azimuth is refined by the parabola through
// it and its two neighbours; its column is u = cx + focal * tan(azimuth).
// With the road's geometry (camera height above the road and the lanes'
// depths: scene.json always, a calibration file when it has "road"), the
// box spans the rows from the top of a vehicle `vehicle_height` high at
// the nearest lane's depth down to the road surface there, and is
// focal * vehicle_length / depth wide at the lanes' mean depth (the
// array cannot tell the lanes apart); without it, rows band_top to band_bottom of the image height and
// box_width of its width. Score: the peak's steered power, in (0, 1].
#pragma once

#include <opencv2/core.hpp>

#include <span>
#include <string>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/core/parameters.h"

namespace avdet::baselines {

struct SrpPhatOptions {
  // A calibration file (docs/formats.md, "Microphone array"); empty: each
  // scene's train/<scene>/scene.json.
  std::string array;
  double window = 0.2;   // seconds of audio per image, centred on its time plus `delay`
  // Seconds after the image's time at which its sound arrives: the sound
  // of a vehicle 26 m away (the synthetic lanes) reaches the array 0.076 s
  // after it was emitted.
  double delay = 0.075;
  int fft = 1024;           // samples per frame of the cross-spectra (Hann, hop fft / 2)
  double min_hz = 200;      // band of the phase transform
  double max_hz = 6000;
  int interpolation = 16;   // zero-padding of the correlation
  double azimuth_step = 0.25;  // degrees between candidate azimuths
  double speed_of_sound = 343;  // m/s
  double threshold = 0.1;   // the least steered power a peak needs to become a box
  double relative = 0.5;    // the least share of the snippet's highest power (anywhere) a peak needs
  double peak_width = 3;    // degrees either side a peak must exceed
  int max_peaks = 2;        // boxes per image at most
  // Box sizes with the road's geometry (metres).
  double vehicle_length = 5.5;
  double vehicle_height = 2.0;
  // Without it (shares of the image's height and width).
  double band_top = 0.45;
  double band_bottom = 0.6;
  double box_width = 0.12;

  // Every numeric field above, for --set and `avdet tune` (core/parameters.h).
  static std::span<const Parameter<SrpPhatOptions>> ParameterTable();
  // The table's ranges, min_hz < max_hz, band_top < band_bottom.
  bool IsValid(std::string* error) const;
};

// The geometry SRP-PHAT needs: where the microphones are, the camera that
// maps azimuths to columns, and the road when it is known.
struct ArrayGeometry {
  std::string path;                    // the file it was read from
  std::vector<cv::Vec3d> microphones;  // camera coordinates (m): X right, Y down, Z forward; channel order
  double focal = 0, cx = 0, cy = 0;    // pixels
  int width = 0, height = 0;           // the image size the intrinsics are for
  bool has_road = false;
  double camera_height = 0;            // above the road surface (m)
  std::vector<double> lane_depths;     // lane centres' depths (m), positive
};

// The most microphones an array file may list.
inline constexpr int kMaxArrayMicrophones = 256;

// Reads a scene.json of the synthetic dataset or a calibration file (both
// in docs/formats.md); throws InputError naming the file and the JSON path
// for a missing or malformed member, fewer than two microphones, two at
// one place, or a camera without a positive focal length and image size.
ArrayGeometry ReadArrayGeometry(const std::string& path);

// The boxes of one image's steered power (`azimuth` in degrees, `power`
// parallel to it, as audio/srp_phat.h gives them).
std::vector<Detection> SrpPhatBoxes(const std::vector<double>& azimuth, const std::vector<double>& power,
                                    const ArrayGeometry& geometry, const SrpPhatOptions& options);

// The image column an azimuth (degrees, |azimuth| < 90) projects to.
double AzimuthColumn(double azimuth, const ArrayGeometry& geometry);

// The refined azimuth of the peak at index `at` (the parabola through it
// and its neighbours on the circle).
double RefinedPeakAzimuth(const std::vector<double>& azimuth, const std::vector<double>& power, size_t at);

}  // namespace avdet::baselines
