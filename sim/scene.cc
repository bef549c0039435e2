#include "sim/scene.h"

#include <cmath>

#include "core/error.h"
#include "sim/task.h"

namespace fdb::sim {

namespace {

std::unordered_map<std::string, int> NameMap(const mjModel* m, mjtObj type, int count) {
  std::unordered_map<std::string, int> map;
  for (int i = 0; i < count; ++i) {
    const char* name = mj_id2name(m, type, i);
    if (name && *name) map.emplace(name, i);
  }
  return map;
}

int Lookup(const std::unordered_map<std::string, int>& map, const std::string& name,
           const char* kind, const Task& task) {
  auto it = map.find(name);
  if (it == map.end()) {
    throw Error("scene " + task.SceneFile() + " of task '" + task.Name() + "' has no " + kind +
                " named '" + name + "'");
  }
  return it->second;
}

ModelPtr LoadTaskModel(const Task& task) {
  const std::string xml = task.SceneXml();
  if (xml.empty()) return LoadModel(AssetPath(task.SceneFile()));
  try {
    return LoadModelFromString(xml);
  } catch (const Error& e) {
    throw Error("scene " + task.SceneFile() + " of task '" + task.Name() + "': " + e.what());
  }
}

}  // namespace

Scene::Scene(const Task& task) : task_(task), model_(LoadTaskModel(task)) {
  mjModel* m = model_.get();
  panda_ = PandaIndex::Find(m);
  bodies_ = NameMap(m, mjOBJ_BODY, m->nbody);
  sites_ = NameMap(m, mjOBJ_SITE, m->nsite);
  joints_ = NameMap(m, mjOBJ_JOINT, m->njnt);
  // the scene says where the robot stands: custom numeric robot_base = x y z yaw
  int base = mj_name2id(m, mjOBJ_NUMERIC, "robot_base");
  if (base < 0 || m->numeric_size[base] != 4) {
    throw Error("scene " + task.SceneFile() + " lacks <numeric name=\"robot_base\"> with 4 values");
  }
  const mjtNum* b = m->numeric_data + m->numeric_adr[base];
  mju_copy3(m->body_pos + 3 * panda_.link0_body, b);
  double axis[3] = {0, 0, 1};
  mju_axisAngle2Quat(m->body_quat + 4 * panda_.link0_body, axis, b[3]);
  int top = mj_name2id(m, mjOBJ_NUMERIC, "table_top");
  if (top < 0 || m->numeric_size[top] != 1) {
    throw Error("scene " + task.SceneFile() + " lacks <numeric name=\"table_top\">");
  }
  table_top_ = m->numeric_data[m->numeric_adr[top]];
  if (int o = mj_name2id(m, mjOBJ_NUMERIC, "workspace_origin"); o >= 0) {
    if (m->numeric_size[o] != 2) throw Error("scene " + task.SceneFile() + ": workspace_origin needs 2 values");
    origin_ = {m->numeric_data[m->numeric_adr[o]], m->numeric_data[m->numeric_adr[o] + 1]};
  }
  // every placement and perceived object must exist
  for (const Placement& p : task.Placements()) {
    int id = body(p.body);
    if (m->body_jntnum[id] != 1 || m->jnt_type[m->body_jntadr[id]] != mjJNT_FREE) {
      throw Error("body '" + p.body + "' of " + task.SceneFile() + " is not a free body");
    }
  }
  for (const FixturePlacement& f : task.Fixtures()) {
    const int id = body(f.body);
    if (m->body_parentid[id] != 0 || m->body_jntnum[id] != 0) {  // its parts may move, not it
      throw Error("fixture '" + f.body + "' of " + task.SceneFile() + " must be a fixed top-level body");
    }
    double* pos = m->body_pos + 3 * id;
    pos[0] = origin_.x() + 0.5 * (f.region.xmin + f.region.xmax);
    pos[1] = origin_.y() + 0.5 * (f.region.ymin + f.region.ymax);
    pos[2] = table_top_;
    double axis[3] = {0, 0, 1};
    mju_axisAngle2Quat(m->body_quat + 4 * id, axis, f.yaw);
  }
  for (const std::string& o : task.Objects()) body(o);
  for (const Subgoal& g : task.Plan()) {
    site(g.target);
    if (!g.object.empty()) body(g.object);
    if (!g.joint.empty()) joint(g.joint);
    if (!g.pivot.empty()) site(g.pivot);
  }
  for (const std::string& s : task.ObservedSites()) site(s);
  for (const std::string& j : task.ObservedJoints()) joint(j);
}

int Scene::body(const std::string& name) const { return Lookup(bodies_, name, "body", task_); }
int Scene::site(const std::string& name) const { return Lookup(sites_, name, "site", task_); }
int Scene::joint(const std::string& name) const { return Lookup(joints_, name, "joint", task_); }

Eigen::Vector3d MjSceneQuery::BodyPos(const std::string& body) const {
  const double* p = d_->xpos + 3 * scene_.body(body);
  return {p[0], p[1], p[2]};
}

Eigen::Quaterniond MjSceneQuery::BodyQuat(const std::string& body) const {
  const double* q = d_->xquat + 4 * scene_.body(body);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

Eigen::Vector3d MjSceneQuery::SitePos(const std::string& site) const {
  const double* p = d_->site_xpos + 3 * scene_.site(site);
  return {p[0], p[1], p[2]};
}

Eigen::Matrix3d MjSceneQuery::SiteRot(const std::string& site) const {
  const double* r = d_->site_xmat + 9 * scene_.site(site);
  Eigen::Matrix3d m;
  m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  return m;
}

Eigen::Vector3d MjSceneQuery::SiteSize(const std::string& site) const {
  const double* s = scene_.model()->site_size + 3 * scene_.site(site);
  return {s[0], s[1], s[2]};
}

bool MjSceneQuery::InContact(const std::string& body_a, const std::string& body_b) const {
  const mjModel* m = scene_.model();
  const int a = scene_.body(body_a), b = scene_.body(body_b);
  for (int i = 0; i < d_->ncon; ++i) {
    const int ba = m->body_rootid[m->geom_bodyid[d_->contact[i].geom1]];
    const int bb = m->body_rootid[m->geom_bodyid[d_->contact[i].geom2]];
    const int ra = m->body_rootid[a], rb = m->body_rootid[b];
    if ((ba == ra && bb == rb) || (ba == rb && bb == ra)) return true;
  }
  return false;
}

double MjSceneQuery::JointPos(const std::string& joint) const {
  return d_->qpos[scene_.model()->jnt_qposadr[scene_.joint(joint)]];
}

void SetFreeBodyPose(const Scene& scene, mjData* d, const std::string& body,
                     const Eigen::Vector3d& pos, double yaw) {
  const mjModel* m = scene.model();
  const int id = scene.body(body);
  const int jnt = m->body_jntadr[id];
  FDB_CHECK(jnt >= 0 && m->jnt_type[jnt] == mjJNT_FREE);
  double* q = d->qpos + m->jnt_qposadr[jnt];
  q[0] = pos.x();
  q[1] = pos.y();
  q[2] = pos.z();
  q[3] = std::cos(yaw / 2);
  q[4] = 0;
  q[5] = 0;
  q[6] = std::sin(yaw / 2);
  mju_zero(d->qvel + m->jnt_dofadr[jnt], 6);
}

}  // namespace fdb::sim
