// markers.yaml: the fiducial markers a camera front end looks for, and (optionally) where they
// are. The estimator's marker residuals (estimation/camera_front_end.h) treat a marker with a
// surveyed pose as a fixed landmark (or one held by a prior of the stated sigma) and a marker
// without one as an unknown landmark, estimated and kept (marker SLAM).
//
//   color_band_library:          # optional: the coloured-band markers (§5.4.1) the detector knows,
//     markers:                   # in vision/color_band_marker.h's YAML form
//       - {id: 0, colors: RGB, band_sizes: [[0.03, 0.09], [0.03, 0.09], [0.03, 0.09]], gap: 0.03}
//   apriltag_families: [tag36h11]   # optional: AprilTag families to detect
//   apriltag_size_m: 0.08            # black-square edge of every tag [m] (with families)
//   landmarks:                   # optional: surveyed marker poses (absent: the map is unknown)
//     - family: color_band       # MarkerDetection::family
//       id: 0
//       T_w_m: {translation: [x, y, z], rotation: [qw, qx, qy, qz]}   # marker frame M in W
//       position_sigma_m: 0.0005     # 1 sigma of the survey, per axis [m]; 0: exact
//       rotation_sigma_rad: 0.002    # 1 sigma of the survey, per axis [rad]; 0: exact
//
// A dataset carries it as markers.yaml (what a user would survey or know: given to the
// estimators) and truth/markers.yaml (the simulator's true poses, for scoring).
#ifndef FREEDOG_DATASETS_MARKER_MAP_H_
#define FREEDOG_DATASETS_MARKER_MAP_H_

#include <string>
#include <vector>

#include "datasets/calibration.h"
#include "vision/color_band_marker.h"

namespace freedog {

struct MapLandmark {
  std::string family;  // "color_band", "tag36h11", ...
  int id = -1;
  StoredTransform T_w_m;
  double position_sigma_m = 0.0;
  double rotation_sigma_rad = 0.0;
};

struct MarkerMap {
  ColorBandMarkerLibrary color_band_library;  // empty: no coloured-band markers
  std::vector<std::string> apriltag_families;
  double apriltag_size_m = 0.0;
  std::vector<MapLandmark> landmarks;  // empty: the poses are unknown

  // The surveyed landmark (family, id), or nullptr.
  const MapLandmark* Find(const std::string& family, int id) const {
    for (const MapLandmark& l : landmarks) {
      if (l.family == family && l.id == id) return &l;
    }
    return nullptr;
  }
};

// Reads/writes the YAML above. Malformed input (unknown keys, wrong types, non-finite
// numbers, non-unit quaternions, negative sigmas, a duplicate (family, id), an invalid
// library) throws DatasetError naming `display_name`, the line and the field. Writing is
// atomic (datasets/atomic_file.h) and throws DatasetError on I/O failure.
MarkerMap ReadMarkerMapYaml(const std::string& path, const std::string& display_name = "markers.yaml",
                            double quaternion_norm_tolerance = 1e-3);
void WriteMarkerMapYaml(const MarkerMap& map, const std::string& path,
                        const std::string& display_name = "markers.yaml");

}  // namespace freedog

#endif  // FREEDOG_DATASETS_MARKER_MAP_H_
