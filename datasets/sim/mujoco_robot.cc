#include "datasets/sim/mujoco_robot.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace freedog {
namespace {

int RequireId(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("MujocoRobot: generated model has no '" + name + "'");
  return id;
}

// Compiles MJCF text held in memory: MuJoCo 2.2 reads models only through its virtual file
// system, so the text is placed there as a file and never touches the disk.
mjModel* LoadFromString(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();  // large (file table), keep it off the stack
  mj_defaultVFS(vfs.get());
  const char* kName = "littledog_generated.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MujocoRobot: cannot create the model file in MuJoCo's VFS");
  }
  const int index = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1024] = {0};
  mjModel* model = mj_loadXML(kName, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!model) throw std::runtime_error(std::string("MujocoRobot: MuJoCo rejected the model: ") + error);
  return model;
}

}  // namespace

MujocoRobot::MujocoRobot(const RobotModel& robot, const MjcfOptions& options, const Terrain* terrain)
    : robot_(robot), mjcf_(BuildMjcf(robot, options, terrain)) {
  model_ = LoadFromString(mjcf_);
  if (terrain && terrain->rough()) {
    // The height field compiles with zero samples; its heights go in here.
    const std::vector<float> samples = terrain->HeightFieldData();
    if (model_->nhfield != 1 ||
        static_cast<size_t>(model_->hfield_nrow[0] * model_->hfield_ncol[0]) != samples.size())
      throw std::runtime_error("MujocoRobot: the height field does not match the terrain");
    std::copy(samples.begin(), samples.end(), model_->hfield_data + model_->hfield_adr[0]);
  }
  data_ = mj_makeData(model_);
  for (const std::string& name : robot_.joint_names()) {
    const int joint = RequireId(model_, mjOBJ_JOINT, name);
    qpos_adr_.push_back(model_->jnt_qposadr[joint]);
    dof_adr_.push_back(model_->jnt_dofadr[joint]);
    actuator_id_.push_back(RequireId(model_, mjOBJ_ACTUATOR, name));
  }
  for (const LegModel& leg : robot_.legs()) {
    foot_geom_.push_back(RequireId(model_, mjOBJ_GEOM, leg.foot_link));
    foot_body_.push_back(RequireId(model_, mjOBJ_BODY, leg.foot_link));
    lower_leg_body_.push_back(model_->body_parentid[foot_body_.back()]);
  }
  body_id_ = RequireId(model_, mjOBJ_BODY, "body");
  RequireId(model_, mjOBJ_GEOM, "floor");
  imu_site_ = RequireId(model_, mjOBJ_SITE, "imu");
  gyro_adr_ = model_->sensor_adr[RequireId(model_, mjOBJ_SENSOR, "imu_gyro")];
  accel_adr_ = model_->sensor_adr[RequireId(model_, mjOBJ_SENSOR, "imu_accel")];
  mj_forward(model_, data_);
}

MujocoRobot::~MujocoRobot() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

void MujocoRobot::SetState(const Eigen::Vector3d& p_w_b, const Eigen::Quaterniond& q_w_b,
                           const Eigen::VectorXd& q) {
  mj_resetData(model_, data_);
  const int root = model_->jnt_qposadr[0];  // the free joint is the first joint
  for (int k = 0; k < 3; ++k) data_->qpos[root + k] = p_w_b[k];
  const Eigen::Quaterniond qn = q_w_b.normalized();
  data_->qpos[root + 3] = qn.w();
  data_->qpos[root + 4] = qn.x();
  data_->qpos[root + 5] = qn.y();
  data_->qpos[root + 6] = qn.z();
  for (size_t j = 0; j < qpos_adr_.size(); ++j) data_->qpos[qpos_adr_[j]] = q[j];
  SetJointTargets(q);
  mj_forward(model_, data_);
}

void MujocoRobot::SetJointTargets(const Eigen::VectorXd& q_target) {
  for (size_t j = 0; j < actuator_id_.size(); ++j) data_->ctrl[actuator_id_[j]] = q_target[j];
}

void MujocoRobot::Step() { mj_step(model_, data_); }
void MujocoRobot::Step1() { mj_step1(model_, data_); }
void MujocoRobot::Step2() { mj_step2(model_, data_); }

Eigen::VectorXd MujocoRobot::JointAngles() const {
  Eigen::VectorXd q(qpos_adr_.size());
  for (size_t j = 0; j < qpos_adr_.size(); ++j) q[j] = data_->qpos[qpos_adr_[j]];
  return q;
}

Eigen::VectorXd MujocoRobot::JointVelocities() const {
  Eigen::VectorXd dq(dof_adr_.size());
  for (size_t j = 0; j < dof_adr_.size(); ++j) dq[j] = data_->qvel[dof_adr_[j]];
  return dq;
}

Eigen::VectorXd MujocoRobot::ActuatorTorques() const {
  Eigen::VectorXd tau(actuator_id_.size());
  for (size_t j = 0; j < actuator_id_.size(); ++j) tau[j] = data_->actuator_force[actuator_id_[j]];
  return tau;
}

Eigen::Vector3d MujocoRobot::BodyPosition() const {
  return Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * body_id_);
}

