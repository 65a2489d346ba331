#ifndef FREEDOG_DATASETS_SIM_TERRAIN_H_
#define FREEDOG_DATASETS_SIM_TERRAIN_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/sim/mjcf_builder.h"

namespace freedog {

// The ground the robot walks on, besides the flat floor of friction MjcfOptions::friction:
//   "flat"      nothing else;
//   "slippery"  low-friction mats (a thin sheet, 1 mm, of friction mu 0.1-0.2) under about a
//               third of the straight walk's footholds: the slip of §4.1.2 that no leg
//               measurement sees, for the slip detector and the fused estimator's foothold
//               release;
//   "rough"     a height field of smooth bumps (+-1.5 cm, about 10 cm wavelength), which
//               breaks the flat-ground assumption of odometry II (§4.2's plane fit). The host
//               knows the terrain (the Learning Locomotion terrain boards were scanned), so
//               the crawl plans its footholds and body height on it.
// Deterministic per seed (RandomStream "terrain").
struct TerrainOptions {
  std::string kind = "flat";
  // Slippery mats.
  double slippery_friction = 0.15;      // sliding friction of the mats
  double slippery_min_length_m = 0.10;  // mat length along the walk: uniform in [min, max]
  double slippery_max_length_m = 0.20;
  double slippery_min_gap_m = 0.15;     // grippy floor between mats: uniform in [min, max]; with
  double slippery_max_gap_m = 0.35;     // the lengths above, a third of the footholds (20 seeds)
  double slippery_half_width_m = 0.04;  // across a side's foot track (the feet are 12 cm apart)
  double slippery_thickness_m = 0.001;
  // Rough ground: h(x, y) = amplitude * (sum of three plane waves of the wavelength, random
  // directions and phases) / 3, so |h| <= amplitude.
  double rough_amplitude_m = 0.015;
  double rough_wavelength_m = 0.10;
  double rough_cell_m = 0.01;        // height-field resolution (MuJoCo interpolates linearly)
  double rough_half_extent_m = 1.5;  // the field covers [-e, e]^2 around the origin

  bool IsValid(std::string* error) const;
};

// A slippery mat: an axis-aligned rectangle on the ground.
struct SlipperyMat {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_size = Eigen::Vector2d::Zero();
  double friction = 0.15;
};

class Terrain {
 public:
  // foot_tracks_y: the lateral positions of the walk's foot tracks (mats lie on them);
  // start_x, end_x: the range of the walk's footholds along x (mats start after the
  // initial stance's front feet).
  Terrain(const TerrainOptions& options, const std::vector<double>& foot_tracks_y, double start_x,
          double end_x, uint64_t seed);

  const TerrainOptions& options() const { return options_; }
  bool flat() const { return options_.kind == "flat"; }
  bool rough() const { return options_.kind == "rough"; }
  const std::vector<SlipperyMat>& mats() const { return mats_; }
  // Height of the walking surface at (x, y) [m] (mats included).
  double Height(const Eigen::Vector2d& p_xy) const;
  // Gradient of the rough height field at (x, y).
  Eigen::Vector2d Gradient(const Eigen::Vector2d& p_xy) const;
  // Centre height of a sphere of radius r resting on the surface above (x, y) (tangent to
  // the local plane): Height + r sqrt(1 + |grad|^2).
  double SphereCentreHeight(const Eigen::Vector2d& p_xy, double radius) const;
  // Foothold selection on rough ground: the point within `radius` of p (5 mm grid) where the
  // surface is flattest (smallest |grad|), preferring points nearer p among equals; p itself
  // on other ground. A foot set on a 40-degree flank slides off (friction 0.8 holds up to
  // 39 degrees), as a host with a terrain map would avoid.
  Eigen::Vector2d FlattestNear(const Eigen::Vector2d& p_xy, double radius) const;
  // Fraction of the given footholds that lie on a mat.
  double MatCoverage(const std::vector<Eigen::Vector2d>& footholds) const;

  // The MJCF of the ground beyond the floor plane: <asset> content and <worldbody> geoms
  // (contype 1, conaffinity 2 as the floor; mats with priority 2 so their friction decides
  // a foot's contact). Empty for flat ground.
  std::string MjcfAssets() const;
  std::string MjcfGeoms(const MjcfOptions& options) const;
  // The rough field's samples, row-major (nrow x ncol, y rows, x columns), normalised to
  // [0, 1] as MuJoCo's hfield_data holds them; empty for other kinds.
  std::vector<float> HeightFieldData() const;
  int hfield_rows() const { return hfield_n_; }
  int hfield_cols() const { return hfield_n_; }

 private:
  double RoughHeight(const Eigen::Vector2d& p_xy) const;

  TerrainOptions options_;
  std::vector<SlipperyMat> mats_;
  Eigen::Vector2d wave_k_[3];  // wave vectors [rad/m]
  double wave_phase_[3] = {0.0, 0.0, 0.0};
  int hfield_n_ = 0;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_TERRAIN_H_
