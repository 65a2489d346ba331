#include "datasets/sim/motion_sequence.h"

#include <sstream>
#include <stdexcept>
#include <utility>

namespace freedog {

MotionSequence::MotionSequence(std::unique_ptr<BodyMotion> first, std::unique_ptr<BodyMotion> second)
    : first_(std::move(first)), second_(std::move(second)) {
  if (!first_ || !second_) throw std::invalid_argument("MotionSequence: null motion");
  handover_s_ = first_->duration_s();
  // The servos would jump between two plans that disagree: refuse rather than simulate it.
  constexpr double kTolerance_m = 1e-3;
  const MotionPlan end = first_->PlanAt(handover_s_);
  const MotionPlan start = second_->PlanAt(0.0);
  std::ostringstream why;
  if ((end.p_w_b - start.p_w_b).norm() > kTolerance_m)
    why << "the body ends at " << end.p_w_b.transpose() << " but the next motion starts at "
        << start.p_w_b.transpose();
  else if (end.q_w_b.angularDistance(start.q_w_b) > kTolerance_m)
    why << "the body ends turned by " << end.q_w_b.angularDistance(start.q_w_b) << " rad from the next start";
  else if (end.p_w_f.size() != start.p_w_f.size())
    why << end.p_w_f.size() << " feet against " << start.p_w_f.size();
  for (size_t l = 0; why.str().empty() && l < end.p_w_f.size(); ++l) {
    if ((end.p_w_f[l] - start.p_w_f[l]).norm() > kTolerance_m)
      why << "foot " << l << " ends at " << end.p_w_f[l].transpose() << " but starts the next motion at "
          << start.p_w_f[l].transpose();
  }
  if (!why.str().empty()) throw std::invalid_argument("MotionSequence: discontinuous handover: " + why.str());
}

double MotionSequence::duration_s() const { return handover_s_ + second_->duration_s(); }

Eigen::Vector3d MotionSequence::initial_body_position() const { return first_->initial_body_position(); }

MotionPlan MotionSequence::PlanAt(double t_s) const {
  if (t_s < handover_s_) return first_->PlanAt(t_s);
  return second_->PlanAt(t_s - handover_s_);
}

int MotionSequence::StepsCompletedAt(double t_s) const {
  if (t_s < handover_s_) return first_->StepsCompletedAt(t_s);
  return first_->steps_planned() + second_->StepsCompletedAt(t_s - handover_s_);
}

int MotionSequence::steps_planned() const { return first_->steps_planned() + second_->steps_planned(); }

double MotionSequence::planned_distance_m() const { return second_->planned_distance_m(); }

void MotionSequence::SetTurnRate(double t_s, double turn_rate_rad_s) {
  if (t_s >= handover_s_) second_->SetTurnRate(t_s - handover_s_, turn_rate_rad_s);
}

void MotionSequence::SetMeasuredFeet(double t_s, const std::vector<Eigen::Vector3d>& feet_w) {
  if (t_s < handover_s_)
    first_->SetMeasuredFeet(t_s, feet_w);
  else
    second_->SetMeasuredFeet(t_s - handover_s_, feet_w);
}

}  // namespace freedog
