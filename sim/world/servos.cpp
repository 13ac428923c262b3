#include "sim/world/servos.hpp"

#include <algorithm>

namespace fogbot::sim::world_internal {
namespace {

constexpr double kServoGainLeg = 20.0;  // 1/s: velocity = gain * position error
constexpr double kServoGainArm = 10.0;
constexpr double kLegServoMaxRadps = 4.0;
constexpr double kArmServoMaxRadps = 3.0;
constexpr double kLegServoMaxNm = 80.0;  // both legs together
constexpr double kArmServoMaxNm = 30.0;  // per shoulder axis

}  // namespace

void configure_servos(OdeScene& o) {
  for (dJointID j : {o.hip, o.knee}) dJointSetHingeParam(j, dParamFMax, kLegServoMaxNm);
  for (dJointID shoulder : o.shoulder) {
    dJointSetUniversalParam(shoulder, dParamFMax, kArmServoMaxNm);
    dJointSetUniversalParam(shoulder, dParamFMax2, kArmServoMaxNm);
  }
}

void drive_actuators(OdeScene& o, const ActuatorCommand& command) {
  for (size_t i = 0; i < 2; ++i) dJointAddHingeTorque(o.wheel_joint[i], command.wheel_torque_nm[i]);
  const auto leg_velocity = [](double target, double current) {
    return std::clamp(kServoGainLeg * (target - current), -kLegServoMaxRadps, kLegServoMaxRadps);
  };
  dJointSetHingeParam(o.hip, dParamVel, leg_velocity(command.hip_target_rad, o.hip_angle()));
  // The knee hinge measures shin-relative-to-thigh about +y, which is minus the knee angle.
  dJointSetHingeParam(o.knee, dParamVel, -leg_velocity(command.knee_target_rad, o.knee_angle()));
  for (size_t i = 0; i < 2; ++i) {
    const ArmAngles now = o.arm_angles(i);
    const ArmAngles& target = command.arm_targets[i];
    const auto arm_velocity = [](double t, double c) {
      return std::clamp(kServoGainArm * (t - c), -kArmServoMaxRadps, kArmServoMaxRadps);
    };
    dJointSetUniversalParam(o.shoulder[i], dParamVel, arm_velocity(target.yaw_rad, now.yaw_rad));
    dJointSetUniversalParam(o.shoulder[i], dParamVel2, arm_velocity(target.pitch_rad, now.pitch_rad));
  }
}

}  // namespace fogbot::sim::world_internal
