// The Electro-AmphiBot as a floating-base chain (docs/physics.md sections 1 and 3): head (body 0,
// frame at the nose, x forward, z up), m2 (body 1, frame at joint 1) and m3 + caudal fin
// (body 2, frame at joint 2), joints about z. Neutrally buoyant: each segment's mass is the
// water density times its volume (boxes of width x height; the fin a thin plate), centre of
// mass at the segment's geometric centre, inertia of a uniform box. The mass segments follow the
// modules: each module's front 20 mm sits ahead of its joint axis, as on the robot (defaults:
// head 0-130 mm, m2 130-220, m3 220-310, fin 310-390).
#pragma once

#include "efish/dynamics/chain.h"
#include "efish/hydro/fluid.h"
#include "efish/model/robot_geometry.h"

namespace efish::model {

struct MassSegments {
  double head_end_m;  ///< end of the head module behind the nose: joint1 - 0.02 m
  double m2_end_m;    ///< end of m2: joint2 - 0.02 m (m3 ends at fin_start_m)
};

/// The segments of a robot (each module begins 20 mm ahead of its joint axis); an InputError
/// unless joint1_m > 0.02 m.
MassSegments MassSegmentsOf(const RobotGeometry& geometry);

dynamics::Model AmphiBotChain(const RobotGeometry& geometry, double density_kg_m3);

/// The slices of the same segments on the same bodies (box sections width x height, the fin a
/// thin plate of the full height), `slices_per_module` per module, the trailing edge at the tail
/// tip, the nose at the head's origin.
hydro::Geometry AmphiBotHydro(const RobotGeometry& geometry, int slices_per_module = 8);

}  // namespace efish::model
