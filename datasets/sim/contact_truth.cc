#include "datasets/sim/contact_truth.h"

#include <algorithm>

namespace freedog {

ContactTruth::ContactTruth(int num_feet)
    : contact_(num_feet, false),
      slip_m_(Eigen::VectorXd::Zero(num_feet)),
      touchdown_w_(num_feet, Eigen::Vector3d::Zero()) {}

double ContactTruth::mean_stance_motion_m() const {
  return stance_phases_ > 0 ? stance_motion_sum_m_ / stance_phases_ : 0.0;
}

void ContactTruth::CloseStance(int foot, const Eigen::Vector3d& centre_w) {
  const double d = (centre_w - touchdown_w_[foot]).head<2>().norm();
  stance_motion_sum_m_ += d;
  max_stance_motion_m_ = std::max(max_stance_motion_m_, d);
  ++stance_phases_;
}

void ContactTruth::Finish(const MujocoRobot& sim) {
  const std::vector<Eigen::Vector3d> centres = sim.FootCentres();
  for (size_t k = 0; k < contact_.size(); ++k) {
    if (contact_[k]) CloseStance(static_cast<int>(k), centres[k]);
  }
}

void ContactTruth::Update(const MujocoRobot& sim, double dt_s) {
  const std::vector<FootContactState> contacts = sim.FootContacts();
  const std::vector<Eigen::Vector3d> centres = sim.FootCentres();
  for (size_t k = 0; k < contacts.size(); ++k) {
    const FootContactState& c = contacts[k];
    if (c.in_contact && !contact_[k]) touchdown_w_[k] = centres[k];
    if (!c.in_contact && contact_[k]) CloseStance(static_cast<int>(k), centres[k]);
    if (c.in_contact && contact_[k]) {
      const Eigen::Vector3d v = sim.FootPointVelocity(static_cast<int>(k), c.point_w);
      const Eigen::Vector3d v_t = v - v.dot(c.normal_w) * c.normal_w;
      const double speed = v_t.norm();
      slip_m_[k] += speed * dt_s;
      max_slip_speed_ = std::max(max_slip_speed_, speed);
    }
    contact_[k] = c.in_contact;
  }
}

}  // namespace freedog
