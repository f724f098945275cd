#pragma once
// The configuration of a whole run: every component's options in one tree, readable from a
// YAML file (--config), overridable with --set key=value, and written as config.yaml next
// to every output.

#include "mgso/densify/keyframe_densifier.h"
#include "mgso/io/dataset_options.h"
#include "mgso/odometry/odometry.h"
#include "mgso/util/options.h"

namespace mgso::system {

struct SystemConfig {
  io::DatasetOptions dataset;
  odometry::OdometryOptions odometry;
  densify::PointCloudOptions points;  // the MGSO point cloud (mode, extra, delaunay)
  // Start and end (exclusive, −1: all) of the frames to process, and the step between them.
  int first_frame = 0;
  int last_frame = -1;
  int frame_step = 1;

  template <class V>
  void VisitFields(V&& v) {
    v("first_frame", first_frame);
    v("last_frame", last_frame);
    v("frame_step", frame_step);
    v("dataset", dataset);
    v("odometry", odometry);
    v("points", points);
  }
  void Validate() const;
};

}  // namespace mgso::system
