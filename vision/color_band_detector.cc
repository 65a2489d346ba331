#include "vision/color_band_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace freedog {

bool ColorBandDetectorOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "ColorBandDetectorOptions: " + what;
    return false;
  };
  if (!(seed_min_ratio > 1.0)) return fail("seed_min_ratio must be > 1");
  if (!(seed_min_saturation >= 0.0 && seed_min_saturation < 1.0)) return fail("seed_min_saturation must be in [0, 1)");
  if (seed_min_value < 0 || seed_min_value > 255) return fail("seed_min_value must be in [0, 255]");
  if (min_seed_neighbors < 0 || min_seed_neighbors > 8) return fail("min_seed_neighbors must be in [0, 8]");
  if (!(grow_max_chromaticity_distance >= 0.0) || !(grow_min_ratio >= 1.0)) {
    return fail("grow_max_chromaticity_distance must be >= 0 and grow_min_ratio >= 1");
  }
  if (min_blob_pixels < 1) return fail("min_blob_pixels must be positive");
  if (!(max_area_ratio >= 1.0) || !(max_link_distance > 0.0) || !(max_link_angle >= 0.0) ||
      !(max_link_length_ratio >= 1.0)) {
    return fail("grouping limits must be positive (ratios >= 1)");
  }
  if (!(edge_search_px >= 1.0) || !(edge_refine_search_px >= 1.0) || !(corner_margin_px >= 0.0) ||
      !(edge_min_contrast >= 0.0)) {
    return fail("edge search lengths must be >= 1 px, margins and contrast >= 0");
  }
  if (min_edge_samples < 2 || max_edge_samples < min_edge_samples) {
    return fail("need 2 <= min_edge_samples <= max_edge_samples");
  }
  if (refinement_passes < 1 || refinement_passes > 10) return fail("refinement_passes must be in [1, 10]");
  if (min_eigen_window_px < 1) return fail("min_eigen_window_px must be positive");
  if (!(max_homography_rms_px > 0.0)) return fail("max_homography_rms_px must be positive");
  if (!(min_backing_ratio >= 0.0 && min_backing_ratio <= 1.0)) return fail("min_backing_ratio must be in [0, 1]");
  return true;
}

ColorBandDetector::ColorBandDetector(ColorBandMarkerLibrary library, const ColorBandDetectorOptions& options,
                                     std::optional<PinholeRadtand> camera)
    : library_(std::move(library)), options_(options), camera_(std::move(camera)) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  if (!library_.IsValid(&error)) throw std::invalid_argument(error);
  if (camera_ && !freedog::IsValid(*camera_, &error)) throw std::invalid_argument("ColorBandDetector: " + error);
}

namespace {

constexpr uint8_t kNone = 0xff;

void CheckImage(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("ColorBandDetector: empty image (unreadable file?)");
  if (image.type() != CV_8UC3) {
    throw std::invalid_argument("ColorBandDetector: expected an 8-bit BGR image (CV_8UC3), got type " +
                                std::to_string(image.type()) + " with " + std::to_string(image.channels()) +
                                " channel(s)");
  }
}

int Find(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];  // path halving
    x = parent[x];
  }
  return x;
}

// Blob with its pixels (indices into the image), after steps 1-4.
struct BlobData {
  ColorBlob blob;
  std::vector<int> pixels;
};

