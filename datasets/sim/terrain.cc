#include "datasets/sim/terrain.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "datasets/number_format.h"
#include "datasets/random_stream.h"

namespace freedog {
namespace {

// MuJoCo's triangulation of a height-field cell: 1 if its diagonal runs from (0, 0) to
// (1, 1), 0 if from (1, 0) to (0, 1). By ray casts: 1 (the other, 0, leaves 0.97 mm).
constexpr double kTriangleDiagonal = 1.0;

std::string Num(double v) { return FormatDouble(v); }

bool OnMat(const SlipperyMat& m, const Eigen::Vector2d& p) {
  return ((p - m.centre).cwiseAbs() - m.half_size).maxCoeff() <= 0.0;
}

}  // namespace

bool TerrainOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "TerrainOptions: " + what;
    return false;
  };
  if (kind != "flat" && kind != "slippery" && kind != "rough")
    return fail("kind must be flat, slippery or rough, not '" + kind + "'");
  if (!std::isfinite(slippery_friction) || slippery_friction < 0.0 || slippery_friction > 5.0)
    return fail("slippery_friction must be in [0, 5]");
  if (!(slippery_min_length_m > 0.0) || !(slippery_max_length_m >= slippery_min_length_m))
    return fail("slippery lengths must satisfy 0 < min <= max");
  if (!(slippery_min_gap_m >= 0.0) || !(slippery_max_gap_m >= slippery_min_gap_m))
    return fail("slippery gaps must satisfy 0 <= min <= max");
  if (!(slippery_half_width_m > 0.0) || !(slippery_thickness_m > 0.0) || slippery_thickness_m > 0.01)
    return fail("slippery half width must be > 0 and thickness in (0, 0.01]");
  if (!std::isfinite(rough_amplitude_m) || rough_amplitude_m < 0.0 || rough_amplitude_m > 0.05)
    return fail("rough_amplitude_m must be in [0, 0.05]");
  if (!(rough_wavelength_m >= 0.02) || !(rough_cell_m > 0.0) || rough_cell_m > rough_wavelength_m / 4.0)
    return fail("rough_wavelength_m must be >= 0.02 and rough_cell_m in (0, wavelength / 4]");
  if (!(rough_half_extent_m > 0.0) || rough_half_extent_m / rough_cell_m > 2000.0)
    return fail("rough_half_extent_m must be > 0 and at most 2000 cells");
  return true;
}

Terrain::Terrain(const TerrainOptions& options, const std::vector<double>& foot_tracks_y, double start_x,
                 double end_x, uint64_t seed)
    : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  RandomStream rng(seed, "terrain");
  if (options_.kind == "slippery") {
    // Per side of the robot (the front and hind feet of a side share a track), mats of
    // random length and spacing along the walk, each across that side's track.
    std::vector<double> sides;
    for (double y : foot_tracks_y) {
      bool known = false;
      for (double s : sides) known = known || std::abs(s - y) < options_.slippery_half_width_m;
      if (!known) sides.push_back(y);
    }
    std::sort(sides.begin(), sides.end());
    for (double y : sides) {
      double x = start_x + rng.Uniform(0.0, options_.slippery_max_gap_m);
      while (x < end_x) {
        const double length = rng.Uniform(options_.slippery_min_length_m, options_.slippery_max_length_m);
        SlipperyMat mat;
        mat.centre = Eigen::Vector2d(x + 0.5 * length, y);
        mat.half_size = Eigen::Vector2d(0.5 * length, options_.slippery_half_width_m);
        mat.friction = options_.slippery_friction;
        mats_.push_back(mat);
        x += length + rng.Uniform(options_.slippery_min_gap_m, options_.slippery_max_gap_m);
      }
    }
  }
  if (options_.kind == "rough") {
    for (int k = 0; k < 3; ++k) {
      // Directions spread over the half circle (a plane wave and its opposite are one).
      const double angle = M_PI * (k + rng.Uniform(0.0, 1.0)) / 3.0;
      wave_k_[k] =
          2.0 * M_PI / options_.rough_wavelength_m * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      wave_phase_[k] = rng.Uniform(0.0, 2.0 * M_PI);
    }
    hfield_n_ = 2 * static_cast<int>(std::lround(options_.rough_half_extent_m / options_.rough_cell_m)) + 1;
  }
}

double Terrain::RoughHeight(const Eigen::Vector2d& p) const {
  double h = 0.0;
  for (int k = 0; k < 3; ++k) h += std::sin(wave_k_[k].dot(p) + wave_phase_[k]);
  return options_.rough_amplitude_m * h / 3.0;
}

double Terrain::Height(const Eigen::Vector2d& p) const {
  if (rough()) return RoughHeight(p);
  for (const SlipperyMat& m : mats_) {
    if (OnMat(m, p)) return options_.slippery_thickness_m;
  }
  return 0.0;
}

Eigen::Vector2d Terrain::Gradient(const Eigen::Vector2d& p) const {
  if (!rough()) return Eigen::Vector2d::Zero();
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (int k = 0; k < 3; ++k) g += std::cos(wave_k_[k].dot(p) + wave_phase_[k]) * wave_k_[k];
  return options_.rough_amplitude_m * g / 3.0;
}

double Terrain::SphereCentreHeight(const Eigen::Vector2d& p, double radius) const {
  return Height(p) + radius * std::sqrt(1.0 + Gradient(p).squaredNorm());
}

