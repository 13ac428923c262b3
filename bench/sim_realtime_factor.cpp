// fogbot-bench-sim-rtf: real-time factor of the simulated robot (ODE physics at 1 kHz + the 200 Hz
// balance controller), alone and with the camera rendering at 15 Hz. Prints JSON: median and spread
// over repeats, and the ratio of the camera run to the physics-only baseline measured in the same run.
// Usage: fogbot-bench-sim-rtf [simulated seconds per repeat, default 20] [repeats, default 5]
//                             [solver iterations, default: the SceneConfig default]
#include <algorithm>
#include <array>
#include <cmath>
#include <chrono>
#include <ctime>
#include <cstdlib>
#include <iostream>
#include <vector>

#include <nlohmann/json.hpp>
#include <ode/ode.h>

#include "common/percentiles.hpp"
#include "sim/world.hpp"

namespace {

struct Stats {
  double median = 0.0, min = 0.0, max = 0.0;
};

Stats stats(const std::vector<double>& v) {
  const fogbot::stats::Percentiles p = fogbot::stats::summarize(v);  // nearest-rank median
  return {p.median, p.min, p.max};
}

struct Rtf {
  double wall = 0.0;
  double cpu = 0.0;
};

Rtf run_once(double seconds, bool camera, int iterations, uint64_t seed) {
  fogbot::sim::SceneConfig config;
  config.seed = seed;
  config.camera = camera;
  config.camera_rate_hz = 15.0;
  if (iterations > 0) config.solver_iterations = iterations;
  fogbot::sim::World world(config);
  fogbot::sim::BalancerCommand command;
  command.linear_mps = 0.2;  // a 0.67 m radius circle: moving, away from the table 2 m ahead
  command.yaw_rate_radps = 0.3;
  world.set_command(command);
  const auto end_us = static_cast<int64_t>(seconds * 1e6);
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  while (world.time_us() < end_us) {
    world.step(5000);
    if (world.camera_due()) {
      const fogbot::sim::CameraFrame frame = world.render();
      if (frame.image.empty()) std::abort();
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return {seconds / wall, seconds / cpu};
}

/// Baseline: a bare two-wheeled pendulum (chassis + two wheels on hinges, sphere
/// contacts with the floor, ODE QuickStep at 1 kHz, a PD balance law at 200 Hz), on the same solver
/// settings, so the robot's cost is stated relative to it.
Rtf pendulum_once(double seconds, int iterations) {
  dInitODE2(0);
  dWorldID world = dWorldCreate();
  dJointGroupID contacts = dJointGroupCreate(0);
  dWorldSetGravity(world, 0.0, 0.0, -9.81);
  dWorldSetQuickStepNumIterations(world, iterations);
  dGeomID ground = dCreatePlane(nullptr, 0.0, 0.0, 1.0, 0.0);
  dMass mass;
  dBodyID chassis = dBodyCreate(world);
  dMassSetBoxTotal(&mass, 11.6, 0.2, 0.3, 0.6);
  dBodySetMass(chassis, &mass);
  dBodySetPosition(chassis, 0.0, 0.0, 0.1 + 0.45);
  std::array<dBodyID, 2> wheel{};
  std::array<dGeomID, 2> geom{};
  std::array<dJointID, 2> hinge{};
  for (int i = 0; i < 2; ++i) {
    const double y = i == 0 ? 0.215 : -0.215;
    wheel[static_cast<size_t>(i)] = dBodyCreate(world);
    dMassSetCylinderTotal(&mass, 0.6, 2, 0.1, 0.05);
    dBodySetMass(wheel[static_cast<size_t>(i)], &mass);
    dBodySetPosition(wheel[static_cast<size_t>(i)], 0.0, y, 0.1);
    geom[static_cast<size_t>(i)] = dCreateSphere(nullptr, 0.1);
    dGeomSetBody(geom[static_cast<size_t>(i)], wheel[static_cast<size_t>(i)]);
    hinge[static_cast<size_t>(i)] = dJointCreateHinge(world, nullptr);
    dJointAttach(hinge[static_cast<size_t>(i)], wheel[static_cast<size_t>(i)], chassis);
    dJointSetHingeAnchor(hinge[static_cast<size_t>(i)], 0.0, y, 0.1);
    dJointSetHingeAxis(hinge[static_cast<size_t>(i)], 0.0, 1.0, 0.0);
  }
  double torque = 0.0;
  const auto steps = static_cast<int64_t>(seconds * 1000.0);
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  for (int64_t k = 0; k < steps; ++k) {
    if (k % 5 == 0) {
      const dReal* r = dBodyGetRotation(chassis);
      const dReal* w = dBodyGetAngularVel(chassis);
      const double pitch = std::asin(-r[8]);
      torque = std::clamp(60.0 * pitch + 7.0 * w[1], -24.0, 24.0);
    }
    for (int i = 0; i < 2; ++i) {
      dJointAddHingeTorque(hinge[static_cast<size_t>(i)], torque / 2.0);
      std::array<dContactGeom, 4> g{};
      const int n = dCollide(geom[static_cast<size_t>(i)], ground, 4, g.data(), sizeof(dContactGeom));
      for (int c = 0; c < n; ++c) {
        dContact contact{};
        contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
        contact.surface.mu = 1.0;
        contact.surface.soft_erp = 0.2;
        contact.surface.soft_cfm = 1e-5;
        contact.geom = g[static_cast<size_t>(c)];
        dJointAttach(dJointCreateContact(world, contacts, &contact), wheel[static_cast<size_t>(i)], nullptr);
      }
    }
    dWorldQuickStep(world, 0.001);
    dJointGroupEmpty(contacts);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  for (dGeomID g : geom) dGeomDestroy(g);
  dGeomDestroy(ground);
  dJointGroupDestroy(contacts);
  dWorldDestroy(world);
  return {seconds / wall, seconds / cpu};
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 20.0;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  const int iterations = argc > 3 ? std::atoi(argv[3]) : 0;
  if (seconds <= 0.0 || repeats < 1 || iterations < 0) {
    std::cerr << "usage: fogbot-bench-sim-rtf [seconds > 0] [repeats >= 1] [iterations >= 0]\n";
    return 2;
  }
  std::vector<double> physics, with_camera, physics_cpu, with_camera_cpu, pendulum, pendulum_cpu;
  const int solver = iterations > 0 ? iterations : fogbot::sim::SceneConfig{}.solver_iterations;
  for (int r = 0; r < repeats; ++r) {
    const Rtf base = pendulum_once(seconds, solver);
    pendulum.push_back(base.wall);
    pendulum_cpu.push_back(base.cpu);
    const Rtf a = run_once(seconds, false, iterations, static_cast<uint64_t>(r + 1));
    const Rtf b = run_once(seconds, true, iterations, static_cast<uint64_t>(r + 1));
    physics.push_back(a.wall);
    physics_cpu.push_back(a.cpu);
    with_camera.push_back(b.wall);
    with_camera_cpu.push_back(b.cpu);
  }
  const Stats p = stats(physics);
  const Stats c = stats(with_camera);
  const Stats pc = stats(physics_cpu);
  const Stats cc = stats(with_camera_cpu);
  const Stats bp = stats(pendulum);
  const Stats bc = stats(pendulum_cpu);
  nlohmann::json j;
  j["benchmark"] = "sim_realtime_factor";
  j["simulated_s_per_repeat"] = seconds;
  j["repeats"] = repeats;
  j["solver_iterations"] = iterations > 0 ? iterations : fogbot::sim::SceneConfig{}.solver_iterations;
  j["physics_and_control"] = {{"rtf_median", p.median}, {"rtf_min", p.min}, {"rtf_max", p.max}};
  j["with_camera_15hz"] = {{"rtf_median", c.median}, {"rtf_min", c.min}, {"rtf_max", c.max}};
  j["physics_and_control_cpu_time"] = {{"rtf_median", pc.median}, {"rtf_min", pc.min}, {"rtf_max", pc.max}};
  j["with_camera_15hz_cpu_time"] = {{"rtf_median", cc.median}, {"rtf_min", cc.min}, {"rtf_max", cc.max}};
  j["load_note"] = "wall-clock RTF depends on other processes; *_cpu_time divides by this process's CPU time";
  j["baseline_two_wheel_pendulum"] = {{"rtf_median", bp.median}, {"rtf_min", bp.min}, {"rtf_max", bp.max}};
  j["baseline_two_wheel_pendulum_cpu_time"] = {{"rtf_median", bc.median}, {"rtf_min", bc.min}, {"rtf_max", bc.max}};
  j["robot_over_pendulum_ratio_cpu"] = pc.median / bc.median;
  j["camera_over_physics_ratio"] = c.median / p.median;
  j["target_rtf"] = 150.0;
  std::cout << j.dump(2) << "\n";
  return 0;
}
