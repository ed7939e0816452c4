#pragma once
// Touchdown events of the feet in the simulator, for the impact-noise proxy of
// docs/references.md [noise-proxy] (a simulation proxy, dB(rel); never dBA).
//
// A touchdown is the first physics step at which a foot geom has a contact after at least
// `min_air_time_s` (30 ms) with none. Per event: the foot's approach speed along the contact
// normal and its tangential speed on the step *before* contact, the effective mass of the
// robot at the foot along the normal, 1 / (nᵀ J M⁻¹ Jᵀ n), and the peak normal force and
// force rate over the following `force_window_s` (20 ms).
#include <vector>

#include "quietstep/common/types.h"

struct mjModel_;
struct mjData_;

namespace quietstep::robot {

struct TouchdownEvent {
  double time_s = 0.0;                // simulation time of the state in which the contact appeared
  int leg = 0;                        // index into the monitored geoms (Leg order for the robot)
  double normal_speed_mps = 0.0;      // foot geom velocity · normal, > 0 moving into the surface
  double tangential_speed_mps = 0.0;  // |foot geom velocity - its normal part|
  double effective_mass_kg = 0.0;     // 1 / (nᵀ J M⁻¹ Jᵀ n), J the point Jacobian at the geom centre
  Vec3 foot_position_world = Vec3::Zero();  // geom centre at contact
  Vec3 normal_world = Vec3::UnitZ();        // contact normal, pointing from the surface to the foot
  // Over the force window (the contact step and those after it):
  double peak_normal_force_n = 0.0;
  double peak_force_rate_nps = 0.0;         // max |dF_n/dt|, backward difference per physics step
  double mean_square_force_rate = 0.0;      // mean of (dF_n/dt)² over the window's steps, (N/s)²
  int window_steps = 0;                     // physics steps seen so far (< full window at the run's end)
};

struct TouchdownMonitorConfig {
  double min_air_time_s = 0.030;  // no contact for this long before a contact counts
  double force_window_s = 0.020;  // after the touchdown, for the peak force and force rate
};

class TouchdownMonitor {
 public:
  TouchdownMonitor() = default;
  // `foot_geoms`: the geom ids to watch; event.leg is the position in this list.
  TouchdownMonitor(const mjModel_* model, std::vector<int> foot_geoms, TouchdownMonitorConfig config = {});

  // Call once after every mj_step: mjData then holds the contacts, velocities and mass matrix
  // of the state the step started from (mj_step integrates after its forward pass). A foot in
  // contact at the first update is not a touchdown (its air time starts at zero).
  void update(const mjModel_* model, mjData_* data);

  const std::vector<TouchdownEvent>& events() const { return events_; }

 private:
  struct FootTrack {
    int geom = -1;
    int steps_without_contact = 0;
    Vec3 last_velocity_world = Vec3::Zero();  // of the previous update (the step before contact)
    double last_normal_force = 0.0;
    int open_event = -1;                      // index in events_ while its force window runs
  };
  struct FootContact {
    int first_contact = -1;  // index in data->contact
    double normal_force = 0.0;
  };
  std::vector<FootContact> scanContacts(const mjModel_* model, const mjData_* data) const;
  TouchdownEvent makeEvent(const mjModel_* model, mjData_* data, int leg, int contact) const;
  void updateForceWindow(FootTrack& foot, double normal_force);

  TouchdownMonitorConfig config_;
  double dt_ = 0.001;
  int min_air_steps_ = 30, window_steps_ = 20;
  std::vector<FootTrack> feet_;
  std::vector<TouchdownEvent> events_;
};

// Effective mass of the system at a world point of a body along a unit direction:
// 1 / (nᵀ J M⁻¹ Jᵀ n), with the mass matrix factorisation (qLD) of `data`'s last forward pass.
double effectiveMassAlong(const mjModel_* model, mjData_* data, int body, const Vec3& point_world,
                          const Vec3& direction_world);

}  // namespace quietstep::robot