Eigen::Quaterniond MujocoRobot::BodyOrientation() const {
  const mjtNum* q = data_->xquat + 4 * body_id_;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

Eigen::Vector3d MujocoRobot::BodyLinearVelocity() const {
  // The free joint's linear velocity is the body origin's velocity in W.
  const int root = model_->jnt_dofadr[0];
  return Eigen::Vector3d(data_->qvel[root], data_->qvel[root + 1], data_->qvel[root + 2]);
}

Eigen::Vector3d MujocoRobot::BodyAngularVelocity() const {
  // ... and its angular velocity is expressed in the body frame.
  const int root = model_->jnt_dofadr[0];
  return Eigen::Vector3d(data_->qvel[root + 3], data_->qvel[root + 4], data_->qvel[root + 5]);
}

std::vector<Eigen::Vector3d> MujocoRobot::FootCentres() const {
  std::vector<Eigen::Vector3d> feet;
  for (int geom : foot_geom_)
    feet.emplace_back(Eigen::Map<const Eigen::Vector3d>(data_->geom_xpos + 3 * geom));
  return feet;
}

std::vector<Eigen::Vector3d> MujocoRobot::LowerLegAxes() const {
  std::vector<Eigen::Vector3d> axes;
  const std::vector<Eigen::Vector3d> feet = FootCentres();
  for (size_t k = 0; k < foot_geom_.size(); ++k) {
    // The lower-leg body's origin is the knee.
    const Eigen::Vector3d knee = Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * lower_leg_body_[k]);
    axes.push_back((knee - feet[k]).normalized());
  }
  return axes;
}

std::vector<FootContactState> MujocoRobot::FootContacts() const {
  std::vector<FootContactState> contacts(foot_geom_.size());
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& c = data_->contact[i];
    const int other = GroundContactOther(c);
    if (other < 0) continue;
    for (size_t k = 0; k < foot_geom_.size(); ++k) {
      if (other != foot_geom_[k]) continue;
      mjtNum f6[6];
      mj_contactForce(model_, data_, i, f6);
      // f6 is in the contact frame (rows of c.frame: normal, tangent 1, tangent 2) and is
      // the force geom1 exerts on geom2; flip it if the foot is geom1.
      const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> frame(c.frame);
      Eigen::Vector3d f_w = frame.transpose() * Eigen::Vector3d(f6[0], f6[1], f6[2]);
      Eigen::Vector3d n_w = frame.row(0).transpose();  // from geom1 toward geom2
      if (c.geom1 == foot_geom_[k]) {
        f_w = -f_w;
        n_w = -n_w;
      }
      FootContactState& s = contacts[k];
      s.in_contact = true;
      s.force_w += f_w;
      s.normal_w = n_w;
      const Eigen::Vector3d centre = Eigen::Map<const Eigen::Vector3d>(data_->geom_xpos + 3 * foot_geom_[k]);
      s.point_w = centre - FootRadius(static_cast<int>(k)) * n_w;
    }
  }
  return contacts;
}

bool MujocoRobot::BodyTouchesGround() const {
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& c = data_->contact[i];
    const int other = GroundContactOther(c);
    if (other < 0) continue;
    bool is_foot = false;
    for (int g : foot_geom_) is_foot = is_foot || g == other;
    if (!is_foot) return true;
  }
  return false;
}

Eigen::Vector3d MujocoRobot::FootPointVelocity(int foot, const Eigen::Vector3d& point_w) const {
  std::vector<mjtNum> jacp(3 * model_->nv);
  mjtNum p[3] = {point_w.x(), point_w.y(), point_w.z()};
  mj_jac(model_, data_, jacp.data(), nullptr, p, foot_body_[foot]);
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, Eigen::Dynamic, Eigen::RowMajor>> J(jacp.data(), 3,
                                                                                      model_->nv);
  const Eigen::Map<const Eigen::VectorXd> qvel(data_->qvel, model_->nv);
  return J * qvel;
}

Eigen::Vector3d MujocoRobot::FootAngularVelocity(int foot) const {
  mjtNum v[6];  // [angular; linear] in W
  mj_objectVelocity(model_, data_, mjOBJ_BODY, foot_body_[foot], v, 0);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

double MujocoRobot::FootRadius(int foot) const { return model_->geom_size[3 * foot_geom_[foot]]; }

Eigen::Vector3d MujocoRobot::ImuAngularVelocity() const {
  return Eigen::Map<const Eigen::Vector3d>(data_->sensordata + gyro_adr_);
}

Eigen::Vector3d MujocoRobot::ImuSpecificForce() const {
  return Eigen::Map<const Eigen::Vector3d>(data_->sensordata + accel_adr_);
}

Eigen::Quaterniond MujocoRobot::ImuOrientation() const {
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(data_->site_xmat + 9 * imu_site_);
  return Eigen::Quaterniond(Eigen::Matrix3d(R)).normalized();
}

Eigen::Vector3d MujocoRobot::ImuVelocity() const {
  mjtNum v[6];  // [angular; linear] in W, about the site
  mj_objectVelocity(model_, data_, mjOBJ_SITE, imu_site_, v, 0);
  return Eigen::Vector3d(v[3], v[4], v[5]);
}

Eigen::Vector3d MujocoRobot::Gravity() const {
  return Eigen::Vector3d(model_->opt.gravity[0], model_->opt.gravity[1], model_->opt.gravity[2]);
}

Eigen::Vector3d MujocoRobot::CentreOfMass() const {
  // subtree_com of the robot's root body covers the whole robot.
  return Eigen::Map<const Eigen::Vector3d>(data_->subtree_com + 3 * body_id_);
}

}  // namespace freedog
