#include "vision/color_band_corners.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>
#include <opencv2/imgproc.hpp>

namespace freedog {
namespace color_band {
namespace {

// Bilinear sample of B + G + R.
inline float Intensity(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= image.cols || y0 + 1 >= image.rows)
    return std::numeric_limits<float>::quiet_NaN();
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

}  // namespace

bool CornerFitter::ToPlane(const Eigen::Vector2d& px, Eigen::Vector2d* xy) const {
  if (!camera_) {
    *xy = px;
    return true;
  }
  Eigen::Vector3d ray;
  if (!Unproject(*camera_, px, &ray)) return false;
  *xy = ray.head<2>();
  return true;
}

Eigen::Vector2d CornerFitter::FromPlane(const Eigen::Vector2d& xy) const {
  if (!camera_) return xy;
  return Project(*camera_, Eigen::Vector3d(xy.x(), xy.y(), 1.0));
}

bool CornerFitter::SampleSide(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              const Eigen::Vector2d& centre, double search,
                              std::vector<Eigen::Vector2d>* points, std::vector<float>* outer_levels,
                              double samples_per_px) const {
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
    const float low = *std::min_element(profile, profile + best),
                high = *std::max_element(profile + best, profile + steps + 1);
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

bool CornerFitter::Refine(std::array<Eigen::Vector2d, 4>* quad, double search) const {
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

void CornerFitter::MinEigenRefine(std::array<Eigen::Vector2d, 4>* quad) const {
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

bool InitialQuad(const std::vector<int>& pixels, const std::vector<int>& blob_of_pixel, int blob_index, int w,
                 int h, std::array<Eigen::Vector2d, 4>* quad) {
  std::vector<cv::Point> edge;
  for (int p : pixels) {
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
    if (!Intersect(lines[(c + 3) % 4], lines[c], &fitted[c]) || (fitted[c] - (*quad)[c]).norm() > 6.0)
      return true;
  }
  *quad = fitted;
  return true;
}

}  // namespace color_band
}  // namespace freedog