// Steps 1-4 of the header. `blob_of_pixel` (optional) receives, per pixel, the blob index
// or -1.
std::vector<BlobData> SegmentBlobs(const cv::Mat& image, const ColorBandDetectorOptions& o, int max_blob_pixels,
                                   std::vector<int>* blob_of_pixel) {
  const int w = image.cols, h = image.rows, n = w * h;
  // Integer forms of the ratio tests: x * 256 >= ratio256 * y.
  const int ratio256 = static_cast<int>(std::ceil(o.seed_min_ratio * 256.0));
  const int sat256 = static_cast<int>(std::ceil(o.seed_min_saturation * 256.0));
  const int min_value = o.seed_min_value;
  std::vector<uint8_t> cls(static_cast<size_t>(n), kNone);
  std::vector<int> seeds;
  seeds.reserve(4096);
  for (int v = 0; v < h; ++v) {
    const uint8_t* row = image.ptr<uint8_t>(v);
    uint8_t* crow = &cls[static_cast<size_t>(v) * w];
    for (int u = 0; u < w; ++u) {
      const int b = row[3 * u], g = row[3 * u + 1], r = row[3 * u + 2];
      int mx, mo, mn, c;
      if (r >= g && r >= b) {
        mx = r, mo = std::max(g, b), mn = std::min(g, b), c = 0;
      } else if (g >= b) {
        mx = g, mo = std::max(r, b), mn = std::min(r, b), c = 1;
      } else {
        mx = b, mo = std::max(r, g), mn = std::min(r, g), c = 2;
      }
      if (mx < min_value || mx * 256 < ratio256 * mo || (mx - mn) * 256 < sat256 * mx) continue;
      crow[u] = static_cast<uint8_t>(c);
      seeds.push_back(v * w + u);
    }
  }
  // Step 2: isolated-seed removal (counted on the unmodified seed image).
  std::vector<int> kept;
  kept.reserve(seeds.size());
  for (int p : seeds) {
    const int u = p % w, v = p / w;
    if (u == 0 || v == 0 || u == w - 1 || v == h - 1) continue;
    const uint8_t c = cls[p];
    const int count = (cls[p - w - 1] == c) + (cls[p - w] == c) + (cls[p - w + 1] == c) + (cls[p - 1] == c) +
                      (cls[p + 1] == c) + (cls[p + w - 1] == c) + (cls[p + w] == c) + (cls[p + w + 1] == c);
    if (count >= o.min_seed_neighbors) kept.push_back(p);
  }
  for (int p : seeds) cls[p] = kNone;
  // Re-mark the kept seeds with their colour (recomputed from the image: cheap and exact).
  // Chromaticity (b, g, r) / (b + g + r) of every kept seed.
  std::vector<Eigen::Vector3f> seed_chroma(kept.size());
  std::vector<int> label(static_cast<size_t>(n), -1);  // set (seed index) of every labelled pixel
  for (size_t i = 0; i < kept.size(); ++i) {
    const int p = kept[i];
    const cv::Vec3b px = image.at<cv::Vec3b>(p / w, p % w);
    const int b = px[0], g = px[1], r = px[2];
    seed_chroma[i] = Eigen::Vector3f(b, g, r) / static_cast<float>(b + g + r);
    cls[p] = static_cast<uint8_t>((r >= g && r >= b) ? 0 : (g >= b ? 1 : 2));
    label[p] = static_cast<int>(i);
  }
  // Step 3: seeded region growing with union-find.
  std::vector<int> parent(kept.size());
  for (size_t i = 0; i < kept.size(); ++i) parent[i] = static_cast<int>(i);
  std::vector<int> queue = kept;
  queue.reserve(kept.size() * 2 + 16);
  const float d2max = static_cast<float>(o.grow_max_chromaticity_distance * o.grow_max_chromaticity_distance);
  const int grow256 = static_cast<int>(std::ceil(o.grow_min_ratio * 256.0));
  for (size_t head = 0; head < queue.size(); ++head) {
    const int p = queue[head];
    const int set = label[p];
    const uint8_t c = cls[p];
    const Eigen::Vector3f& sc = seed_chroma[set];
    const int u = p % w, v = p / w;
    const int neighbours[4] = {u > 0 ? p - 1 : -1, u < w - 1 ? p + 1 : -1, v > 0 ? p - w : -1, v < h - 1 ? p + w : -1};
    for (int q : neighbours) {
      if (q < 0) continue;
      if (label[q] < 0) {
        const uint8_t* px = image.ptr<uint8_t>(0) + static_cast<size_t>(q / w) * image.step + 3 * (q % w);
        const int sum = px[0] + px[1] + px[2];
        if (sum == 0) continue;
        const float inv = 1.0f / static_cast<float>(sum);
        const float db = px[0] * inv - sc[0], dg = px[1] * inv - sc[1], dr = px[2] * inv - sc[2];
        if (db * db + dg * dg + dr * dr > d2max) continue;
        // Channel index of colour c (R, G, B = 0, 1, 2) in BGR order is 2 - c.
        const int own = px[2 - c];
        int other = 0;
        for (int k = 0; k < 3; ++k) {
          if (k != 2 - c) other = std::max<int>(other, px[k]);
        }
        if (own * 256 < grow256 * other) continue;
        label[q] = set;
        cls[q] = c;
        queue.push_back(q);
      } else if (cls[q] == c) {
        const int a = Find(parent, set), b = Find(parent, label[q]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  // Step 4: blobs and their filters.
  std::vector<int> root_blob(kept.size(), -1);
  std::vector<int> root_area(kept.size(), 0);
  for (int p : queue) ++root_area[Find(parent, label[p])];
  std::vector<BlobData> blobs;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (parent[i] != static_cast<int>(i)) continue;
    if (root_area[i] < o.min_blob_pixels || root_area[i] > max_blob_pixels) continue;
    root_blob[i] = static_cast<int>(blobs.size());
    BlobData b;
    b.blob.color = static_cast<BandColor>(cls[kept[i]]);
    b.pixels.reserve(root_area[i]);
    blobs.push_back(std::move(b));
  }
  // The label image becomes the blob image in place (unlabelled pixels are already -1).
  for (int p : queue) {
    const int b = root_blob[Find(parent, label[p])];
    label[p] = b;
    if (b >= 0) blobs[b].pixels.push_back(p);
  }
  if (blob_of_pixel) *blob_of_pixel = std::move(label);
  for (BlobData& b : blobs) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int p : b.pixels) sum += Eigen::Vector2d(p % w, p / w);
    b.blob.area = static_cast<int>(b.pixels.size());
    b.blob.centroid = sum / b.blob.area;
  }
  return blobs;
}

// Bilinear sample of B + G + R.
inline float Intensity(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= image.cols || y0 + 1 >= image.rows) return std::numeric_limits<float>::quiet_NaN();
  const float ax = x - x0, ay = y - y0;
  const uint8_t* r0 = image.ptr<uint8_t>(y0) + 3 * x0;
  const uint8_t* r1 = image.ptr<uint8_t>(y0 + 1) + 3 * x0;
  const float i00 = r0[0] + r0[1] + r0[2], i01 = r0[3] + r0[4] + r0[5];
  const float i10 = r1[0] + r1[1] + r1[2], i11 = r1[3] + r1[4] + r1[5];
  return (i00 * (1 - ax) + i01 * ax) * (1 - ay) + (i10 * (1 - ax) + i11 * ax) * ay;
}

