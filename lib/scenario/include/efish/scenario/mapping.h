// Scenario -> model: the values the physics modules take, built from a parsed scenario (the
// robot description, the scene, the element sizes, the gait, the free-space table's recipe).
#pragma once

#include <array>
#include <cmath>
#include <memory>

#include "efish/control/cpg.h"
#include "efish/electric/electric_model.h"
#include "efish/electric/free_space.h"
#include "efish/electric/meshing.h"
#include "efish/model/robot_geometry.h"
#include "efish/model/scene.h"
#include "efish/scenario/scenario.h"

namespace efish::scenario {

/// The robot description of `robot.body` and `robot.electrodes`, validated (InputError naming
/// the rule; ParseScenario has already checked it for a parsed scenario).
model::RobotGeometry RobotGeometryOf(const Scenario& scenario);

/// The water, tank, objects and free-standing electrodes as exact shapes.
model::Scene SceneOf(const Scenario& scenario);

/// The scenario's element sizes (tank and objects, robot).
electric::ElectricMeshing MeshingOf(const Scenario& scenario);

/// The start pose of the nose and the start joint angles [rad].
Pose2 StartPoseOf(const Scenario& scenario);
std::array<double, 2> StartJointsOf(const Scenario& scenario);

control::GaitCommand CommandOf(const GaitOptions& gait);

/// The fastest decay rate [1/s] of the joints' PD loop (control.kp, control.kd) linearised at
/// the start joints, the head free, the fluid's added mass folded in (docs/simulator.md): the
/// largest |eigenvalue| of the joints' effective inertia against the PD stiffness and damping.
/// RK4 is stable for dt below 2.785 / rate; the scenario accepts dt up to 2 / rate.
double JointLoopRate(const Scenario& scenario);

/// contact: slide: the fastest rate [1/s] of the contact springs, dampers and friction
/// (simulation.contact_*) on the robot's rigid mass m: the springs and dampers of one whole side
/// in a wall's skin (sqrt(k L / m), c L / m) and the friction's stiffness on a body held
/// against a wall (mu F / (v_s m) at F = 1 N; docs/contact.md). The scenario accepts dt up to
/// 2 / rate.
double ContactRate(const Scenario& scenario);

/// The robot's axis height above the floor for the 3-D model [m].
double AxisHeightOf(const Scenario& scenario);

/// The height of a field map's plane [m]: `z` when given (not NaN), else the robot's axis in 3-D
/// and 0 in 2-D (the 2-D model has no height).
double FieldPlaneHeightOf(const Scenario& scenario, double z = std::nan(""));

/// The scenario's electric model (`electric.model`): the 2-D BEM or the 3-D one, on the scene
/// and the robot (none without `robot.present`); `dense`: the reference solver at every solve,
/// else the step solver (the scene factored once).
std::unique_ptr<electric::ElectricModel> ElectricModelOf(const Scenario& scenario, bool dense);
/// The 3-D model's options of ElectricModelOf (`electric.mesh_3d`, the tank's depth, the axis).
electric::Bem3dModel::Options Bem3dOptionsOf(const Scenario& scenario, bool dense);

/// The scenario's free-space table options: its gait, its electric model's mesh sizes (and
/// solver in 3-D), conductivity and eta (the alpha grid is left empty for the caller, samples per
/// period at the default).
electric::FreeSpaceOptions FreeSpaceOptionsOf(const Scenario& scenario);

}  // namespace efish::scenario
