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
#ifndef FREEDOG_ESTIMATION_ODOMETRY_JOINT_VELOCITY_FILTER_H_
#define FREEDOG_ESTIMATION_ODOMETRY_JOINT_VELOCITY_FILTER_H_

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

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

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Enum("method", method,
           {{"raw_difference", Method::kRawDifference},
            {"low_pass", Method::kLowPass},
            {"savitzky_golay", Method::kSavitzkyGolay}},
           "joint velocity estimate");
    v.Field("cutoff_hz", cutoff_hz, "low-pass cutoff [Hz]");
    v.Field("window", window, "Savitzky-Golay window [samples]");
  }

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

// Gear flank switches in the encoder stream (§4.1.2 2b, §4.5).
//
// The encoders sit on the motor side of the gears: a reading is q_link + s b/2, s the flank
// the load presses on. When the load on a joint reverses, s flips and the reading steps by
// +-b (b ~ 0.035 rad, up to several degrees in the thesis) within one sample while the link
// does not move. Differenced, that step is a rate spike of b / dt, and an odometry that
// integrates joint rates (Odometry III) takes it for motion; a joint's up and down steps,
// made at different configurations, do not cancel (on the simulated crawl they drift the
// yaw by +7 to +23 degrees over 40 steps).
//
// A stance joint's increment changes little from one sample to the next (the stance legs
// move the body smoothly): a change larger than `step_threshold_rad` is taken for a flank
// switch, and the step (the change) is removed from the stream. On a leg's first stance
// interval the previous increment is the landing swing's, so the expected one is zero. A flank switch is a
// pure step, so the increment after it returns to the one before it; if it does not (the rate really changed,
// e.g. on a trot's touchdown impact), the removal is undone on the next sample and the motion is passed on
// one sample late. The corrected angles are the readings minus the steps removed; they differ from the link
// angles by a constant per stance phase, which a model integrating increments does not see. Only the joints
// the caller tracks (those of the legs in stance) are corrected; the others pass through and forget their
// corrections, so no offset outlives the stance phase it was found in.
struct EncoderStepFilterOptions {
  // Change of a joint's per-sample increment taken for a flank switch [rad]; 0 disables.
  // Half the nominal 0.035 rad backlash (calibration encoder_backlash): the smallest step,
  // b (1 - 0.3 spread) = 0.025 rad, stays above it even with a stance increment change of
  // 0.007 rad in the same sample, while on the simulated crawl without backlash the stance
  // joints' increments change by < 0.004 rad per sample in 99.9% of samples (max 0.012).
  double step_threshold_rad = 0.0175;
  // Bound on one step and on a joint's total removal within one stance phase [rad]. Its flank can only
  // change sides, so the readings there differ from the link by two values b apart: the
  // total is 0 or +-b, at most the widest backlash b (1 + 0.3) = 0.0455 rad, plus up to one
  // threshold of increment change absorbed with a step: 0.063 rad. A removal that would
  // exceed it is motion (or noise far above the encoders' 1e-4 rad), and is passed on.
  double max_offset_rad = 0.063;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("step_threshold_rad", step_threshold_rad,
            "one-tick change above which a stance joint stepped a flank [rad]");
    v.Field("max_offset_rad", max_offset_rad, "largest correction per joint and stance [rad]");
  }

  bool IsValid(std::string* error) const;
};

class EncoderStepFilter {
 public:
  // Throws std::invalid_argument for invalid options or num_joints < 1.
  EncoderStepFilter(int num_joints, const EncoderStepFilterOptions& options = {});

  // Starts from reading q (no corrections). Returns false for a wrongly sized or non-finite q.
  bool Reset(const Eigen::VectorXd& q);
  // Next reading; tracked[j]: joint j belongs to a leg in stance over the interval since the
  // previous reading. Returns false (and ignores the sample) for bad sizes or a non-finite q.
  bool Add(const Eigen::VectorXd& q, const std::vector<bool>& tracked);
  // Readings minus the flank steps removed so far (the reading itself before Reset).
  const Eigen::VectorXd& corrected() const { return corrected_; }
  // Total removed per joint [rad] (corrected = reading - offset).
  const Eigen::VectorXd& offset() const { return offset_; }
  int steps_removed() const { return steps_removed_; }
  int steps_restored() const { return steps_restored_; }  // removals undone as real motion
  const EncoderStepFilterOptions& options() const { return options_; }

 private:
  int num_joints_;
  EncoderStepFilterOptions options_;
  Eigen::VectorXd corrected_;
  Eigen::VectorXd offset_;
  Eigen::VectorXd increment_;  // last corrected increment per joint
  Eigen::VectorXd pending_;    // step removed at the last sample, awaiting confirmation (0: none)
  std::vector<bool> tracked_prev_;
  int steps_removed_ = 0;
  int steps_restored_ = 0;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_JOINT_VELOCITY_FILTER_H_
