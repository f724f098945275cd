#pragma once
// DSO's camera.txt: the input camera and the undistorted output it is rectified to.
//
//   line 1  model: "Pinhole fx fy cx cy 0", "FOV fx fy cx cy ω", "RadTan fx fy cx cy k1 k2 p1 p2",
//           "EquiDistant fx fy cx cy k1 k2 k3 k4" (= "KannalaBrandt ..."); without a name,
//           8 numbers are RadTan and 5 are Pinhole if ω = 0, FOV otherwise. MGSO also reads
//           "RadTan ... p2 k3" (9 numbers, OpenCV's k3). Names are case-insensitive.
//   line 2  "in_w in_h"
//   line 3  "crop", "none", or output intrinsics "fx fy cx cy 0" ("full" is not supported)
//   line 4  "out_w out_h"
//
// Intrinsics with cx < 1 and cy < 1 are relative to the image size (line 1: the input size,
// line 3: the output size): K = (fx·w, fy·h, cx·w − 0.5, cy·h − 0.5), the −0.5 moving the
// origin from the image corner to the first pixel's centre.

#include <string>

#include "mgso/camera/camera_models.h"
#include "mgso/camera/undistorter.h"

namespace mgso {

struct CameraCalibration {
  Camera input;
  UndistortSpec output;
};

// Throws InputError(path, line, "what is wrong, and what was expected") for any malformed
// line, InputError(path, "cannot be opened") for an unreadable file. The result is validated:
// positive sizes and focal lengths, ω in [0, π), 'none' with equal input and output sizes.
CameraCalibration ReadDsoCameraFile(const std::string& path);

// Writes calibration in the format ReadDsoCameraFile reads, with the shortest decimal forms
// that read back exactly. Line 1 holds absolute intrinsics and line 3 relative ones, which
// is what DSO itself reads there (DSO always treats line 3 as relative); either switches to
// the other form when the first would be read back ambiguously. A RadTan with k3 ≠ 0 is
// written with 9 numbers, which DSO cannot read. Throws InputError if the file cannot be
// written.
void WriteDsoCameraFile(const std::string& path, const CameraCalibration& calibration);

}  // namespace mgso
