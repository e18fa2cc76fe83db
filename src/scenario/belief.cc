#include "knuckle/scenario/belief.h"

#include <cmath>

namespace knuckle {

BeliefModel resolved_belief_model(const Scenario& s) {
  if (s.belief.model != BeliefModel::automatic) return s.belief.model;
  if (s.gripper.enabled) return BeliefModel::eq1;  // its contact model and hold plan are Eq. 1's
  const PlantParams& p = s.plant;
  const bool beyond = p.stiffening_at_90deg > 0 || p.sealed_psi_per_deg > 0 || (p.gravity && p.medium == Medium::air);
  return beyond ? BeliefModel::plant : BeliefModel::eq1;
}

StaticTerms plant_static_terms(const Scenario& s) {
  StaticTerms t;
  t.stiffening_at_90deg = s.plant.stiffening_at_90deg;
  t.sealed_psi_per_deg = s.plant.sealed_psi_per_deg;
  if (!s.plant.gravity) return t;
  const FingerParams& f = s.finger;
  const double medium = s.plant.medium == Medium::water ? kWaterDensityKgM3 : 0.0;
  t.link_weight_n = Joints::Zero(f.knuckles());
  for (int j = 0; j < f.knuckles(); ++j) {
    const double l = f.link_length_mm[j] * 1e-3, r = f.link_radius_mm[j] * 1e-3;  // m
    const double volume = M_PI * r * r * l + 4.0 / 3.0 * M_PI * r * r * r;  // a capsule, m³
    t.link_weight_n[j] = (kLinkDensityKgM3 - medium) * volume * kGravityM_S2;
  }
  return t;
}

Belief nominal_belief(const Scenario& s) {
  Belief b;
  b.finger = s.finger;
  b.goal = s.goal;
  b.problem = s.problem;
  b.terminal_penalty_per_deg = s.planner.terminal_penalty_per_deg;
  b.step_penalty_nmm = s.planner.step_penalty_nmm;
  b.expected_step_costs = s.planner.expected_step_costs;
  b.noise_aware_target = s.planner.experimental.noise_aware_target;
  b.stiffness_sd = Joints::Zero(s.finger.knuckles());
  b.aim_inside_sd = s.belief.aim_inside_sd;
  b.finger.statics = resolved_belief_model(s) == BeliefModel::plant ? plant_static_terms(s) : StaticTerms{};
  return b;
}

Belief planner_belief(const Scenario& s, bool world_redraws_per_action) {
  Belief b = nominal_belief(s);
  b.finger.sigma = s.belief.sigma ? *s.belief.sigma : world_redraws_per_action ? s.finger.sigma : 0.0;
  return b;
}

}  // namespace knuckle
