// Internal to World: the actuators. The wheels take torque; the hips, knees and shoulders are
// position servos modelled as ODE velocity motors, v = gain * (target - measured), clamped, with a
// torque limit, as HEBI X-series modules run position control internally above 1 kHz.
#pragma once

#include "sim/balance_law.hpp"
#include "sim/world/ode_scene.hpp"

namespace fogbot::sim::world_internal {

/// Sets the servos' torque limits (once, after build_robot()).
void configure_servos(OdeScene& scene);

/// Applies the actuator commands for the next physics step.
void drive_actuators(OdeScene& scene, const ActuatorCommand& command);

}  // namespace fogbot::sim::world_internal
