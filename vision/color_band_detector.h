// Detector of the coloured-band markers of §5.4.1 (color_band_marker.h), following the
// thesis' pipeline step by step, with changes where the thesis reports weaknesses (colour
// thresholds under changing light) or where sub-pixel corners need more than its whole-pixel
// Hough lines and corner search; each change is named in its step:
//
//  1. Conservative colour seeds. A pixel seeds colour c when its c channel exceeds both other
//     channels by a factor (`seed_min_ratio`), its saturation (max - min) / max passes a gate
//     and its brightness is above a floor. Channel ratios are chromaticity: invariant to
//     exposure and gain (all channels scale together), and a white-balance error of +-g per
//     channel changes them by at most (1 + g) / (1 - g), so with the default ratio 1.8 a white
//     or grey surface under a white-balance error up to +-28 % never seeds, while printed
//     primaries (ratios 2.5-5) still do under +-15 %. RGB-distance thresholds, which the
//     thesis found fragile, are not used for seeding. HSV hue bands would work too but need
//     the same saturation gate and a division per pixel.
//  2. Isolated seeds (fewer than `min_seed_neighbors` of their 8 neighbours seeded with the
//     same colour) are dropped.
//  3. Seeded region growing with union-find, exactly as §5.4.1 steps 1-3: all seeds in one
//     queue, each its own set; a popped pixel adds unlabelled 4-neighbours "near enough" to
//     the colour of the seed that started its blob, and unites its set with neighbouring
//     sets of the same colour. Near enough is measured in chromaticity rather than the
//     thesis' RGB distance (see `grow_max_chromaticity_distance`), and the pixel's dominant
//     channel must still be c, so growth stops at the light backing.
//  4. Blob filters: at least `min_blob_pixels` pixels, at most 1/k of the image.
//  5. Grouping: chains of k blobs, each link between blobs of similar area (`max_area_ratio`)
//     whose centroids are close relative to their size, with consistent direction and
//     spacing ("the k blobs nearest in size and proximity"); the colour order read along the
//     chain (either way) must be in the library. Several markers per image: chains are taken
//     best first, blobs used once.
//  6. Rectangle corners: the largest-area quadrilateral on the convex hull of the blob's edge
//     pixels (pixels with a 4-neighbour outside the blob), then a line fitted to the edge
//     pixels along each of its sides (a robust line fit to the blob boundary), gives initial
//     corners; each side is then
//     re-located to sub-pixel accuracy by the intensity-gradient peak along its normal at
//     regularly spaced samples, a straight line is fitted to those samples (in undistorted
//     normalised coordinates when the camera is known, so the lens' curvature of straight
//     edges does not bias the fit) and neighbouring lines are intersected. This replaces the
//     thesis' Hough transform (whose resolution is a pixel or more); the thesis' "largest
//     minimum eigenvalue of the gradient covariance" search is available as an option
//     (`min_eigen_refinement`), but is pixel-accurate only and is off by default.
//  7. Consistent order: corners of every band in the marker-frame order of
//     color_band_marker.h, band after band; the whole set must fit a plane-to-image
//     homography within `max_homography_rms_px` (a coherent planar marker) or is rejected.
//     Finally (`joint_refinement`) all corners are re-estimated together from the edge
//     samples of every band side through one homography (the thesis matched corners of
//     adjacent blobs; the known planar geometry allows more). A marker whose bands are cut
//     by an occluding edge is rejected because that side does not look out on the backing.
#ifndef FREEDOG_VISION_COLOR_BAND_DETECTOR_H_
#define FREEDOG_VISION_COLOR_BAND_DETECTOR_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vision/camera_model.h"
#include "vision/color_band_marker.h"
#include "vision/marker_detection.h"

