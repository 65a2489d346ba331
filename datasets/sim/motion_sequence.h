// Two scripted motions one after the other: a standing prelude (the calibration wiggle of
// §5.2.2, BodyOscillation) and then the walk (TrotGait). The second motion's clock starts
// where the first ends; steering and foothold feedback go to the motion that is playing.
// The handover must be continuous: the first motion must end where the second starts (body
// and feet within 1 mm, its orientation within 1 mrad), which the constructor checks.
#ifndef FREEDOG_DATASETS_SIM_MOTION_SEQUENCE_H_
#define FREEDOG_DATASETS_SIM_MOTION_SEQUENCE_H_

#include <memory>

#include "datasets/sim/body_motion.h"

namespace freedog {

class MotionSequence : public BodyMotion {
 public:
  // Throws std::invalid_argument for a null motion or a discontinuous handover.
  MotionSequence(std::unique_ptr<BodyMotion> first, std::unique_ptr<BodyMotion> second);

  double duration_s() const override;
  Eigen::Vector3d initial_body_position() const override;
  MotionPlan PlanAt(double t_s) const override;
  int StepsCompletedAt(double t_s) const override;
  int steps_planned() const override;
  // The second motion's (the walk's): the prelude stands.
  double planned_distance_m() const override;
  void SetTurnRate(double t_s, double turn_rate_rad_s) override;
  void SetMeasuredFeet(double t_s, const std::vector<Eigen::Vector3d>& feet_w) override;

 private:
  std::unique_ptr<BodyMotion> first_;
  std::unique_ptr<BodyMotion> second_;
  double handover_s_ = 0.0;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_MOTION_SEQUENCE_H_
