// Verification of the multibody dynamics (docs/physics.md section 3): each check returns its
// measured figure; the report command writes them, the tests assert them.
#pragma once

#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "efish/dynamics/chain.h"
#include "efish/validation/verdict.h"

namespace efish::validation {

/// A random serial chain of `links` bodies after the floating base: random joint axes, tree
/// transforms, masses, centres of mass and inertias.
dynamics::Model RandomChain(int links, std::mt19937& rng);

/// A random state (orientation, velocities, joint angles).
dynamics::State RandomState(const dynamics::Model& model, std::mt19937& rng, double speed = 1.0);

struct DynamicsReport {
  std::string model;
  double roundtrip_error = 0;      ///< max |ABA(RNEA(qdd)) - qdd| and head acceleration
  double aba_vs_crba_error = 0;    ///< max |ABA - H^-1 (tau - C)|, relative
  double mass_symmetry_error = 0;  ///< max |H - H^T|
  double mass_min_eigenvalue = 0;
  double energy_drift = 0;       ///< vacuum, zero torques, 10 s RK4 dt = 1 ms, relative
  double momentum_drift = 0;     ///< same run, |h(T) - h(0)| / |h(0)|
  double rk4_order = 0;          ///< observed order of RK4 (pairwise, finest pair)
  double symplectic_order = 0;   ///< observed order of the semi-implicit Euler scheme
  double work_energy_error = 0;  ///< |dE - W| / W with sinusoidal torques
  double com_drift_m = 0;        ///< internal torques from rest: max |com(t) - com(0)|
  double planarity_error = -1;   ///< planar chains only: max out-of-plane motion (-1: n/a)
};

/// Runs every check on `model` (planar = joints about z and planar inertias).
DynamicsReport CheckDynamics(const std::string& name, const dynamics::Model& model, bool planar,
                             unsigned seed = 1);

/// Each check against its bound (the ones the tests assert), named with the model.
std::vector<Verdict> Verdicts(const DynamicsReport& r);

/// The report's numbers with its verdicts and "pass".
nlohmann::json ToJson(const DynamicsReport& r);
std::string ToMarkdown(const std::vector<DynamicsReport>& reports);

}  // namespace efish::validation