// A line n . x = d in the plane (|n| = 1).
struct Line2 {
  Eigen::Vector2d n;
  double d = 0.0;
};

bool FitLine(const std::vector<Eigen::Vector2d>& points, Line2* line) {
  if (points.size() < 2) return false;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= points.size();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  line->n = eig.eigenvectors().col(0);  // smallest eigenvalue: the normal
  line->d = line->n.dot(mean);
  return true;
}

bool Intersect(const Line2& a, const Line2& b, Eigen::Vector2d* x) {
  Eigen::Matrix2d A;
  A << a.n.transpose(), b.n.transpose();
  const double det = A.determinant();
  if (std::abs(det) < 1e-9) return false;
  *x = A.inverse() * Eigen::Vector2d(a.d, b.d);
  return true;
}

class CornerFitter {
 public:
  CornerFitter(const cv::Mat& image, const ColorBandDetectorOptions& o, const std::optional<PinholeRadtand>& camera)
      : image_(image), o_(o), camera_(camera) {}

  // Image point -> fitting plane (normalised coordinates with a camera, pixels otherwise).
  bool ToPlane(const Eigen::Vector2d& px, Eigen::Vector2d* xy) const {
    if (!camera_) {
      *xy = px;
      return true;
    }
    Eigen::Vector3d ray;
    if (!Unproject(*camera_, px, &ray)) return false;
    *xy = ray.head<2>();
    return true;
  }
  Eigen::Vector2d FromPlane(const Eigen::Vector2d& xy) const {
    if (!camera_) return xy;
    return Project(*camera_, Eigen::Vector3d(xy.x(), xy.y(), 1.0));
  }

  // Refines a convex quadrilateral (4 corners, cyclic) in place; false when a side has too
  // few edge samples or the lines do not intersect sensibly.
  // Sub-pixel edge samples along the side a -> b of a band whose interior contains
  // `centre`, in fitting-plane coordinates; false if the side is too short.
  bool SampleSide(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& centre, double search,
                  std::vector<Eigen::Vector2d>* points, std::vector<float>* outer_levels = nullptr,
                  double samples_per_px = 1.0) const {
    points->clear();
    if (outer_levels) outer_levels->clear();
    const double length = (b - a).norm();
    if (length < 2.0) return false;
    const Eigen::Vector2d dir = (b - a) / length;
    Eigen::Vector2d normal(-dir.y(), dir.x());
    if (normal.dot(0.5 * (a + b) - centre) < 0.0) normal = -normal;  // outward
    const double margin = o_.corner_margin_px + 0.1 * length;
    const double usable = length - 2.0 * margin;
    if (usable < 0.0) return false;
    // The marker-wide fit takes two samples per pixel of side: neighbouring samples share
    // pixels, but more of them average the 8-bit quantisation and noise of short sides.
    const int count = std::clamp(static_cast<int>(samples_per_px * usable) + 1, 1, o_.max_edge_samples);
    const int steps = static_cast<int>(std::ceil(2.0 * search / kStep));
    float profile[64];
    for (int k = 0; k < count; ++k) {
      const double t = count == 1 ? 0.5 * length : margin + usable * k / (count - 1);
      const Eigen::Vector2d p = a + t * dir;
      bool valid = true;
      for (int s = 0; s <= steps; ++s) {
        const double off = -search + s * kStep;
        profile[s] = Intensity(image_, static_cast<float>(p.x() + off * normal.x()),
                               static_cast<float>(p.y() + off * normal.y()));
        if (std::isnan(profile[s])) valid = false;
      }
      if (!valid) continue;
      // The band is darker than its light backing: the edge is the largest intensity rise
      // going outward; the peak of the derivative is refined by a parabola.
      int best = -1;
      float best_d = 0.0f;
      for (int s = 1; s < steps; ++s) {
        const float d = profile[s + 1] - profile[s - 1];
        if (d > best_d) best_d = d, best = s;
      }
      if (best < 2 || best > steps - 2) continue;
      // Contrast of this rise alone: on thin bands the profile's far end may already be past
      // the opposite side of the band.
      const float low = *std::min_element(profile, profile + best), high = *std::max_element(profile + best, profile + steps + 1);
      if (high - low < o_.edge_min_contrast) continue;
      if (outer_levels) outer_levels->push_back(high);
      const float dm = profile[best] - profile[best - 2], dp = profile[best + 2] - profile[best];
      const float denom = dm - 2.0f * best_d + dp;
      const double frac = denom < 0.0f ? 0.5 * (dm - dp) / denom : 0.0;
      const double off = -search + (best + std::clamp(frac, -0.5, 0.5)) * kStep;
      Eigen::Vector2d xy;
      if (ToPlane(p + off * normal, &xy)) points->push_back(xy);
    }
    return true;
  }