namespace freedog {

struct ColorBandDetectorOptions {
  // Seeding (step 1). The dominant channel must exceed each other channel by this factor.
  // Lower it (1.5) for washed-out prints; raise it (2.2) if saturated clutter seeds.
  double seed_min_ratio = 1.8;
  // Saturation gate (max - min) / max; a second guard for when seed_min_ratio is lowered.
  double seed_min_saturation = 0.35;
  // Brightness floor on the dominant channel [8-bit levels]: below it sensor noise makes the
  // ratios meaningless.
  int seed_min_value = 30;
  // Step 2: a seed needs at least this many of its 8 neighbours seeded with its colour.
  int min_seed_neighbors = 3;
  // Step 3: growth limit, Euclidean distance in chromaticity (b, g, r) / (b + g + r) to the
  // colour of the blob's seed, and the minimal dominance ratio a grown pixel must keep. The
  // thesis' RGB distance is not scale-invariant: in dim light a grey backing lies within any
  // fixed RGB distance of a dark red, and the blob leaks into it.
  // The ratio must stay above what a white or grey surface reaches under the worst expected
  // white-balance error ((1 + 0.15) / (1 - 0.15) = 1.35 for +-15 %): anti-aliased edge pixels
  // seed with mixed chromaticities close to an off-white backing, and would flood it.
  double grow_max_chromaticity_distance = 0.15;
  double grow_min_ratio = 1.5;
  // Step 4.
  int min_blob_pixels = 10;
  // Step 5: neighbouring bands differ in area by at most this factor, and their centroids are
  // at most `max_link_distance` times the square root of the larger area apart.
  double max_area_ratio = 4.0;
  double max_link_distance = 2.5;
  // Successive links of a chain: angle between them at most this [rad], length ratio within
  // [1 / max_link_length_ratio, max_link_length_ratio].
  double max_link_angle = 0.35;
  double max_link_length_ratio = 2.0;
  // Step 6: half-length of the intensity profile searched across each side [px], for the
  // first pass (from the hull) and the following ones (from refined corners).
  double edge_search_px = 4.0;
  double edge_refine_search_px = 1.5;
  // Samples closer than this to a corner [px] are skipped (plus 10 % of the side length).
  double corner_margin_px = 1.5;
  // Minimal intensity step across an edge (sum of B, G, R) for a sample to count.
  double edge_min_contrast = 40.0;
  // At most this many samples per side (evenly spread, one per pixel of side for the
  // per-band fits, two for the marker-wide one).
  int max_edge_samples = 64;
  // Per-band fits need this many samples per side (2: the marker-wide refinement of step 7
  // averages the short sides of thin, foreshortened bands anyway).
  int min_edge_samples = 2;
  // Fitting passes of step 6 (the first from the hull, the others from refined corners).
  int refinement_passes = 2;
  // Thesis-style pixel search for the largest minimum eigenvalue of the gradient covariance
  // around each corner (cv::cornerMinEigenVal, `min_eigen_window_px` half-size). Off: the line
  // intersection is already sub-pixel.
  bool min_eigen_refinement = false;
  int min_eigen_window_px = 2;
  // Step 7: coherence of the whole marker [px], checked on the per-band corners.
  double max_homography_rms_px = 0.8;
  // Then re-estimate all corners together: the plane-to-image homography that best fits the
  // edge samples of every band side (the marker is printed flat and its geometry is known),
  // which averages the few samples of short sides over the whole marker.
  bool joint_refinement = true;
  // Occlusion guard: the median intensity just outside every band side must be at least
  // this share of the brightest side's (all sides look out on the same backing).
  double min_backing_ratio = 0.7;

  bool IsValid(std::string* error) const;
};

// One colour blob of step 4 (for inspection and tests).
struct ColorBlob {
  BandColor color = BandColor::kRed;
  int area = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // [px]
};

class ColorBandDetector : public MarkerDetector {
 public:
  // Throws std::invalid_argument for invalid options, library or camera. Without a camera,
  // lines are fitted in pixels (fine for low-distortion lenses).
  ColorBandDetector(ColorBandMarkerLibrary library, const ColorBandDetectorOptions& options = {},
                    std::optional<PinholeRadtand> camera = std::nullopt);

  // CV_8UC3 BGR only (the colours are the code).
  std::vector<MarkerDetection> Detect(const cv::Mat& image) const override;
  std::string family() const override { return "color_band"; }

  // Steps 1-4 alone.
  std::vector<ColorBlob> FindBlobs(const cv::Mat& image) const;

  const ColorBandMarkerLibrary& library() const { return library_; }
  const ColorBandDetectorOptions& options() const { return options_; }

 private:
  ColorBandMarkerLibrary library_;
  ColorBandDetectorOptions options_;
  std::optional<PinholeRadtand> camera_;
};

}  // namespace freedog

#endif  // FREEDOG_VISION_COLOR_BAND_DETECTOR_H_
