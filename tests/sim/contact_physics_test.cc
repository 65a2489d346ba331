// The contact alone: a foot sphere of the URDF's radius under a quarter of the robot's
// weight, with the contact settings the simulator uses (MjcfOptionElement,
// MjcfContactAttributes). These are the physical facts every odometry figure rests on: a
// loaded foot inside its friction cone stays put, one pushed beyond it slides, and a foot
// turned under load rolls (its centre moves r theta) instead of skidding.
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "datasets/sim/mjcf_builder.h"
#include "kinematics/gravity.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

struct MjDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// One foot on the floor. `joints` are the foot body's joints (slides and hinges);
// `actuator` an optional actuator element.
class FootOnGround {
 public:
  FootOnGround(const MjcfOptions& options, const std::string& joints, const std::string& actuator = "") {
    const RobotModel robot = RobotModel::LittleDog();
    radius_ = robot.leg(0).foot_radius;
    mass_ = robot.total_mass() / robot.num_legs();
    const std::string contact = MjcfContactAttributes(options, options.friction);
    const std::string xml = "<mujoco>" + MjcfOptionElement(options) +
                            "<worldbody><geom name=\"floor\" type=\"plane\" size=\"0 0 1\" " + contact +
                            "/><body name=\"foot\" pos=\"0 0 " + std::to_string(radius_) + "\">" + joints +
                            "<geom type=\"sphere\" size=\"" + std::to_string(radius_) + "\" mass=\"" +
                            std::to_string(mass_) + "\" " + contact + "/></body></worldbody><actuator>" +
                            actuator + "</actuator></mujoco>";
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    mj_makeEmptyFileVFS(vfs.get(), "foot.xml", static_cast<int>(xml.size()));
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "foot.xml")], xml.data(), xml.size());
    char error[1024] = {0};
    model_.reset(mj_loadXML("foot.xml", vfs.get(), error, sizeof(error)));
    mj_deleteVFS(vfs.get());
    if (!model_) throw std::runtime_error(std::string("contact test model: ") + error);
    data_.reset(mj_makeData(model_.get()));
    body_ = mj_name2id(model_.get(), mjOBJ_BODY, "foot");
    // Let it settle onto the ground under its load.
    for (int k = 0; k < 1000; ++k) mj_step(model_.get(), data_.get());
  }
  double radius() const { return radius_; }
  double normal_force() const { return mass_ * kGravity; }
  mjData* data() { return data_.get(); }
  // Steps for `seconds`, pushing the body's centre with horizontal force fx [N] and holding
  // actuator 0 (if any) at control(t).
  template <typename Control>
  void Run(double seconds, double fx, Control control) {
    const int steps = static_cast<int>(seconds / model_->opt.timestep + 0.5);
    for (int k = 0; k < steps; ++k) {
      data_->xfrc_applied[6 * body_] = fx;
      if (model_->nu > 0) data_->ctrl[0] = control(k * model_->opt.timestep);
      mj_step(model_.get(), data_.get());
    }
  }

 private:
  std::unique_ptr<mjModel, MjDeleter> model_;
  std::unique_ptr<mjData, MjDeleter> data_;
  int body_ = -1;
  double radius_ = 0.0;
  double mass_ = 0.0;
};

// The foot cannot turn (a leg holding its angle): slides along x and y, free in z.
const char* kTranslatingFoot =
    "<joint type=\"slide\" axis=\"1 0 0\"/><joint type=\"slide\" axis=\"0 1 0\"/>"
    "<joint type=\"slide\" axis=\"0 0 1\"/>";

double PushDisplacement(const MjcfOptions& options, double fraction_of_mu_n, double seconds) {
  FootOnGround foot(options, kTranslatingFoot);
  const double x0 = foot.data()->qpos[0];
  foot.Run(seconds, fraction_of_mu_n * options.friction * foot.normal_force(), [](double) { return 0.0; });
  return foot.data()->qpos[0] - x0;
}

// The foot turned about y through theta (a position servo on a hinge, ramped over 1 s)
// while a spring of 1 kN/m holds its centre back, about what a leg's joint servos give at
// the foot: rolling must carry the spring's force through friction. Returns the centre's
// motion over r theta.
double RolledFraction(const MjcfOptions& options, double theta) {
  FootOnGround foot(options,
                    "<joint type=\"slide\" axis=\"1 0 0\" stiffness=\"1000\"/>"
                    "<joint type=\"slide\" axis=\"0 0 1\"/>"
                    "<joint name=\"turn\" type=\"hinge\" axis=\"0 1 0\" armature=\"5e-5\"/>",
                    "<position joint=\"turn\" kp=\"2\"/>");
  const double x0 = foot.data()->qpos[0], a0 = foot.data()->qpos[2];
  foot.Run(3.0, 0.0, [theta](double t) { return theta * std::min(1.0, t); });
  return (foot.data()->qpos[0] - x0) / (foot.radius() * (foot.data()->qpos[2] - a0));
}

MjcfOptions SoftDefaults() {
  // MuJoCo's own defaults: the model the simulator had before (pyramid, impratio 1).
  MjcfOptions o;
  o.elliptic_cone = false;
  o.impratio = 1.0;
  o.noslip_iterations = 0;
  o.solver_tolerance = 1e-8;
  return o;
}

TEST(ContactPhysics, LoadedFootInsideItsFrictionConeStaysPut) {
  // Issue target: a push at 50 % of mu N for 10 s moves the contact point < 0.2 mm.
  EXPECT_LT(std::abs(PushDisplacement(MjcfOptions(), 0.5, 10.0)), 0.2e-3);
  // The same test fails on MuJoCo's default soft friction: it creeps by centimetres (17 mm
  // measured), so the test can tell the two apart.
  EXPECT_GT(PushDisplacement(SoftDefaults(), 0.5, 10.0), 5e-3);
}

TEST(ContactPhysics, FootPushedBeyondItsFrictionConeSlides) {
  // Issue target: at 120 % of mu N it slides >= 1 cm in 1 s. (The net 0.2 mu g accelerates
  // it to about 0.8 m in 1 s.)
  EXPECT_GT(PushDisplacement(MjcfOptions(), 1.2, 1.0), 0.01);
}

TEST(ContactPhysics, FootTurnedUnderLoadRolls) {
  // Issue target: turned through theta under load, its centre moves r theta within 5 %.
  // theta 0.2 rad: 2 mm of rolling against the spring's 2 N, inside mu N (5.4 N).
  const double rolled = RolledFraction(MjcfOptions(), 0.2);
  EXPECT_NEAR(rolled, 1.0, 0.05);
  // MuJoCo's soft default skids instead (0.36 of r theta measured).
  EXPECT_LT(RolledFraction(SoftDefaults(), 0.2), 0.6);
}

}  // namespace
}  // namespace freedog