  // Refines a convex quadrilateral (4 corners, cyclic) in place; false when a side has too
  // few edge samples or the lines do not intersect sensibly.
  bool Refine(std::array<Eigen::Vector2d, 4>* quad, double search) const {
    std::array<Line2, 4> lines;
    const Eigen::Vector2d centre = 0.25 * ((*quad)[0] + (*quad)[1] + (*quad)[2] + (*quad)[3]);
    std::vector<Eigen::Vector2d> points;
    for (int e = 0; e < 4; ++e) {
      if (!SampleSide((*quad)[e], (*quad)[(e + 1) % 4], centre, search, &points)) return false;
      if (static_cast<int>(points.size()) < o_.min_edge_samples) return false;
      if (!FitLine(points, &lines[e])) return false;
      // One robust pass: drop samples beyond 3 RMS (and beyond 0.3 px in pixels) and refit.
      double rms = 0.0;
      for (const auto& q : points) rms += std::pow(lines[e].n.dot(q) - lines[e].d, 2);
      rms = std::sqrt(rms / points.size());
      const double floor = camera_ ? 0.3 / camera_->fx : 0.3;
      std::vector<Eigen::Vector2d> inliers;
      for (const auto& q : points) {
        if (std::abs(lines[e].n.dot(q) - lines[e].d) <= std::max(3.0 * rms, floor)) inliers.push_back(q);
      }
      if (inliers.size() < points.size() && static_cast<int>(inliers.size()) >= o_.min_edge_samples) {
        FitLine(inliers, &lines[e]);
      }
    }
    std::array<Eigen::Vector2d, 4> refined;
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector2d xy;
      if (!Intersect(lines[(c + 3) % 4], lines[c], &xy)) return false;
      refined[c] = FromPlane(xy);
      // A corner that jumps far from its estimate means a side locked on to something else.
      if ((refined[c] - (*quad)[c]).norm() > 2.0 * search + 2.0) return false;
    }
    *quad = refined;
    return true;
  }

  // Thesis §5.4.1: move each corner to the nearby pixel with the largest minimum eigenvalue
  // of the gradient covariance (cv::cornerMinEigenVal), with a parabolic sub-pixel step.
  void MinEigenRefine(std::array<Eigen::Vector2d, 4>* quad) const {
    const int r = o_.min_eigen_window_px, pad = r + 3;
    for (Eigen::Vector2d& c : *quad) {
      const int cx = static_cast<int>(std::lround(c.x())), cy = static_cast<int>(std::lround(c.y()));
      const cv::Rect roi(cx - pad, cy - pad, 2 * pad + 1, 2 * pad + 1);
      if ((roi & cv::Rect(0, 0, image_.cols, image_.rows)) != roi) continue;
      cv::Mat grey, eig;
      cv::cvtColor(image_(roi), grey, cv::COLOR_BGR2GRAY);
      cv::cornerMinEigenVal(grey, eig, 3, 3);
      cv::Point best(pad, pad);
      float best_v = -1.0f;
      for (int y = pad - r; y <= pad + r; ++y) {
        for (int x = pad - r; x <= pad + r; ++x) {
          if (eig.at<float>(y, x) > best_v) best_v = eig.at<float>(y, x), best = cv::Point(x, y);
        }
      }
      auto parabola = [](float m, float z, float p) {
        const float d = m - 2.0f * z + p;
        return d < 0.0f ? std::clamp(0.5f * (m - p) / d, -0.5f, 0.5f) : 0.0f;
      };
      const double fx = parabola(eig.at<float>(best.y, best.x - 1), best_v, eig.at<float>(best.y, best.x + 1));
      const double fy = parabola(eig.at<float>(best.y - 1, best.x), best_v, eig.at<float>(best.y + 1, best.x));
      c = Eigen::Vector2d(roi.x + best.x + fx, roi.y + best.y + fy);
    }
  }

 private:
  static constexpr double kStep = 0.5;  // profile sample spacing [px]
  const cv::Mat& image_;
  const ColorBandDetectorOptions& o_;
  const std::optional<PinholeRadtand>& camera_;
};

