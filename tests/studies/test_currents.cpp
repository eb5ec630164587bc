// `efish currents` in 3-D: the error estimate it reports (a second solve at twice the accuracy,
// Richardson at order 2) against the true error of two sphere electrodes, whose current the
// bispherical series gives (an independent reference, not the BEM).
#include "efish/studies/currents.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "efish/validation/bem3d_convergence.h"

namespace efish::studies {
namespace {

TEST(SolveCurrents, ErrorEstimateBracketsTheTrueErrorOfTwoSpheres) {
  const double a = 0.01, d = 0.05;
  for (const char* accuracy : {"0.01", "0.0025"}) {
    const scenario::Scenario s = scenario::ParseScenario(
        std::string("schema_version: 1\ntank: {shape: none}\nrobot: {present: false}\n"
                    "electric:\n  model: 3d\n  mesh_3d: {accuracy: ") +
            accuracy +
            "}\n  electrodes:\n"
            "    - {name: a, center_m: [-0.025, 0.0, 0.0], radius_m: 0.01, potential_V: 1.0}\n"
            "    - {name: b, center_m: [0.025, 0.0, 0.0], radius_m: 0.01, potential_V: -1.0}\n",
        "two_spheres.yaml");
    const CurrentsSolve solve = SolveCurrents(s, "two_spheres.yaml");
    const nlohmann::json& j = solve.report;
    const double exact = validation::TwoSpheresCurrent(a, d, 1.0, s.water.conductivity_S_m);
    const double I = j["currents_A"]["b"].get<double>();  // into the -1 V sphere
    const double error = std::abs(I / exact - 1.0);
    const double estimate = j["current_error_estimate_relative"].get<double>();
    std::printf("accuracy %s: %d triangles (coarse %d): error %.3e, estimate %.3e (ratio %.2f)\n",
                accuracy, j["elements"].get<int>(), j["current_error_estimate_elements"].get<int>(),
                error, estimate, estimate / error);
    EXPECT_LT(error, std::stod(accuracy)) << accuracy;  // the mesh meets its accuracy
    EXPECT_GT(estimate, error / 3) << accuracy;
    EXPECT_LT(estimate, 3 * error) << accuracy;
  }
}

}  // namespace
}  // namespace efish::studies
