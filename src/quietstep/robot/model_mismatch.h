#pragma once
// Differences between the simulated robot and the controller's model, applied to the
// simulator's mjModel after loading: a payload the controller does not know about, a
// trunk heavier or lighter than modelled, a shifted trunk COM, another foot friction.
#include "quietstep/common/types.h"

struct mjModel_;
struct mjData_;

namespace quietstep::robot {

struct ModelMismatch {
  double payload_mass = 0.0;                 // kg, a point mass rigidly fixed to the trunk
  Vec3 payload_position = Vec3(0, 0, 0.06);  // m, trunk frame (default: on the back plate)
  double trunk_mass_delta = 0.0;             // kg, added to the trunk (inertia scaled with it)
  Vec3 com_offset = Vec3::Zero();            // m, shift of the trunk COM, trunk frame
  double foot_friction = 0.0;                // sliding friction of the feet (they have contact priority); 0 = keep

  bool any() const;
  // Throws std::invalid_argument naming the bad field.
  void validate() const;
};

// Applies the mismatch to the trunk body `trunk` and the foot geoms, then recomputes
// the model's derived constants. Throws std::invalid_argument on a bad mismatch.
void applyModelMismatch(const ModelMismatch& mismatch, mjModel_* model, mjData_* data, int trunk,
                        const int* foot_geoms, int num_feet);

}  // namespace quietstep::robot
