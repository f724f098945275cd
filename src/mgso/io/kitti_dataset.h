#pragma once
// The KITTI odometry layout (www.cvlibs.net/datasets/kitti/eval_odometry.php), one sequence
// folder such as sequences/00/:
//   image_0/ .. image_3/   rectified images of cameras 0-3 (0/1 left/right gray, 2/3 left/right
//                          colour), in file-name order. The reader takes image_2/, else
//                          image_0/, else image_3/, else image_1/ (a left camera first,
//                          colour first), call it camera k.
//   calib.txt              "Pk: 12 numbers" (k = 0..3), the 3x4 row-major projection matrix
//                          Pk = K [I | tk] of rectified camera k, or bare lines of 12 numbers
//                          (line k is Pk). Other labelled lines ("Tr: ...") are ignored.
//                          Camera k is the pinhole fx = Pk(0,0), fy = Pk(1,1), cx = Pk(0,2),
//                          cy = Pk(1,2) at the size of the first image, passed through
//                          undistorted (the images are rectified already).
//   times.txt              one timestamp in seconds per image, optional; without it frame i
//                          is at i / fps (10 Hz, KITTI's rate, unless options.fps is set).
//   poses.txt              ground truth, optional (the public training sequences 00-10
//                          ship it under poses/NN.txt; copy or link it into the folder): one
//                          3x4 row-major [R | t] per image, world_from_cam0 with the world
//                          being camera 0 at frame 0. It is converted to camera k:
//                          cam_k_from_cam0 = [I | tk], so world_from_camk =
//                          world_from_cam0 * [I | -tk].
// options.calibration (a DSO camera.txt), else a camera.txt in the folder, replaces
// calib.txt's intrinsics (as for the other folder formats); calib.txt is then read only for
// tk when poses.txt must be converted. options.ground_truth (TUM or EuRoC)
// replaces poses.txt and is associated by timestamp.

#include <filesystem>
#include <memory>

#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"

namespace mgso::io {

inline constexpr double kKittiDefaultFps = 10.0;

// Throws InputError naming the file (and line) for a missing calib.txt (without an override),
// a malformed calib.txt, times.txt or poses.txt, a missing Pk, or counts that do not match
// the images.
std::unique_ptr<Dataset> OpenKittiDataset(const std::filesystem::path& folder,
                                          const DatasetOptions& options);

// True when `folder` holds calib.txt and one of image_0/ .. image_3/ (for format detection).
bool LooksLikeKittiFolder(const std::filesystem::path& folder);

}  // namespace mgso::io
