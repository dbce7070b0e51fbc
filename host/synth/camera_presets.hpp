// The depth-camera presets and the whole-head laser preset (make_preset's kinect, kinect2,
// realsense and gavabdb-head). Internal to the synth module; docs/sensors.md describes them.
#pragma once

#include "synth/dataset.hpp"

namespace mpuface::synth {

Preset kinect_preset();
Preset kinect2_preset();
Preset realsense_preset();
Preset gavabdb_head_preset(Preset gavabdb);

}  // namespace mpuface::synth