// Residuals of RefineMarkerHomography for ceres::TinySolverAutoDiffFunction: the signed
// distance of every edge sample to the image (through H) of the band side it was taken on,
// with H's (2, 2) entry fixed at 1 and the other eight the parameters.
struct SideDistanceResiduals {
  struct Obs {
    Eigen::Vector3d line_m;  // side line in homogeneous marker-plane coordinates
    Eigen::Vector2d x;
  };
  std::vector<Obs> obs;

  int NumResiduals() const { return static_cast<int>(obs.size()); }
  template <typename T>
  bool operator()(const T* h, T* r) const {
    Eigen::Matrix<T, 3, 3> Hm;
    Hm << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], T(1.0);
    // Lines map by H^-T.
    const Eigen::Matrix<T, 3, 3> Hit = Hm.inverse().transpose();
    for (size_t i = 0; i < obs.size(); ++i) {
      const Eigen::Matrix<T, 3, 1> l = Hit * obs[i].line_m.cast<T>();
      r[i] = (l.x() * obs[i].x.x() + l.y() * obs[i].x.y() + l.z()) / l.template head<2>().norm();
    }
    return true;
  }
};

// Marker-wide refinement (step 7): the homography H from the marker plane (x, y of M, in
// units of `scale` metres) to the fitting plane that minimises the distances of all edge
// samples to the images of the band sides they were taken on. Every corner then rests on
// the samples of all sides of the marker instead of the two through it, which matters for
// the short sides of small, distant bands. samples[4 i + j] belong to side j of band i (from
// corner 4 i + j to the next corner of that band).
bool RefineMarkerHomography(const std::vector<Eigen::Vector3d>& corners_marker, double scale,
                            const std::vector<std::vector<Eigen::Vector2d>>& samples, Eigen::Matrix3d* H) {
  SideDistanceResiduals residuals;
  for (size_t k = 0; k < samples.size(); ++k) {
    const size_t band = k / 4, j = k % 4;
    const Eigen::Vector3d& A = corners_marker[4 * band + j];
    const Eigen::Vector3d& B = corners_marker[4 * band + (j + 1) % 4];
    const Eigen::Vector3d line_m = Eigen::Vector3d(A.x() / scale, A.y() / scale, 1.0)
                                       .cross(Eigen::Vector3d(B.x() / scale, B.y() / scale, 1.0));
    for (const Eigen::Vector2d& x : samples[k]) residuals.obs.push_back({line_m, x});
  }
  if (residuals.obs.size() < 16) return false;
  const Eigen::Matrix3d H0 = *H / (*H)(2, 2);
  Eigen::Matrix<double, 8, 1> h;
  h << H0(0, 0), H0(0, 1), H0(0, 2), H0(1, 0), H0(1, 1), H0(1, 2), H0(2, 0), H0(2, 1);
  using Function = ceres::TinySolverAutoDiffFunction<SideDistanceResiduals, Eigen::Dynamic, 8>;
  const Function function(residuals);
  ceres::TinySolver<Function> solver;
  // Levenberg-Marquardt from the corners' homography, started nearly undamped (the start is
  // close and the residuals smooth) and stopped after 8 steps or once a step lowers the sum
  // of squares by less than 1e-6 of its starting value; no gradient, step-size or cost floor.
  Eigen::VectorXd r0(residuals.NumResiduals());
  residuals(h.data(), r0.data());
  solver.options.max_num_iterations = 9;  // iterations 1..8 each try one step
  solver.options.initial_trust_region_radius = 1e6;
  solver.options.function_tolerance = 1e-6 * r0.squaredNorm();
  solver.options.gradient_tolerance = 0.0;
  solver.options.parameter_tolerance = 0.0;
  solver.options.cost_threshold = 0.0;
  solver.Solve(function, &h);
  Eigen::Matrix3d Hm;
  Hm << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  if (!Hm.allFinite()) return false;
  *H = Hm;
  return true;
}

