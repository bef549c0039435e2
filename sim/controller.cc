#include "sim/controller.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace fdb::sim {

namespace {

int Require(int id, const char* kind, const char* name) {
  if (id < 0) throw Error(std::string("robot model lacks ") + kind + " '" + name + "'");
  return id;
}

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// axis-angle vector of R_goal * R_current^T (world frame), the rotation still to go
void OrientationError(const double goal[9], const double cur[9], double err[3]) {
  double qg[4], qc[4], qci[4], dq[4];
  mju_mat2Quat(qg, goal);
  mju_mat2Quat(qc, cur);
  mju_negQuat(qci, qc);
  mju_mulQuat(dq, qg, qci);
  if (dq[0] < 0) {
    for (double& v : dq) v = -v;
  }
  mju_quat2Vel(err, dq, 1.0);
}

}  // namespace

PandaIndex PandaIndex::Find(const mjModel* m) {
  PandaIndex idx;
  for (int i = 0; i < 7; ++i) {
    std::string jn = "joint" + std::to_string(i + 1);
    std::string an = "tau" + std::to_string(i + 1);
    int j = Require(mj_name2id(m, mjOBJ_JOINT, jn.c_str()), "joint", jn.c_str());
    idx.qpos[i] = m->jnt_qposadr[j];
    idx.dof[i] = m->jnt_dofadr[j];
    idx.motor[i] = Require(mj_name2id(m, mjOBJ_ACTUATOR, an.c_str()), "actuator", an.c_str());
    idx.torque_limit[i] = m->actuator_ctrlrange[2 * idx.motor[i] + 1];
  }
  int fl = Require(mj_name2id(m, mjOBJ_JOINT, "finger_left"), "joint", "finger_left");
  int fr = Require(mj_name2id(m, mjOBJ_JOINT, "finger_right"), "joint", "finger_right");
  idx.finger_left_qpos = m->jnt_qposadr[fl];
  idx.finger_right_qpos = m->jnt_qposadr[fr];
  idx.gripper_actuator = Require(mj_name2id(m, mjOBJ_ACTUATOR, "gripper"), "actuator", "gripper");
  idx.grip_site = Require(mj_name2id(m, mjOBJ_SITE, "grip_site"), "site", "grip_site");
  idx.hand_body = Require(mj_name2id(m, mjOBJ_BODY, "hand"), "body", "hand");
  idx.link0_body = Require(mj_name2id(m, mjOBJ_BODY, "link0"), "body", "link0");
  return idx;
}

void SetArmJoints(const mjModel* m, mjData* d, const PandaIndex& idx,
                  const std::array<double, 7>& q, double finger_opening) {
  (void)m;
  for (int i = 0; i < 7; ++i) {
    d->qpos[idx.qpos[i]] = q[i];
    d->qvel[idx.dof[i]] = 0;
  }
  d->qpos[idx.finger_left_qpos] = finger_opening;
  d->qpos[idx.finger_right_qpos] = finger_opening;
  d->ctrl[idx.gripper_actuator] = finger_opening;
}

OscController::OscController(const mjModel* m, const PandaIndex& idx, OscConfig config)
    : idx_(idx),
      config_(config),
      jac_(6 * m->nv, 0.0),
      minv_jt_(6 * m->nv, 0.0),
      vec_(m->nv, 0.0),
      mvec_(m->nv, 0.0) {}

void OscController::SetAction(const mjData* d, const Action& action) {
  const double* p = d->site_xpos + 3 * idx_.grip_site;
  const double* r = d->site_xmat + 9 * idx_.grip_site;
  double a[7];
  for (int i = 0; i < 7; ++i) a[i] = std::clamp(action[i], -1.0, 1.0);
  for (int i = 0; i < 3; ++i) goal_pos_[i] = p[i] + config_.max_dpos * a[i];
  // rotate the current orientation by the world-frame axis-angle delta
  double rotvec[3] = {config_.max_drot * a[3], config_.max_drot * a[4], config_.max_drot * a[5]};
  double angle = mju_norm3(rotvec);
  double qd[4] = {1, 0, 0, 0};
  if (angle > 1e-12) {
    double axis[3] = {rotvec[0] / angle, rotvec[1] / angle, rotvec[2] / angle};
    mju_axisAngle2Quat(qd, axis, angle);
  }
  double qc[4], qg[4];
  mju_mat2Quat(qc, r);
  mju_mulQuat(qg, qd, qc);
  mju_quat2Mat(goal_mat_, qg);
  gripper_ctrl_ = 0.02 * (1.0 - a[6]);
}

void OscController::SetGoal(const double pos[3], const double mat[9], double gripper) {
  mju_copy3(goal_pos_, pos);
  mju_copy(goal_mat_, mat, 9);
  gripper_ctrl_ = 0.02 * (1.0 - std::clamp(gripper, -1.0, 1.0));
}

