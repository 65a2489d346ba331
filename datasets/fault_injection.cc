#include "datasets/fault_injection.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace freedog {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

int64_t ToNs(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

// Swaps positions (k n - 1, k n) for k = 1, 2, ... (0-based indices of the 1-based n-th,
// 2n-th, ... sample and its successor). Returns the number of pairs swapped.
template <typename T>
size_t SwapEveryN(int n, std::vector<T>* v) {
  if (n <= 0) return 0;
  size_t swapped = 0;
  const size_t step = static_cast<size_t>(n);
  for (size_t i = step - 1; i + 1 < v->size(); i += step) {
    std::swap((*v)[i], (*v)[i + 1]);
    ++swapped;
  }
  return swapped;
}

// Repeats the n-th, 2n-th, ... sample right after itself. Returns the number inserted.
template <typename T>
size_t DuplicateEveryN(int n, std::vector<T>* v) {
  if (n <= 0 || v->empty()) return 0;
  std::vector<T> out;
  out.reserve(v->size() + v->size() / static_cast<size_t>(n));
  size_t inserted = 0;
  for (size_t i = 0; i < v->size(); ++i) {
    out.push_back((*v)[i]);
    if ((i + 1) % static_cast<size_t>(n) == 0) {
      out.push_back((*v)[i]);
      ++inserted;
    }
  }
  *v = std::move(out);
  return inserted;
}

}  // namespace

bool FaultInjectionOptions::IsValid(std::string* error) const {
  if (!std::isfinite(imu_dropout_start_s) || imu_dropout_start_s < 0.0) {
    return Fail(error, "imu_dropout_start_s must be finite and >= 0");
  }
  if (!std::isfinite(imu_dropout_duration_s) || imu_dropout_duration_s < 0.0) {
    return Fail(error, "imu_dropout_duration_s must be finite and >= 0");
  }
  if (duplicate_every_n < 0) return Fail(error, "duplicate_every_n must be >= 0 (0 = off)");
  if (swap_every_n < 0 || swap_every_n == 1) {
    return Fail(error, "swap_every_n must be 0 (off) or >= 2 (swapped pairs must not overlap)");
  }
  if (nan_every_n < 0) return Fail(error, "nan_every_n must be >= 0 (0 = off)");
  if (!std::isfinite(encoder_jump_time_s) || encoder_jump_time_s < 0.0) {
    return Fail(error, "encoder_jump_time_s must be finite and >= 0");
  }
  if (encoder_jump_joint < 0) return Fail(error, "encoder_jump_joint must be >= 0");
  if (!std::isfinite(encoder_jump_rad)) return Fail(error, "encoder_jump_rad must be finite");
  return true;
}

std::string FaultInjectionReport::Describe() const {
  std::ostringstream out;
  out << "removed " << imu_removed << " imu samples, " << duplicated << " duplicates, " << swapped
      << " swapped pairs, " << nan_samples << " NaN imu samples, "
      << (encoder_jump ? "an encoder jump" : "no encoder jump");
  return out.str();
}

FaultInjectionReport InjectFaults(const FaultInjectionOptions& options, Dataset* dataset) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("FaultInjectionOptions: " + error);
  if (dataset == nullptr) throw std::invalid_argument("InjectFaults: null dataset");
  if (options.encoder_jump_rad != 0.0 &&
      static_cast<size_t>(options.encoder_jump_joint) >= dataset->joint_names.size()) {
    throw std::invalid_argument("InjectFaults: encoder_jump_joint " +
                                std::to_string(options.encoder_jump_joint) + " is outside the dataset's " +
                                std::to_string(dataset->joint_names.size()) + " joints");
  }
  FaultInjectionReport report;
  int64_t t0_ns = 0;
  if (!dataset->joints.empty()) {
    t0_ns = dataset->joints.front().t_ns;
  } else if (!dataset->imu.empty()) {
    t0_ns = dataset->imu.front().t_ns;
  }

  // Dropout.
  if (options.imu_dropout_duration_s > 0.0) {
    const int64_t begin = t0_ns + ToNs(options.imu_dropout_start_s);
    const int64_t end = begin + ToNs(options.imu_dropout_duration_s);
    std::vector<ImuSample> kept;
    kept.reserve(dataset->imu.size());
    for (const ImuSample& s : dataset->imu) {
      if (s.t_ns >= begin && s.t_ns < end) {
        ++report.imu_removed;
      } else {
        kept.push_back(s);
      }
    }
    dataset->imu = std::move(kept);
  }

  // NaN gyro on every n-th imu sample (of the stream after the dropout).
  if (options.nan_every_n > 0) {
    const size_t n = static_cast<size_t>(options.nan_every_n);
    for (size_t i = n - 1; i < dataset->imu.size(); i += n) {
      dataset->imu[i].gyro.setConstant(std::numeric_limits<double>::quiet_NaN());
      ++report.nan_samples;
    }
  }

  // Encoder jump: a persistent offset from the given time on.
  if (options.encoder_jump_rad != 0.0) {
    const int64_t from = t0_ns + ToNs(options.encoder_jump_time_s);
    const Eigen::Index j = options.encoder_jump_joint;
    for (JointSample& s : dataset->joints) {
      if (s.t_ns >= from && j < s.q.size()) {
        s.q[j] += options.encoder_jump_rad;
        report.encoder_jump = true;
      }
    }
  }

  report.swapped += SwapEveryN(options.swap_every_n, &dataset->imu);
  report.swapped += SwapEveryN(options.swap_every_n, &dataset->joints);
  report.duplicated += DuplicateEveryN(options.duplicate_every_n, &dataset->imu);
  report.duplicated += DuplicateEveryN(options.duplicate_every_n, &dataset->joints);
  return report;
}

}  // namespace freedog
