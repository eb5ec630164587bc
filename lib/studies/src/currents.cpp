#include "efish/studies/currents.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "efish/core/error.h"
#include "efish/electric/meshing.h"
#include "efish/scenario/mapping.h"

namespace efish::studies {

namespace {
double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// "120916 elements in 47.2 s (compressed: 34 GMRES iterations, 3.42 GB)".
std::string SolveLine(const electric::ElectricSolution& s, double seconds) {
  char line[200];
  std::snprintf(line, sizeof line, "%d elements in %.1f s", s.elements, seconds);
  std::string out = line;
  if (s.iterative) {
    std::snprintf(line, sizeof line, " (compressed: %d GMRES iterations, %.2f GB)",
                  s.iterative->iterations, s.iterative->memory_bytes / 1e9);
    out += line;
  }
  return out;
}
}  // namespace

EstimateMesh EstimateMeshOf(const scenario::Scenario& s) {
  EstimateMesh m{s};
  const double a = s.electric.mesh_3d.accuracy;
  m.run_accuracy = a;
  m.accuracy = std::min(2.0 * a, 0.5 * (1.0 + a));
  m.scenario.electric.mesh_3d.accuracy = m.accuracy;
  return m;
}

CurrentsSolve SolveCurrents(const scenario::Scenario& s, const std::string& source,
                            const CurrentsProgress& progress) {
  std::optional<electric::RobotPose> pose;
  if (s.robot.present)
    pose = electric::RobotPose{scenario::StartPoseOf(s), scenario::StartJointsOf(s)};
  if (!s.robot.present && s.electric.electrodes.empty())
    throw InputError(source + ": no electrode (no robot, no electric.electrodes)");
  const bool three_d = s.electric.model == scenario::ElectricModelKind::k3d;
  CurrentsSolve out;
  out.model = scenario::ElectricModelOf(s, /*dense=*/true);
  out.model->Check(pose);
  // In 3-D the currents' error estimate solves again on the mesh of twice the accuracy (element
  // sizes sqrt(2) larger): that mesh is checked here too, before either solve.
  const EstimateMesh coarse = EstimateMeshOf(s);
  std::unique_ptr<electric::ElectricModel> coarse_model;
  if (three_d) {
    try {
      coarse_model = scenario::ElectricModelOf(coarse.scenario, /*dense=*/true);
      coarse_model->Check(pose);
    } catch (const InputError& e) {
      std::ostringstream os;
      os << source << ": electric.mesh_3d: the error estimate's second mesh (accuracy "
         << coarse.accuracy
         << ", element sizes sqrt(2) times the run's) cannot be made: " << e.what()
         << " (make the mesh finer: a smaller electric.mesh_3d.accuracy or element size)";
      throw InputError(os.str());
    }
  }
  auto t0 = std::chrono::steady_clock::now();
  const electric::ElectricSolution solution = out.model->Solve(pose);
  if (progress && three_d) progress("solved " + SolveLine(solution, SecondsSince(t0)));
  const std::vector<double>& I = solution.currents_A;
  nlohmann::json& j = out.report;
  j["currents_A"] = nlohmann::json::object();
  double largest = 0.0;
  const int robot_electrodes = s.robot.present ? 5 : 0;
  for (std::size_t i = 0; i < I.size(); ++i) {
    const bool is_robot = static_cast<int>(i) < 5;
    if (is_robot && i >= static_cast<std::size_t>(robot_electrodes)) continue;
    const std::string name =
        is_robot ? electric::ElectrodeName(static_cast<int>(i)) : s.electric.electrodes[i - 5].name;
    j["currents_A"][name] = I[i];
    largest = std::max(largest, std::abs(I[i]));
  }
  j["conservation_residual_A"] = solution.conservation_residual_A;
  j["conservation_residual_relative"] =
      largest > 0 ? std::abs(j["conservation_residual_A"].get<double>()) / largest : 0.0;
  j["elements"] = solution.elements;
  if (solution.iterative) {
    j["solver"] = {{"name", "compressed"},
                   {"gmres_iterations", solution.iterative->iterations},
                   {"gmres_residual", solution.iterative->residual},
                   {"memory_bytes", solution.iterative->memory_bytes}};
  }
  if (three_d) {
    // The currents' error from the second solve: Richardson at the currents' order 2,
    // |I_h - I_H| / ((H / h)^2 - 1).
    t0 = std::chrono::steady_clock::now();
    const electric::ElectricSolution c = coarse_model->Solve(pose);
    if (progress) progress("the error estimate's mesh: " + SolveLine(c, SecondsSince(t0)));
    double diff = 0.0;
    for (std::size_t i = 0; i < I.size() && i < c.currents_A.size(); ++i)
      diff = std::max(diff, std::abs(I[i] - c.currents_A[i]));
    j["current_error_estimate_relative"] = largest > 0 ? coarse.Estimate(diff / largest) : 0.0;
    j["current_error_estimate_elements"] = c.elements;
    j["model"] = "3d";  // amperes from the 3-D solve: no eta
  } else {
    j["eta_m"] = s.electric.eta_m;
  }
  j["conductivity_S_m"] = s.water.conductivity_S_m;
  return out;
}

}  // namespace efish::studies