Eigen::Vector2d Terrain::FlattestNear(const Eigen::Vector2d& p, double radius) const {
  if (!rough()) return p;
  const double step = 0.005;
  const int n = static_cast<int>(std::floor(radius / step));
  Eigen::Vector2d best = p;
  double best_cost = Gradient(p).norm();
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      const Eigen::Vector2d d(i * step, j * step);
      if (d.norm() > radius) continue;
      // A slope of 0.01 is worth a millimetre of distance from the planned foothold.
      const double cost = Gradient(p + d).norm() + 10.0 * d.norm();
      if (cost < best_cost) {
        best_cost = cost;
        best = p + d;
      }
    }
  }
  return best;
}

double Terrain::MatCoverage(const std::vector<Eigen::Vector2d>& footholds) const {
  if (footholds.empty()) return 0.0;
  int on = 0;
  for (const Eigen::Vector2d& p : footholds) {
    for (const SlipperyMat& m : mats_) {
      if (OnMat(m, p)) {
        ++on;
        break;
      }
    }
  }
  return static_cast<double>(on) / footholds.size();
}

std::string Terrain::MjcfAssets() const {
  if (!rough()) return "";
  // MuJoCo scales the samples by size[2] (here 2 * amplitude) above the geom's z, which is
  // placed at -amplitude; base is the field's thickness below its lowest point.
  const double e = options_.rough_half_extent_m;
  return "<hfield name=\"terrain\" nrow=\"" + std::to_string(hfield_n_) + "\" ncol=\"" +
         std::to_string(hfield_n_) + "\" size=\"" + Num(e) + " " + Num(e) + " " +
         Num(std::max(2.0 * options_.rough_amplitude_m, 1e-6)) + " 0.05\"/>";
}

std::string Terrain::MjcfGeoms(const MjcfOptions& options) const {
  std::ostringstream xml;
  for (size_t i = 0; i < mats_.size(); ++i) {
    const SlipperyMat& m = mats_[i];
    const double t = options_.slippery_thickness_m;
    xml << "    <geom name=\"slippery_" << i << "\" type=\"box\" pos=\"" << Num(m.centre.x()) << " "
        << Num(m.centre.y()) << " " << Num(0.5 * t) << "\" size=\"" << Num(m.half_size.x()) << " "
        << Num(m.half_size.y()) << " " << Num(0.5 * t) << "\" contype=\"1\" conaffinity=\"2\" priority=\"2\" "
        << MjcfContactAttributes(options, m.friction) << "/>\n";
  }
  if (rough()) {
    xml << "    <geom name=\"terrain\" type=\"hfield\" hfield=\"terrain\" pos=\"0 0 "
        << Num(-options_.rough_amplitude_m) << "\" contype=\"1\" conaffinity=\"2\" "
        << MjcfContactAttributes(options, options.friction) << "/>\n";
  }
  return xml.str();
}

std::vector<float> Terrain::HeightFieldData() const {
  std::vector<float> data;
  if (!rough()) return data;
  const int n = hfield_n_;
  const double e = options_.rough_half_extent_m;
  const double a = std::max(options_.rough_amplitude_m, 1e-9);
  const double cell = 2.0 * e / (n - 1);
  // MuJoCo interpolates the samples linearly over triangles, which cuts every bump's top and
  // fills every trough: inside a triangle of edges e_ij the plane wave h_k = A_k sin(k.p + phi)
  // is missed by h_k m(l), m(l) = (1/2) sum_{i<j} l_i l_j (k.e_ij)^2 (l: barycentric
  // coordinates), up to 0.95 mm on the 1 cm grid (ray casts every 1.4 mm, seeds 0-2; the
  // terrain test's 0.8 mm failed at one point). Raising each wave's samples by half the
  // largest m_k centres the error: 0.68 mm at most, 0.09 mm mean (0.20 before).
  double centring[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d v[3] = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(cell, 0.0),
                                  Eigen::Vector2d(kTriangleDiagonal * cell, cell)};
    double m = 0.0;
    const int steps = 30;
    for (int i = 0; i <= steps; ++i) {
      for (int j = 0; i + j <= steps; ++j) {
        const double l[3] = {static_cast<double>(i) / steps, static_cast<double>(j) / steps,
                             static_cast<double>(steps - i - j) / steps};
        double sum = 0.0;
        for (int p = 0; p < 3; ++p) {
          for (int q = p + 1; q < 3; ++q) sum += l[p] * l[q] * std::pow(wave_k_[k].dot(v[p] - v[q]), 2);
        }
        m = std::max(m, 0.5 * sum);
      }
    }
    centring[k] = 0.5 * m;
  }
  data.resize(static_cast<size_t>(n) * n);
  for (int row = 0; row < n; ++row) {
    const double y = -e + 2.0 * e * row / (n - 1);
    for (int col = 0; col < n; ++col) {
      const double x = -e + 2.0 * e * col / (n - 1);
      double h = 0.0;
      for (int k = 0; k < 3; ++k) {
        h += (1.0 + centring[k]) * std::sin(wave_k_[k].dot(Eigen::Vector2d(x, y)) + wave_phase_[k]);
      }
      h *= options_.rough_amplitude_m / 3.0;
      data[static_cast<size_t>(row) * n + col] =
          static_cast<float>(std::clamp((h + a) / (2.0 * a), 0.0, 1.0));
    }
  }
  return data;
}

}  // namespace freedog