// Initial quadrilateral from the convex hull of the blob's edge pixels; false if the hull
// does not reduce to 4 convex corners.
bool InitialQuad(const BlobData& blob, const std::vector<int>& blob_of_pixel, int blob_index, int w, int h,
                 std::array<Eigen::Vector2d, 4>* quad) {
  std::vector<cv::Point> edge;
  for (int p : blob.pixels) {
    const int u = p % w, v = p / w;
    const bool border = u == 0 || v == 0 || u == w - 1 || v == h - 1 || blob_of_pixel[p - 1] != blob_index ||
                        blob_of_pixel[p + 1] != blob_index || blob_of_pixel[p - w] != blob_index ||
                        blob_of_pixel[p + w] != blob_index;
    if (border) edge.emplace_back(u, v);
  }
  if (edge.size() < 4) return false;
  std::vector<cv::Point> hull, approx;
  cv::convexHull(edge, hull);
  // Largest-area quadrilateral with vertices on the (lightly simplified) hull: its corners
  // are the rectangle's, however thin the band; a perimeter-relative polygon simplification
  // cuts the sides of thin bands.
  cv::approxPolyDP(hull, approx, 0.7, true);
  const int n = static_cast<int>(approx.size());
  if (n < 4) return false;
  auto tri2 = [&](int a, int b, int c) {  // twice the signed area
    const cv::Point u = approx[b] - approx[a], v = approx[c] - approx[a];
    return static_cast<double>(u.x) * v.y - static_cast<double>(u.y) * v.x;
  };
  double best_area = -1.0;
  std::array<int, 4> best{0, 1, 2, 3};
  for (int i = 0; i < n; ++i) {
    for (int k = i + 2; k < n; ++k) {
      double a1 = -1.0, a2 = -1.0;
      int j1 = -1, j2 = -1;
      for (int j = i + 1; j < k; ++j) {
        const double a = std::abs(tri2(i, j, k));
        if (a > a1) a1 = a, j1 = j;
      }
      for (int j = k + 1; j < n + i; ++j) {
        const double a = std::abs(tri2(i, k, j % n));
        if (a > a2) a2 = a, j2 = j % n;
      }
      if (j1 < 0 || j2 < 0) continue;
      if (a1 + a2 > best_area) best_area = a1 + a2, best = {i, j1, k, j2};
    }
  }
  std::vector<cv::Point> quad_points;
  for (int v : best) quad_points.push_back(approx[v]);
  approx = quad_points;
  if (approx.size() != 4 || !cv::isContourConvex(approx)) return false;
  for (int i = 0; i < 4; ++i) (*quad)[i] = Eigen::Vector2d(approx[i].x, approx[i].y);
  // The hull's vertices sit on the blob's rounded corners, so its chords can run pixels
  // inside the true sides. Fit a line to the edge pixels of each side instead (a robust line
  // fit to the blob boundary, away from the corners) and intersect neighbouring lines.
  std::array<std::vector<Eigen::Vector2d>, 4> side_points;
  for (const cv::Point& e : edge) {
    const Eigen::Vector2d p(e.x, e.y);
    int best = -1;
    double best_d = 3.0;
    for (int s = 0; s < 4; ++s) {
      const Eigen::Vector2d a = (*quad)[s], b = (*quad)[(s + 1) % 4];
      const double len = (b - a).norm();
      if (len < 1e-9) return false;
      const double t = (p - a).dot(b - a) / (len * len);
      if (t < 0.1 || t > 0.9) continue;
      const double d = std::abs((p - a).x() * (b - a).y() - (p - a).y() * (b - a).x()) / len;
      if (d < best_d) best_d = d, best = s;
    }
    if (best >= 0) side_points[best].push_back(p);
  }
  std::array<Line2, 4> lines;
  const Eigen::Vector2d centre = 0.25 * ((*quad)[0] + (*quad)[1] + (*quad)[2] + (*quad)[3]);
  for (int s = 0; s < 4; ++s) {
    if (side_points[s].size() < 3 || !FitLine(side_points[s], &lines[s])) {
      // Too few edge pixels (a short side with a clipped corner): keep the hull's chord.
      const Eigen::Vector2d a = (*quad)[s], b = (*quad)[(s + 1) % 4];
      lines[s].n = Eigen::Vector2d(-(b - a).y(), (b - a).x()).normalized();
      lines[s].d = lines[s].n.dot(a);
    }
    // Edge pixel centres lie about half a pixel inside the edge: move the line out.
    if (lines[s].n.dot(centre) > lines[s].d) lines[s].n = -lines[s].n, lines[s].d = -lines[s].d;
    lines[s].d += 0.5;
  }
  std::array<Eigen::Vector2d, 4> fitted;
  for (int c = 0; c < 4; ++c) {
    if (!Intersect(lines[(c + 3) % 4], lines[c], &fitted[c]) || (fitted[c] - (*quad)[c]).norm() > 6.0) return true;
  }
  *quad = fitted;
  return true;
}

}  // namespace

std::vector<ColorBlob> ColorBandDetector::FindBlobs(const cv::Mat& image) const {
  CheckImage(image);
  const std::vector<int> counts = library_.BandCounts();
  const int max_pixels = image.cols * image.rows / counts.front();
  std::vector<ColorBlob> out;
  for (const BlobData& b : SegmentBlobs(image, options_, max_pixels, nullptr)) out.push_back(b.blob);
  return out;
}

