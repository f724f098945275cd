#pragma once
// Replica as NICE-SLAM renders it (and as mgso synth writes it):
//   results/frame%06d.jpg (or .png)  colour frames, numbered from 0 without gaps
//   results/depth%06d.png            16-bit depth, 6553.5 per metre, optional
//   traj.txt                         per frame a row-major 4×4 world_from_cam (OpenCV axes),
//                                    16 numbers per line
// Frame i is at i / fps seconds (30 Hz unless DatasetOptions::fps says otherwise).

#include <filesystem>
#include <memory>

#include "mgso/camera/camera_file.h"
#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"

namespace mgso::io {

inline constexpr double kReplicaDepthScale = 6553.5;
inline constexpr double kReplicaFps = 30.0;

// NICE-SLAM's Replica camera: pinhole fx = fy = 600, cx = 599.5, cy = 339.5 at 1200×680,
// passed through.
CameraCalibration ReplicaDefaultCalibration();

// The calibration is options.calibration, else camera.txt in the folder, else the default.
// traj.txt must have at least one pose per frame (pose i is frame i's).
std::unique_ptr<Dataset> OpenReplicaDataset(const std::filesystem::path& folder,
                                            const DatasetOptions& options);

}  // namespace mgso::io
