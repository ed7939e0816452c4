#include "quietstep/robot/touchdown_monitor.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace quietstep::robot {

TouchdownMonitor::TouchdownMonitor(const mjModel* model, std::vector<int> foot_geoms, TouchdownMonitorConfig config)
    : config_(config), dt_(model->opt.timestep) {
  if (!(config.min_air_time_s >= 0.0 && config.force_window_s > 0.0))
    throw std::invalid_argument("touchdown monitor: min_air_time_s must be >= 0 and force_window_s > 0");
  // Whole physics steps; the epsilon keeps 0.030 / 0.001 at 30, not 31.
  min_air_steps_ = static_cast<int>(std::ceil(config.min_air_time_s / dt_ - 1e-9));
  window_steps_ = std::max(1, static_cast<int>(std::lround(config.force_window_s / dt_)));
  for (int geom : foot_geoms) {
    if (geom < 0 || geom >= model->ngeom) throw std::invalid_argument("touchdown monitor: bad geom id");
    FootTrack foot;
    foot.geom = geom;
    feet_.push_back(foot);
  }
}

std::vector<TouchdownMonitor::FootContact> TouchdownMonitor::scanContacts(const mjModel* model,
                                                                        const mjData* data) const {
  std::vector<FootContact> contacts(feet_.size());
  for (int c = 0; c < data->ncon; ++c) {
    const mjContact& con = data->contact[c];
    for (size_t l = 0; l < feet_.size(); ++l) {
      if (con.geom1 != feet_[l].geom && con.geom2 != feet_[l].geom) continue;
      mjtNum force_contact_frame[6];
      mj_contactForce(model, data, c, force_contact_frame);
      contacts[l].normal_force += force_contact_frame[0];
      if (contacts[l].first_contact < 0) contacts[l].first_contact = c;
    }
  }
  return contacts;
}

void TouchdownMonitor::update(const mjModel* model, mjData* data) {
  const std::vector<FootContact> contacts = scanContacts(model, data);
  for (size_t l = 0; l < feet_.size(); ++l) {
    FootTrack& foot = feet_[l];
    if (contacts[l].first_contact >= 0) {
      if (foot.steps_without_contact >= min_air_steps_) {
        events_.push_back(makeEvent(model, data, static_cast<int>(l), contacts[l].first_contact));
        foot.open_event = static_cast<int>(events_.size()) - 1;
      }
      foot.steps_without_contact = 0;
    } else {
      // Capped: only "at least min_air_steps_" matters, and the counter must not overflow.
      foot.steps_without_contact = std::min(foot.steps_without_contact + 1, min_air_steps_);
    }
    updateForceWindow(foot, contacts[l].normal_force);
    mjtNum velocity[6];  // angular, then linear; world orientation, at the geom centre
    mj_objectVelocity(model, data, mjOBJ_GEOM, foot.geom, velocity, 0);
    foot.last_velocity_world = Vec3(velocity + 3);
  }
}

TouchdownEvent TouchdownMonitor::makeEvent(const mjModel* model, mjData* data, int leg, int contact) const {
  const FootTrack& foot = feet_[leg];
  const mjContact& con = data->contact[contact];
  // frame[0:3] is the normal, pointing from geom1 to geom2; flip it to point from the surface to the foot.
  const Vec3 normal(con.frame[0], con.frame[1], con.frame[2]);
  const Vec3 surface_to_foot = con.geom2 == foot.geom ? normal : Vec3(-normal);
  const Vec3& v = foot.last_velocity_world;
  const double v_along = v.dot(surface_to_foot);
  TouchdownEvent e;
  e.time_s = data->time - model->opt.timestep;  // mj_step already advanced the clock
  e.leg = leg;
  e.normal_speed_mps = -v_along;
  e.tangential_speed_mps = (v - v_along * surface_to_foot).norm();
  e.foot_position_world = Vec3(data->geom_xpos + 3 * foot.geom);
  e.normal_world = surface_to_foot;
  e.effective_mass_kg =
      effectiveMassAlong(model, data, model->geom_bodyid[foot.geom], e.foot_position_world, surface_to_foot);
  return e;
}

void TouchdownMonitor::updateForceWindow(FootTrack& foot, double normal_force) {
  if (foot.open_event >= 0) {
    TouchdownEvent& e = events_[foot.open_event];
    const double rate = (normal_force - foot.last_normal_force) / dt_;
    e.peak_normal_force_n = std::max(e.peak_normal_force_n, normal_force);
    e.peak_force_rate_nps = std::max(e.peak_force_rate_nps, std::abs(rate));
    e.mean_square_force_rate = (e.mean_square_force_rate * e.window_steps + rate * rate) / (e.window_steps + 1);
    if (++e.window_steps >= window_steps_) foot.open_event = -1;
  }
  foot.last_normal_force = normal_force;
}

double effectiveMassAlong(const mjModel* model, mjData* data, int body, const Vec3& point_world,
                          const Vec3& direction_world) {
  const int nv = model->nv;
  std::vector<mjtNum> jac_position(3 * nv), jac_rotation(3 * nv), jt_n(nv), minv_jt_n(nv);
  mj_jac(model, data, jac_position.data(), jac_rotation.data(), point_world.data(), body);
  for (int i = 0; i < nv; ++i) {
    jt_n[i] = 0.0;
    for (int k = 0; k < 3; ++k) jt_n[i] += jac_position[k * nv + i] * direction_world[k];
  }
  mj_solveM(model, data, minv_jt_n.data(), jt_n.data(), 1);
  double inverse_mass = 0.0;  // nᵀ J M⁻¹ Jᵀ n
  for (int i = 0; i < nv; ++i) inverse_mass += jt_n[i] * minv_jt_n[i];
  return inverse_mass > 0.0 ? 1.0 / inverse_mass : std::numeric_limits<double>::infinity();
}

}  // namespace quietstep::robot