std::vector<MarkerDetection> ColorBandDetector::Detect(const cv::Mat& image) const {
  CheckImage(image);
  const ColorBandDetectorOptions& o = options_;
  const int w = image.cols, h = image.rows;
  const std::vector<int> counts = library_.BandCounts();
  std::vector<int> blob_of_pixel;
  const std::vector<BlobData> blobs = SegmentBlobs(image, o, w * h / counts.front(), &blob_of_pixel);
  const int nb = static_cast<int>(blobs.size());

  // Step 5: links between blobs similar in size and close relative to it.
  std::vector<std::vector<int>> links(nb);
  for (int i = 0; i < nb; ++i) {
    for (int j = i + 1; j < nb; ++j) {
      const double ai = blobs[i].blob.area, aj = blobs[j].blob.area;
      if (std::max(ai, aj) > o.max_area_ratio * std::min(ai, aj)) continue;
      const double dist = (blobs[i].blob.centroid - blobs[j].blob.centroid).norm();
      if (dist > o.max_link_distance * std::sqrt(std::max(ai, aj))) continue;
      links[i].push_back(j);
      links[j].push_back(i);
    }
  }
  // Chains of k blobs with consistent direction and spacing, whose colour order is known.
  struct Candidate {
    std::vector<int> chain;  // blob per band, in band order
    const ColorBandMarker* marker = nullptr;
  };
  std::vector<Candidate> candidates;
  for (int k : counts) {
    std::vector<int> chain;
    std::function<void(int)> extend = [&](int depth) {
      if (depth == k) {
        if (chain.front() > chain.back()) return;  // each chain once, not also reversed
        std::string order;
        for (int b : chain) order += BandColorLetter(blobs[b].blob.color);
        bool reversed = false;
        const ColorBandMarker* m = library_.FindByColorOrder(order, &reversed);
        if (!m || static_cast<int>(m->bands.size()) != k) return;
        Candidate c;
        c.chain = chain;
        if (reversed) std::reverse(c.chain.begin(), c.chain.end());
        c.marker = m;
        candidates.push_back(c);
        return;
      }
      const int last = chain.back();
      for (int next : links[last]) {
        if (std::find(chain.begin(), chain.end(), next) != chain.end()) continue;
        if (depth >= 2) {
          const Eigen::Vector2d s1 = blobs[last].blob.centroid - blobs[chain[depth - 2]].blob.centroid;
          const Eigen::Vector2d s2 = blobs[next].blob.centroid - blobs[last].blob.centroid;
          const double l1 = s1.norm(), l2 = s2.norm();
          if (l1 <= 0.0 || l2 <= 0.0) continue;
          if (std::max(l1, l2) > o.max_link_length_ratio * std::min(l1, l2)) continue;
          if (s1.dot(s2) < std::cos(o.max_link_angle) * l1 * l2) continue;
        }
        chain.push_back(next);
        extend(depth + 1);
        chain.pop_back();
      }
    };
    for (int start = 0; start < nb; ++start) {
      chain.assign(1, start);
      extend(1);
    }
  }

  // Step 6 on the blobs of the candidates (cached: a blob may be in several chains).
  CornerFitter fitter(image, o, camera_);
  std::vector<int> quad_state(nb, 0);  // 0 not tried, 1 ok, -1 failed
  std::vector<std::array<Eigen::Vector2d, 4>> quads(nb);
  auto quad_of = [&](int b) -> bool {
    if (quad_state[b] != 0) return quad_state[b] > 0;
    quad_state[b] = -1;
    std::array<Eigen::Vector2d, 4> q;
    if (!InitialQuad(blobs[b], blob_of_pixel, b, w, h, &q)) return false;
    for (int pass = 0; pass < o.refinement_passes; ++pass) {
      if (!fitter.Refine(&q, pass == 0 ? o.edge_search_px : o.edge_refine_search_px)) return false;
    }
    if (o.min_eigen_refinement) fitter.MinEigenRefine(&q);
    // Clockwise on screen (positive shoelace area with y down), a fixed cyclic orientation.
    double area = 0.0;
    for (int i = 0; i < 4; ++i) area += q[i].x() * q[(i + 1) % 4].y() - q[(i + 1) % 4].x() * q[i].y();
    if (area < 0.0) std::swap(q[1], q[3]);
    quads[b] = q;
    quad_state[b] = 1;
    return true;
  };

  // Step 7: order, check coherence, and accept best first with each blob used once.
  struct Scored {
    MarkerDetection detection;
    std::vector<int> chain;
  };
  std::vector<Scored> scored;
  for (const Candidate& c : candidates) {
    bool ok = true;
    for (int b : c.chain) ok = ok && quad_of(b);
    if (!ok) continue;
    const Eigen::Vector2d u = (blobs[c.chain.back()].blob.centroid - blobs[c.chain.front()].blob.centroid).normalized();
    // Marker +y in the image when seen from the front (image y points down).
    const Eigen::Vector2d y_img(u.y(), -u.x());
    MarkerDetection d;
    d.id = c.marker->id;
    d.family = family();
    d.corners_marker = c.marker->Corners();
    std::vector<cv::Point2f> plane_points;
    for (int b : c.chain) {
      const std::array<Eigen::Vector2d, 4>& q = quads[b];
      const Eigen::Vector2d centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
      int start = 0;
      double best = -std::numeric_limits<double>::infinity();
      for (int i = 0; i < 4; ++i) {
        const double s = (q[i] - centre).dot(y_img - u);  // top-left: up and back along the row
        if (s > best) best = s, start = i;
      }
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector2d& p = q[(start + i) % 4];
        d.corners.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
        Eigen::Vector2d xy;
        fitter.ToPlane(p, &xy);
        plane_points.emplace_back(static_cast<float>(xy.x()), static_cast<float>(xy.y()));
      }
    }
    d.homography_rms_px = HomographyRms(d.corners_marker, plane_points, camera_ ? camera_->fx : 1.0);
    if (!(d.homography_rms_px <= o.max_homography_rms_px)) continue;
    // Edge samples of every band side from the per-band corners, with the intensity just
    // outside each side: all sides of a printed marker look out on the same light backing, so
    // a side whose outside is much darker than the others' is an occluder's edge cutting the
    // bands (the cut bands still fit a homography, with a wrong shape).
    std::vector<std::vector<Eigen::Vector2d>> samples(d.corners.size());
    std::vector<float> side_backing;
    for (size_t band = 0; band < c.chain.size(); ++band) {
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (int j = 0; j < 4; ++j) centre += Eigen::Vector2d(d.corners[4 * band + j].x, d.corners[4 * band + j].y);
      centre *= 0.25;
      for (int j = 0; j < 4; ++j) {
        const cv::Point2f& a = d.corners[4 * band + j];
        const cv::Point2f& b = d.corners[4 * band + (j + 1) % 4];
        std::vector<float> outer;
        fitter.SampleSide(Eigen::Vector2d(a.x, a.y), Eigen::Vector2d(b.x, b.y), centre, o.edge_refine_search_px,
                          &samples[4 * band + j], &outer, o.joint_refinement ? 2.0 : 1.0);
        if (outer.empty()) continue;
        std::nth_element(outer.begin(), outer.begin() + outer.size() / 2, outer.end());
        side_backing.push_back(outer[outer.size() / 2]);
      }
    }
    if (side_backing.empty()) continue;
    const auto [lowest, highest] = std::minmax_element(side_backing.begin(), side_backing.end());
    if (*lowest < o.min_backing_ratio * *highest) continue;
    if (o.joint_refinement) {
      const double scale = c.marker->Length();
      std::vector<cv::Point2f> plane_m;
      for (const Eigen::Vector3d& p : d.corners_marker) {
        plane_m.emplace_back(static_cast<float>(p.x() / scale), static_cast<float>(p.y() / scale));
      }
      const cv::Mat Hcv = cv::findHomography(plane_m, plane_points, 0);
      if (!Hcv.empty()) {
        Eigen::Matrix3d H;
        for (int r = 0; r < 3; ++r) {
          for (int q = 0; q < 3; ++q) H(r, q) = Hcv.at<double>(r, q);
        }
        if (RefineMarkerHomography(d.corners_marker, scale, samples, &H)) {
          std::vector<cv::Point2f> refined;
          bool ok_all = true;
          for (size_t i = 0; i < d.corners.size(); ++i) {
            const Eigen::Vector3d m(d.corners_marker[i].x() / scale, d.corners_marker[i].y() / scale, 1.0);
            const Eigen::Vector3d x = H * m;
            const Eigen::Vector2d px = fitter.FromPlane(x.head<2>() / x.z());
            if (!px.allFinite() || (px - Eigen::Vector2d(d.corners[i].x, d.corners[i].y)).norm() > 2.0) ok_all = false;
            refined.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
          }
          if (ok_all) d.corners = refined;
        }
      }
    }
    scored.push_back({d, c.chain});
  }
  std::sort(scored.begin(), scored.end(), [](const Scored& a, const Scored& b) {
    return a.detection.homography_rms_px < b.detection.homography_rms_px;
  });
  std::vector<bool> used(nb, false);
  std::vector<int> used_ids;
  std::vector<MarkerDetection> out;
  for (const Scored& s : scored) {
    bool free = true;
    for (int b : s.chain) free = free && !used[b];
    if (!free) continue;
    for (int b : s.chain) used[b] = true;
    out.push_back(s.detection);
  }
  std::sort(out.begin(), out.end(), [](const MarkerDetection& a, const MarkerDetection& b) { return a.id < b.id; });
  return out;
}

}  // namespace freedog