void OscController::Apply(const mjModel* m, mjData* d) {
  const int nv = m->nv;
  mjtNum* jacp = jac_.data();
  mjtNum* jacr = jac_.data() + 3 * nv;
  mj_jacSite(m, d, jacp, jacr, idx_.grip_site);
  // X = M^-1 J^T, stored as 6 rows of length nv
  mj_solveM(m, d, minv_jt_.data(), jac_.data(), 6);

  // task-space inertia: Lambda = (J M^-1 J^T)^-1, only the arm's columns of J are non-zero
  Mat6 lambda_inv;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      double s = 0;
      for (int k = 0; k < 7; ++k) s += jac_[i * nv + idx_.dof[k]] * minv_jt_[j * nv + idx_.dof[k]];
      lambda_inv(i, j) = s;
    }
  }
  // J M^-1 J^T is symmetric positive definite away from singularities; a small diagonal
  // keeps its Cholesky factor well defined near them (cheaper than a pseudo-inverse every
  // 2 ms substep)
  lambda_inv.diagonal().array() += 1e-6;
  const Mat6 lambda = lambda_inv.llt().solve(Mat6::Identity());

  // end-effector velocity and pose error
  Vec6 vel = Vec6::Zero();
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 7; ++k) vel[i] += jac_[i * nv + idx_.dof[k]] * d->qvel[idx_.dof[k]];
  }
  const double* p = d->site_xpos + 3 * idx_.grip_site;
  const double* r = d->site_xmat + 9 * idx_.grip_site;
  double ori_err[3];
  OrientationError(goal_mat_, r, ori_err);
  const double kd_pos = 2.0 * std::sqrt(config_.kp_pos) * config_.damping_ratio;
  const double kd_ori = 2.0 * std::sqrt(config_.kp_ori) * config_.damping_ratio;
  Vec6 acc;
  for (int i = 0; i < 3; ++i) {
    acc[i] = config_.kp_pos * (goal_pos_[i] - p[i]) - kd_pos * vel[i];
    acc[3 + i] = config_.kp_ori * ori_err[i] - kd_ori * vel[3 + i];
  }
  Vec6 force = lambda * acc;

  // posture task, scaled by the joint-space inertia and projected into the null space:
  // tau_null = (I - J^T Jbar^T) M (kp (q0 - q) - kd qdot), Jbar^T = Lambda J M^-1
  std::fill(vec_.begin(), vec_.end(), 0.0);
  const double kd_null = 2.0 * std::sqrt(config_.kp_null);
  for (int k = 0; k < 7; ++k) {
    vec_[idx_.dof[k]] = config_.kp_null * (posture_[k] - d->qpos[idx_.qpos[k]]) -
                        kd_null * d->qvel[idx_.dof[k]];
  }
  // only the arm's rows of M (kp (q0 - q) - kd qdot) are read below: the posture task
  // drives the arm joints alone
  mj_mulM(m, d, mvec_.data(), vec_.data());
  Vec6 xt;  // J M^-1 tau0 = X tau0
  for (int i = 0; i < 6; ++i) {
    double s = 0;
    for (int k = 0; k < 7; ++k) s += minv_jt_[i * nv + idx_.dof[k]] * mvec_[idx_.dof[k]];
    xt[i] = s;
  }
  Vec6 jbar_t_tau = lambda * xt;

  for (int k = 0; k < 7; ++k) {
    const int dof = idx_.dof[k];
    double tau = d->qfrc_bias[dof] + mvec_[dof];
    for (int i = 0; i < 6; ++i) tau += jac_[i * nv + dof] * (force[i] - jbar_t_tau[i]);
    const double lim = idx_.torque_limit[k];
    d->ctrl[idx_.motor[k]] = std::clamp(tau, -lim, lim);
  }
  d->ctrl[idx_.gripper_actuator] = gripper_ctrl_;
}

double SolveIk(const mjModel* m, mjData* d, const PandaIndex& idx, const double pos[3],
               const double mat[9], std::array<double, 7>& q, int iterations) {
  const int nv = m->nv;
  std::vector<mjtNum> jac(6 * nv);
  double pos_err = 1e9;
  for (int it = 0; it < iterations; ++it) {
    for (int k = 0; k < 7; ++k) d->qpos[idx.qpos[k]] = q[k];
    mj_kinematics(m, d);
    mj_comPos(m, d);
    const double* p = d->site_xpos + 3 * idx.grip_site;
    const double* r = d->site_xmat + 9 * idx.grip_site;
    Vec6 err;
    for (int i = 0; i < 3; ++i) err[i] = pos[i] - p[i];
    double oe[3];
    OrientationError(mat, r, oe);
    for (int i = 0; i < 3; ++i) err[3 + i] = oe[i];
    pos_err = err.head<3>().norm();
    if (pos_err < 1e-5 && err.tail<3>().norm() < 1e-4) break;
    mj_jacSite(m, d, jac.data(), jac.data() + 3 * nv, idx.grip_site);
    Eigen::Matrix<double, 6, 7> j;
    for (int i = 0; i < 6; ++i)
      for (int k = 0; k < 7; ++k) j(i, k) = jac[i * nv + idx.dof[k]];
    const double damping = 1e-3;
    Eigen::Matrix<double, 7, 1> dq =
        j.transpose() * (j * j.transpose() + damping * Mat6::Identity()).ldlt().solve(err);
    for (int k = 0; k < 7; ++k) {
      int jid = -1;
      for (int jj = 0; jj < m->njnt; ++jj)
        if (m->jnt_qposadr[jj] == idx.qpos[k]) jid = jj;
      q[k] = std::clamp(q[k] + dq[k], m->jnt_range[2 * jid], m->jnt_range[2 * jid + 1]);
    }
  }
  return pos_err;
}

}  // namespace fdb::sim
