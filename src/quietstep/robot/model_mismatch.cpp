#include "quietstep/robot/model_mismatch.h"

#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace quietstep::robot {

namespace {

// Inertia of a point mass at `offset` from the reference point (parallel-axis term).
Mat3 pointInertia(double mass, const Vec3& offset) {
  return mass * (offset.squaredNorm() * Mat3::Identity() - offset * offset.transpose());
}

// Full inertia matrix about the body COM in the body frame, from MuJoCo's principal form.
Mat3 bodyInertia(const mjModel* m, int body) {
  const Quat q(m->body_iquat[4 * body], m->body_iquat[4 * body + 1], m->body_iquat[4 * body + 2],
               m->body_iquat[4 * body + 3]);
  const Mat3 R = q.normalized().toRotationMatrix();
  const Vec3 diag(m->body_inertia + 3 * body);
  return R * diag.asDiagonal() * R.transpose();
}

// Stores a symmetric inertia in MuJoCo's principal form (diagonal + rotation).
void setBodyInertia(mjModel* m, int body, const Mat3& inertia) {
  Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia);
  Mat3 axes = eig.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) *= -1.0;  // a rotation, not a reflection
  const Quat q(axes);
  m->body_iquat[4 * body] = q.w();
  m->body_iquat[4 * body + 1] = q.x();
  m->body_iquat[4 * body + 2] = q.y();
  m->body_iquat[4 * body + 3] = q.z();
  for (int k = 0; k < 3; ++k) m->body_inertia[3 * body + k] = eig.eigenvalues()[k];
}

void addPayload(mjModel* m, int body, double payload, const Vec3& position) {
  const double mass = m->body_mass[body];
  const Vec3 com(m->body_ipos + 3 * body);
  const double total = mass + payload;
  const Vec3 new_com = (mass * com + payload * position) / total;
  const Mat3 inertia = bodyInertia(m, body) + pointInertia(mass, com - new_com) + pointInertia(payload, position - new_com);
  m->body_mass[body] = total;
  for (int k = 0; k < 3; ++k) m->body_ipos[3 * body + k] = new_com[k];
  setBodyInertia(m, body, inertia);
}

void scaleMass(mjModel* m, int body, double delta) {
  const double scale = (m->body_mass[body] + delta) / m->body_mass[body];
  m->body_mass[body] *= scale;
  for (int k = 0; k < 3; ++k) m->body_inertia[3 * body + k] *= scale;
}

}  // namespace

bool ModelMismatch::any() const {
  return payload_mass != 0.0 || trunk_mass_delta != 0.0 || !com_offset.isZero() || foot_friction != 0.0;
}

void ModelMismatch::validate() const {
  if (!(payload_mass >= 0.0 && payload_mass <= 10.0)) throw std::invalid_argument("mismatch.payload_mass must be in [0, 10] kg");
  if (!(payload_position.allFinite() && payload_position.norm() <= 0.5))
    throw std::invalid_argument("mismatch.payload_position must be within 0.5 m of the trunk origin");
  if (!(std::abs(trunk_mass_delta) <= 3.0)) throw std::invalid_argument("mismatch.trunk_mass_delta must be in [-3, 3] kg");
  if (!(com_offset.allFinite() && com_offset.norm() <= 0.1))
    throw std::invalid_argument("mismatch.com_offset must be within 0.1 m");
  if (!(foot_friction >= 0.0 && foot_friction <= 5.0)) throw std::invalid_argument("mismatch.foot_friction must be in [0, 5]");
}

void applyModelMismatch(const ModelMismatch& mm, mjModel* m, mjData* d, int trunk, const int* foot_geoms,
                        int num_feet) {
  mm.validate();
  if (mm.trunk_mass_delta != 0.0) scaleMass(m, trunk, mm.trunk_mass_delta);
  for (int k = 0; k < 3; ++k) m->body_ipos[3 * trunk + k] += mm.com_offset[k];
  if (mm.payload_mass > 0.0) addPayload(m, trunk, mm.payload_mass, mm.payload_position);
  if (mm.foot_friction > 0.0)
    for (int f = 0; f < num_feet; ++f) m->geom_friction[3 * foot_geoms[f]] = mm.foot_friction;
  mj_setConst(m, d);
}

}  // namespace quietstep::robot
