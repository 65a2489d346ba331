#include "datasets/sim/contact_truth.h"

#include <algorithm>
#include <limits>

namespace freedog {

ContactTruth::ContactTruth(const std::vector<std::string>& foot_names, const ContactTruthOptions& options)
    : foot_names_(foot_names),
      options_(options),
      contact_(foot_names.size(), false),
      slip_m_(Eigen::VectorXd::Zero(foot_names.size())),
      roll_m_(Eigen::VectorXd::Zero(foot_names.size())),
      slide_window_(foot_names.size(), Eigen::Vector3d::Zero()),
      roll_window_(foot_names.size(), Eigen::Vector3d::Zero()),
      open_(foot_names.size()),
      intervals_(foot_names.size()) {
  options_.window_steps = std::max(1, options_.window_steps);
}

void ContactTruth::FlushWindow(int foot) {
  const double slide = slide_window_[foot].norm();
  const double roll = roll_window_[foot].norm();
  slip_m_[foot] += slide;
  roll_m_[foot] += roll;
  if (open_[foot].active) {
    open_[foot].roll_m += roll;
  }
  slide_window_[foot].setZero();
  roll_window_[foot].setZero();
}

void ContactTruth::Close(int foot) {
  FlushWindow(foot);
  Open& open = open_[foot];
  StanceSample s;
  s.foot = foot_names_[foot];
  s.t_start_ns = open.t_start_ns;
  s.t_end_ns = open.t_last_contact_ns;
  s.slide_m = open.slide_m;
  s.roll_m = open.roll_m;
  s.centre_motion_m = (open.centre_last_w - open.centre_start_w).head<2>().norm();
  s.slip = s.slide_m > options_.slip_event_m;
  stances_.push_back(s);
  intervals_[foot].emplace_back(s.t_start_ns, s.t_end_ns);
  open = Open();
}

void ContactTruth::Update(const MujocoRobot& sim, int64_t t_ns, double dt_s) {
  const std::vector<FootContactState> contacts = sim.FootContacts();
  const std::vector<Eigen::Vector3d> centres = sim.FootCentres();
  const int64_t bridge_ns = static_cast<int64_t>(options_.bridge_gap_s * 1e9);
  for (size_t i = 0; i < contacts.size(); ++i) {
    const int k = static_cast<int>(i);
    const FootContactState& c = contacts[i];
    Open& open = open_[i];
    if (c.in_contact) {
      if (!open.active) {
        open.active = true;
        open.t_start_ns = t_ns;
        open.centre_start_w = centres[i];
        touchdowns_.push_back(centres[i].head<2>());
      } else if (contact_[i]) {
        // In contact on this step and the last: the touchdown (or re-touch) impact is over.
        const Eigen::Vector3d v = sim.FootPointVelocity(k, c.point_w);
        const Eigen::Vector3d slide = (v - v.dot(c.normal_w) * c.normal_w) * dt_s;
        slide_window_[i] += slide;
        if (c.force_w.dot(c.normal_w) >= options_.min_load_n) {
          open.slide_w += slide;
          open.slide_m = std::max(open.slide_m, open.slide_w.norm());
        }
        const Eigen::Vector3d w = sim.FootAngularVelocity(k);
        roll_window_[i] += sim.FootRadius(k) * w.cross(c.normal_w) * dt_s;
      }
      open.t_last_contact_ns = t_ns;
      open.centre_last_w = centres[i];
    } else if (open.active && t_ns - open.t_last_contact_ns > bridge_ns) {
      Close(k);
    }
    contact_[i] = c.in_contact;
  }
  if (++step_ % options_.window_steps == 0) {
    for (size_t i = 0; i < contacts.size(); ++i) FlushWindow(static_cast<int>(i));
  }
}

void ContactTruth::Finish() {
  for (size_t i = 0; i < open_.size(); ++i) {
    if (open_[i].active) Close(static_cast<int>(i));
  }
}

bool ContactTruth::InStance(int foot, int64_t t_ns) const {
  const auto& v = intervals_[foot];
  // The last stance starting at or before t_ns.
  auto it = std::upper_bound(v.begin(), v.end(), std::make_pair(t_ns, std::numeric_limits<int64_t>::max()));
  if (it == v.begin()) return false;
  --it;
  return t_ns <= it->second;
}

namespace {
template <typename Fn>
double MeanOver(const std::vector<StanceSample>& stances, Fn value) {
  if (stances.empty()) return 0.0;
  double sum = 0.0;
  for (const StanceSample& s : stances) sum += value(s);
  return sum / stances.size();
}
}  // namespace

double ContactTruth::mean_stance_motion_m() const {
  return MeanOver(stances_, [](const StanceSample& s) { return s.centre_motion_m; });
}
double ContactTruth::mean_stance_slide_m() const {
  return MeanOver(stances_, [](const StanceSample& s) { return s.slide_m; });
}
double ContactTruth::mean_stance_roll_m() const {
  return MeanOver(stances_, [](const StanceSample& s) { return s.roll_m; });
}
double ContactTruth::max_stance_motion_m() const {
  double m = 0.0;
  for (const StanceSample& s : stances_) m = std::max(m, s.centre_motion_m);
  return m;
}
int ContactTruth::slip_events() const {
  return static_cast<int>(
      std::count_if(stances_.begin(), stances_.end(), [](const StanceSample& s) { return s.slip; }));
}

}  // namespace freedog
