#include "sim/bullet/xarm_env.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "core/files.h"
#include "core/random.h"
#include "sim/env.h"

namespace fdb::sim::bullet {

const SiteSpec& BulletSceneQuery::Site(const std::string& name) const {
  for (const SiteSpec& s : sites_)
    if (s.name == name) return s;
  throw Error("xarm scene: no site named '" + name + "'");
}

int BulletSceneQuery::Body(const std::string& name) const {
  return name == "gripper" ? XArmWorld::kGripper : w_.FindBody(name);
}

Eigen::Vector3d BulletSceneQuery::BodyPos(const std::string& body) const { return w_.BodyPose(w_.FindBody(body)).pos; }

Eigen::Quaterniond BulletSceneQuery::BodyQuat(const std::string& body) const {
  return Eigen::Quaterniond(w_.BodyPose(w_.FindBody(body)).rot);
}

Eigen::Vector3d BulletSceneQuery::SitePos(const std::string& site) const {
  const SiteSpec& s = Site(site);
  const Pose p = w_.BodyPose(w_.FindBody(s.body));
  return p.pos + p.rot * s.offset;
}

Eigen::Matrix3d BulletSceneQuery::SiteRot(const std::string& site) const {
  return w_.BodyPose(w_.FindBody(Site(site).body)).rot;
}

Eigen::Vector3d BulletSceneQuery::SiteSize(const std::string& site) const { return Site(site).half_extents; }

bool BulletSceneQuery::InContact(const std::string& body_a, const std::string& body_b) const {
  return w_.InContact(Body(body_a), Body(body_b));
}

double BulletSceneQuery::JointPos(const std::string& joint) const {
  throw Error("xarm scene: no articulated joint '" + joint + "' (the xArm scenes have none)");
}

int BulletFailureView::FindBody(const std::string& name) const {
  for (int i = 0; i < w_->NumBodies(); ++i)
    if (w_->body_spec(i).name == name) return i + 1;
  return name == "table" ? 0 : -1;
}

std::string BulletFailureView::BodyName(int body) const {
  if (body == 0) return "table";
  if (body <= w_->NumBodies()) return w_->body_spec(body - 1).name;
  return body == w_->NumBodies() + 1 ? "arm" : "gripper";
}

int BulletFailureView::FindSite(const std::string& name) const {
  for (size_t i = 0; i < sites_.size(); ++i)
    if (sites_[i].name == name) return int(i);
  return -1;
}

Eigen::Vector3d BulletFailureView::SitePos(int site) const { return q_->SitePos(sites_.at(size_t(site)).name); }

Eigen::Vector3d BulletFailureView::BodyPos(int body) const {
  if (body == 0) return Eigen::Vector3d::Zero();
  if (body <= w_->NumBodies()) return w_->BodyPose(body - 1).pos;
  return w_->Tcp().pos;
}

Eigen::Quaterniond BulletFailureView::BodyQuat(int body) const {
  if (body == 0) return Eigen::Quaterniond::Identity();
  if (body <= w_->NumBodies()) return Eigen::Quaterniond(w_->BodyPose(body - 1).rot);
  return Eigen::Quaterniond(w_->Tcp().rot);
}

double BulletFailureView::JointPos(int joint) const {
  throw Error("xarm scene: no articulated joint " + std::to_string(joint) + " (the xArm scenes have none)");
}

bool BulletFailureView::InSite(const Eigen::Vector3d& p, int site, double margin) const {
  const SiteSpec& s = sites_.at(size_t(site));
  const Eigen::Vector3d local = q_->SiteRot(s.name).transpose() * (p - q_->SitePos(s.name));
  return InSiteRegion(local, s.half_extents, margin);
}

void BulletFailureView::RobotContacts(std::vector<Contact>* out) const {
  out->clear();
  const int n = w_->NumBodies();
  for (const XArmWorld::RobotContact& c : w_->RobotContacts())
    out->push_back({c.hand ? n + 2 : n + 1, c.body == XArmWorld::kTable ? 0 : c.body + 1, c.force});
}

std::string TwinMjcf(const std::vector<XArmWorld::Shape>& shapes) {
  std::ostringstream x;
  x.precision(9);
  x << "<mujoco model=\"xarm_twin\">\n"
    << "  <visual><global offwidth=\"640\" offheight=\"640\"/><quality shadowsize=\"1024\"/></visual>\n"
    << "  <worldbody>\n"
    << "    <light pos=\"0.4 -0.4 1.6\" dir=\"0 0.25 -1\" directional=\"true\" diffuse=\"0.7 0.7 0.7\" castshadow=\"false\"/>\n"
    << "    <light pos=\"1.0 0.5 1.2\" dir=\"-0.6 -0.3 -1\" diffuse=\"0.3 0.3 0.3\" castshadow=\"false\"/>\n"
    << "    <geom type=\"plane\" size=\"3 3 0.1\" pos=\"0 0 -0.75\" rgba=\"0.35 0.35 0.38 1\" contype=\"0\" conaffinity=\"0\"/>\n"
    // in front of the table, looking back at the arm over the workspace
    << "    <camera name=\"agentview\" pos=\"1.25 0 0.75\" xyaxes=\"0 1 0 -0.6 0 0.8\" fovy=\"45\"/>\n";
  for (size_t i = 0; i < shapes.size(); ++i) {
    const XArmWorld::Shape& s = shapes[i];
    const char* type = s.kind == XArmWorld::Shape::kBox ? "box" : s.kind == XArmWorld::Shape::kCapsule ? "capsule" : "cylinder";
    x << "    <body name=\"shape" << i << "\" mocap=\"true\"><geom type=\"" << type << "\" size=\"" << s.size.x() << " "
      << s.size.y();
    if (s.kind == XArmWorld::Shape::kBox) x << " " << s.size.z();
    x << "\" rgba=\"" << s.rgba[0] << " " << s.rgba[1] << " " << s.rgba[2] << " " << s.rgba[3]
      << "\" contype=\"0\" conaffinity=\"0\" mass=\"1\"/></body>\n";
  }
  // the tool-centre frame (z along the tool): the wrist camera behind the fingers, looking along
  // the tool with the fingers in view
  x << "    <body name=\"tcp\" mocap=\"true\"><camera name=\"eye_in_hand\" pos=\"0.07 0 -0.12\" xyaxes=\"0 1 0 0.94 0 -0.34\" "
       "fovy=\"75\"/></body>\n"
    << "  </worldbody>\n</mujoco>\n";
  return x.str();
}

XArmEnv::~XArmEnv() = default;

const mjData* XArmEnv::RenderData() const {
  if (twin_synced_ == step_ && twin_episode_ == episode_) return twin_data_.get();
  const std::vector<XArmWorld::Shape> shapes = world_->Shapes();
  mjData* d = twin_data_.get();
  FDB_CHECK(twin_->nmocap == int(shapes.size()) + 1);
  auto put = [&](int i, const Pose& p) {
    const Eigen::Quaterniond q(p.rot);
    for (int k = 0; k < 3; ++k) d->mocap_pos[3 * i + k] = p.pos[k];
    d->mocap_quat[4 * i] = q.w(), d->mocap_quat[4 * i + 1] = q.x(), d->mocap_quat[4 * i + 2] = q.y(),
                      d->mocap_quat[4 * i + 3] = q.z();
  };
  for (size_t i = 0; i < shapes.size(); ++i) put(int(i), shapes[i].pose);
  put(int(shapes.size()), world_->Tcp());
  mj_kinematics(twin_.get(), d);
  mj_camlight(twin_.get(), d);
  twin_synced_ = step_;
  twin_episode_ = episode_;
  return d;
}

XArmEnv::XArmEnv(const XArmTask& task, XArmEnvConfig config)
    : task_(task), config_(std::move(config)), sites_(task.Sites()), view_(task, sites_) {
  if (task.ControlHz() != config_.arm.control_hz)
    throw Error("xarm: task " + task.Name() + " runs at " + std::to_string(task.ControlHz()) + " Hz, the arm at " +
                std::to_string(config_.arm.control_hz));
  const std::vector<BodySpec> bodies = task.Bodies();
  for (const Placement& p : task.Placements()) {
    bool found = false;
    for (const BodySpec& b : bodies) found = found || b.name == p.body;
    if (!found) throw Error("xarm: task " + task.Name() + " places '" + p.body + "', which is not among its bodies");
  }
  const std::string path = AssetsDir() + "/" + InitStatesFile(task);
  if (std::filesystem::exists(path))
    init_states_ = InitStatesFromJson(core::ReadFile(path), task, XArmStartSize(task), 0, path);
  Reset(0);
  twin_ = LoadModelFromString(TwinMjcf(world_->Shapes()));
  twin_data_ = MakeData(twin_.get());
}

int XArmStartSize(const XArmTask& task) { return 6 + 4 * int(task.Bodies().size()); }

std::vector<double> SampleXArmStart(const XArmTask& task, uint64_t seed, const XArmEnvConfig& config) {
  core::Rng rng = InitStateRng(task, seed);
  std::vector<double> start;
  for (double q : kXArmHome) start.push_back(q + rng.Uniform(-config.start_joint_noise, config.start_joint_noise));
  // every body of the scene, in the task's order; the placed ones uniform in their regions,
  // their footprints (circles around their extents) apart
  const Eigen::Vector2d origin = task.WorkspaceOrigin();
  std::vector<std::pair<Eigen::Vector2d, double>> taken;
  const std::vector<Placement> placements = task.Placements();
  for (const BodySpec& b : task.Bodies()) {
    const Placement* place = nullptr;
    for (const Placement& p : placements)
      if (p.body == b.name) place = &p;
    Eigen::Vector3d pos = b.pos;
    double yaw = b.yaw;
    if (place) {
      const double r = b.Extent().head<2>().norm();
      const Region& g = place->region;
      Eigen::Vector2d xy;
      for (int attempt = 0;; ++attempt) {
        xy = origin + Eigen::Vector2d(rng.Uniform(g.xmin, g.xmax), rng.Uniform(g.ymin, g.ymax));
        bool clear = true;
        for (const auto& [c, rc] : taken) clear = clear && (xy - c).norm() > r + rc + 0.005;
        if (clear) break;
        if (attempt == 200) throw Error("xarm: task " + task.Name() + ": no room for '" + b.name + "' in its region");
      }
      taken.emplace_back(xy, r);
      pos = Eigen::Vector3d(xy.x(), xy.y(), place->half_height + 1e-4);
      yaw = place->yaw + rng.Uniform(-config.yaw_noise, config.yaw_noise);
    }
    start.insert(start.end(), {pos.x(), pos.y(), pos.z(), yaw});
  }
  return start;
}

InitStates SampleXArmInitStates(const XArmTask& task, const std::vector<uint64_t>& seeds) {
  InitStates s;
  s.nq = XArmStartSize(task);
  for (uint64_t seed : seeds) {
    s.qpos.push_back(SampleXArmStart(task, seed, {}));
    s.ctrl.emplace_back();
  }
  return s;
}

// what XArmEnv::Save keeps: the episode's start and actions, and the state they led to
struct XArmSnapshot final : EnvState {
  const XArmTask* task = nullptr;
  uint64_t seed = 0;
  int init_index = -1;
  std::vector<Action> executed;
  std::vector<double> state;  // XArmWorld::StateVector() at the save
};

std::unique_ptr<EnvState> XArmEnv::Save() const {
  auto s = std::make_unique<XArmSnapshot>();
  s->task = &task_;
  s->seed = seed_;
  s->init_index = init_index_;
  s->executed = executed_;
  s->state = world_->StateVector();
  return s;
}

void XArmEnv::Load(const EnvState& state) {
  const auto* s = dynamic_cast<const XArmSnapshot*>(&state);
  FDB_CHECK_MSG(s != nullptr && s->task == &task_, "XArmEnv::Load: not a snapshot of this task's environment");
  Reset(s->seed, s->init_index);
  for (const Action& a : s->executed) Step(a);
  FDB_CHECK_MSG(Difference(*s).empty(), "XArmEnv::Load: the replay did not reach the saved state");
}

std::string XArmEnv::Difference(const EnvState& state) const {
  const auto* s = dynamic_cast<const XArmSnapshot*>(&state);
  FDB_CHECK_MSG(s != nullptr, "XArmEnv::Difference: not an xArm snapshot");
  if (s->executed.size() != executed_.size())
    return "step (" + std::to_string(executed_.size()) + " against " + std::to_string(s->executed.size()) + ")";
  const std::vector<double> now = world_->StateVector();
  if (now.size() != s->state.size()) return "the number of bodies";
  for (size_t i = 0; i < now.size(); ++i)
    if (std::memcmp(&now[i], &s->state[i], sizeof(double)) != 0) return "state value " + std::to_string(i);
  return "";
}

void XArmEnv::Reset(uint64_t seed, int init_index) {
  ++episode_;
  seed_ = seed;
  init_index_ = init_index;
  executed_.clear();
  state_ = {};
  state_.variant = EpisodeVariant(task_, seed);
  instruction_ = task_.Instruction(state_.variant);
  const bool stored = init_states_ && init_index >= 0 && init_index < init_states_->count();
  const std::vector<double> start =
      stored ? init_states_->qpos[size_t(init_index)] : SampleXArmStart(task_, seed, config_);
  world_ = std::make_unique<XArmWorld>(config_.arm);  // a fresh world: the same bits every time
  query_ = std::make_unique<BulletSceneQuery>(*world_, sites_);
  view_.set_world(world_.get(), query_.get());
  ArmJoints q;
  std::copy(start.begin(), start.begin() + 6, q.begin());
  world_->SetArm(q);
  size_t at = 6;
  for (BodySpec b : task_.Bodies()) {
    b.pos = Eigen::Vector3d(start[at], start[at + 1], start[at + 2]);
    b.yaw = start[at + 3];
    at += 4;
    world_->AddBody(b);
  }
  for (int k = 0; k < config_.settle_steps; ++k) world_->Step({0, 0, 0, 0, 0, 0, -1});
  step_ = 0;
}

void XArmEnv::Step(const Action& action) {
  executed_.push_back(action);
  world_->Step(action);
  ++step_;
  task_.Update(*query_, &state_);
}

bool XArmEnv::Success() const { return task_.Success(*query_, state_); }

Observation XArmEnv::Observe() const {
  Observation obs;
  obs.step = step_;
  obs.variant = state_.variant;
  obs.instruction = &instruction_;
  const Pose tcp = world_->Tcp();
  obs.ee_pos = tcp.pos;
  obs.ee_rot = tcp.rot;
  obs.gripper_opening = world_->GripperOpening();
  const ArmJoints q = world_->Joints(), v = world_->JointVelocities();
  for (size_t k = 0; k < 6; ++k) {
    obs.joint_pos[k] = q[k];
    obs.joint_vel[k] = v[k];
  }
  for (const std::string& name : task_.Objects()) {
    const int b = world_->FindBody(name);
    const Pose p = world_->BodyPose(b);
    obs.objects.push_back({name, p.pos, Eigen::Quaterniond(p.rot), world_->body_spec(b).Extent()});
  }
  auto site_state = [&](const std::string& name) {
    return ObjectState{name, query_->SitePos(name), Eigen::Quaterniond(query_->SiteRot(name)), query_->SiteSize(name)};
  };
  for (const Subgoal& g : task_.Plan(state_.variant)) obs.targets.push_back(site_state(g.target));
  for (const std::string& name : task_.ObservedSites()) obs.sites.push_back(site_state(name));
  obs.table_top = 0.0;
  return obs;
}

}  // namespace fdb::sim::bullet
