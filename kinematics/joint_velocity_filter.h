// Joint velocities from encoder angles (§4.3.2: "estimated online, e.g. via an observer
// that acts as a velocity filter or possibly as dtheta / dT at each timestep").
//
// The estimate is the joint velocity over the latest sample interval [t_{k-1}, t_k], i.e.
// at its midpoint, which is what an integrator stepping from t_{k-1} to t_k needs.
// The methods trade lag against noise (encoder noise sigma, sample interval dt):
//  * kRawDifference: (q_k - q_{k-1}) / dt. No lag at all for this use (it is exactly the
//    mean velocity over the interval, so integrating it reproduces q_k), but the noise is
//    sqrt(2) sigma / dt, 141 rad/s per rad of noise at 100 Hz: the thesis' suspected cause of
//    the drift of Odometry III (§4.4).
//  * kLowPass: first-order low-pass of the raw differences, time constant 1/(2 pi f_c).
//    Noise falls roughly by sqrt(f_c dt pi) but the estimate lags by ~1/(2 pi f_c)
//    (16 ms at 10 Hz), which biases any non-constant motion.
//  * kSavitzkyGolay: least-squares quadratic through the last `window` samples,
//    differentiated at the midpoint of the latest interval. Exact for motions up to quadratic
//    in time (no lag bias for them), noise reduced by roughly 1/sqrt(window) to 1/window
//    relative to raw differences (less than a centred window, which would add
//    (window-1)/2 samples of delay).
#ifndef FREEDOG_KINEMATICS_JOINT_VELOCITY_FILTER_H_
#define FREEDOG_KINEMATICS_JOINT_VELOCITY_FILTER_H_

#include <cstdint>
#include <deque>
#include <string>

#include <Eigen/Core>

namespace freedog {

struct JointVelocityFilterOptions {
  enum class Method { kRawDifference, kLowPass, kSavitzkyGolay };
  Method method = Method::kRawDifference;
  // kLowPass cut-off frequency (Hz). 10 Hz keeps the 0.7 Hz crawl gait's leg motion
  // (and its first harmonics) while cutting encoder quantisation noise.
  double cutoff_hz = 10.0;
  // kSavitzkyGolay window in samples (>= 3). 7 samples = 60 ms at 100 Hz.
  int window = 7;

  bool IsValid(std::string* error) const;
};

class JointVelocityFilter {
 public:
  // Throws std::invalid_argument for invalid options or num_joints < 1.
  JointVelocityFilter(int num_joints, const JointVelocityFilterOptions& options = {});

  void Reset();
  // Adds a sample. Returns false (and ignores it) if q has the wrong size or a non-finite
  // entry, or t_ns does not increase.
  bool Add(int64_t t_ns, const Eigen::VectorXd& q);
  // True once two samples have been added.
  bool has_estimate() const { return samples_.size() >= 2; }
  // Joint velocities (rad/s) over the latest interval; zero before has_estimate().
  const Eigen::VectorXd& velocity() const { return velocity_; }
  const JointVelocityFilterOptions& options() const { return options_; }

 private:
  struct Sample {
    int64_t t_ns;
    Eigen::VectorXd q;
  };

  int num_joints_;
  JointVelocityFilterOptions options_;
  std::deque<Sample> samples_;
  Eigen::VectorXd velocity_;
  bool low_pass_started_ = false;
};

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_JOINT_VELOCITY_FILTER_H_
