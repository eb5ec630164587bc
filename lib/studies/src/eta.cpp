#include "efish/studies/eta.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <sstream>

#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/core/progress.h"
#include "efish/electric/bem2d_model.h"
#include "efish/electric/meshing.h"
#include "efish/scenario/mapping.h"
#include "efish/studies/currents.h"

namespace efish::studies {

namespace {

constexpr int kRobotElectrodes = 5;

// The scenario as the 2-D model with eta = 1 m (currents per metre) or as the 3-D model.
std::unique_ptr<electric::ElectricModel> ModelOf(scenario::Scenario s, bool three_d) {
  s.electric.model = three_d ? scenario::ElectricModelKind::k3d : scenario::ElectricModelKind::k2d;
  s.electric.eta_m = 1.0;
  return scenario::ElectricModelOf(s, /*dense=*/false);
}

std::vector<double> RobotCurrents(const electric::ElectricSolution& s) {
  return {s.currents_A.begin(), s.currents_A.begin() + kRobotElectrodes};
}

void CheckComparable(const scenario::Scenario& s) {
  if (!s.robot.present) throw InputError("robot.present: eta needs the robot");
  if (s.tank.shape == scenario::TankShape::kPolygon)
    throw InputError("tank.shape: eta compares 2-D and 3-D in a rectangle tank or none");
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    if (s.objects[i].shape != scenario::ObjectShape::kCircle)
      throw InputError("objects[" + std::to_string(i) +
                       "].shape: eta compares like for like: only circle columns have the same "
                       "shape in 2-D and 3-D");
  }
  if (!s.electric.electrodes.empty())
    throw InputError("electric.electrodes: eta is measured on the robot's electrodes only");
}

// Solves one scene at several poses, in 2-D and in 3-D (each model factors its scene once).
struct Pair {
  std::vector<std::vector<double>> i2, i3;
  int elements_2d = 0, elements_3d = 0;
};

Pair SolveBoth(const scenario::Scenario& s, const std::vector<electric::RobotPose>& poses,
               const std::function<void()>& tick) {
  Pair out;
  for (int three = 0; three < 2; ++three) {
    const auto model = ModelOf(s, three == 1);
    for (const electric::RobotPose& pose : poses) {
      model->Check(pose);
      const electric::ElectricSolution sol = model->Solve(pose);
      (three ? out.i3 : out.i2).push_back(RobotCurrents(sol));
      (three ? out.elements_3d : out.elements_2d) = sol.elements;
      if (tick && three) tick();
    }
  }
  return out;
}

std::string Num(double x, int digits = 4) {
  std::ostringstream os;
  os.precision(digits);
  os << x;
  return os.str();
}

}  // namespace

EtaFit FitEta(const std::vector<double>& i2, const std::vector<double>& i3) {
  if (i2.size() != i3.size() || i2.empty())
    throw InternalError("FitEta: the 2-D and 3-D currents differ in number");
  EtaFit f;
  double num = 0.0, den = 0.0, ss3 = 0.0;
  for (std::size_t i = 0; i < i2.size(); ++i) {
    num += i2[i] * i3[i];
    den += i2[i] * i2[i];
    ss3 += i3[i] * i3[i];
    f.per_electrode_m.push_back(i3[i] / i2[i]);
  }
  f.eta_m = num / den;
  double res = 0.0;
  for (std::size_t i = 0; i < i2.size(); ++i) res += std::pow(f.eta_m * i2[i] - i3[i], 2);
  f.misfit_relative = std::sqrt(res / ss3);
  f.currents_2d_A_per_m = i2;
  f.currents_3d_A = i3;
  return f;
}

EtaFit MeasureEta(const scenario::Scenario& scenario) {
  CheckComparable(scenario);
  const electric::RobotPose pose{scenario::StartPoseOf(scenario),
                                 scenario::StartJointsOf(scenario)};
  const Pair p = SolveBoth(scenario, {pose}, {});
  EtaFit f = FitEta(p.i2[0], p.i3[0]);
  f.elements_2d = p.elements_2d;
  f.elements_3d = p.elements_3d;
  // The 3-D mesh's share: eta again on the mesh of twice the accuracy (element sizes sqrt(2)
  // larger), Richardson at the currents' order 2 as `efish currents` estimates them.
  const EstimateMesh coarse = EstimateMeshOf(scenario);
  const auto coarse_model = ModelOf(coarse.scenario, /*three_d=*/true);
  try {
    coarse_model->Check(pose);
  } catch (const InputError& e) {
    throw InputError(std::string("electric.mesh_3d: eta's uncertainty needs a second 3-D mesh ") +
                     "at twice the accuracy, which cannot be made: " + e.what() +
                     " (make the mesh finer: a smaller electric.mesh_3d.accuracy or element size)");
  }
  const electric::ElectricSolution c3 = coarse_model->Solve(pose);
  const double eta_coarse = FitEta(p.i2[0], RobotCurrents(c3)).eta_m;
  f.uncertainty_m = coarse.Estimate(std::abs(f.eta_m - eta_coarse));
  f.uncertainty_elements_3d = c3.elements;
  // The neutral pose: the straight robot along +x with its middle at the tank's centre (the
  // origin in unbounded water), no objects.
  scenario::Scenario neutral = scenario;
  neutral.objects.clear();
  const model::RobotGeometry g = scenario::RobotGeometryOf(neutral);
  const Vec2 c =
      neutral.tank.shape == scenario::TankShape::kNone ? Vec2::Zero() : neutral.tank.center_m;
  const electric::RobotPose middle{Pose2{Vec2(c.x() + 0.5 * g.length_m, c.y()), 0.0}, {0.0, 0.0}};
  const Pair n = SolveBoth(neutral, {middle}, {});
  f.neutral_m = FitEta(n.i2[0], n.i3[0]).eta_m;
  return f;
}

nlohmann::json ToJson(const EtaFit& f) {
  nlohmann::json j;
  j["eta_m"] = f.eta_m;
  j["misfit_relative"] = f.misfit_relative;
  for (int i = 0; i < static_cast<int>(f.per_electrode_m.size()); ++i) {
    const std::string e = electric::ElectrodeName(i);
    j["per_electrode_m"][e] = f.per_electrode_m[i];
    j["currents_2d_A_per_m"][e] = f.currents_2d_A_per_m[i];
    j["currents_3d_A"][e] = f.currents_3d_A[i];
  }
  j["elements_2d"] = f.elements_2d;
  j["elements_3d"] = f.elements_3d;
  j["eta_uncertainty_m"] = f.uncertainty_m;
  j["eta_uncertainty_elements_3d"] = f.uncertainty_elements_3d;
  j["eta_neutral_m"] = f.neutral_m;
  j["paper_eta_m"] = electric::kPaperEta_m;
  return j;
}

std::string ToMarkdown(const EtaFit& f, const std::string& name) {
  std::ostringstream md;
  md << "# eta from the 3-D model: " << name << "\n\n"
     << "eta = " << Num(1e3 * f.eta_m) << " +- " << Num(1e3 * f.uncertainty_m, 2)
     << " mm (least squares over the five electrodes; the uncertainty is the 3-D mesh's, from a "
     << "second mesh of " << f.uncertainty_elements_3d << " triangles at twice the accuracy; the "
     << "paper's value is " << Num(1e3 * electric::kPaperEta_m)
     << " mm). With one eta the 2-D currents "
     << "miss the 3-D ones by " << Num(100 * f.misfit_relative, 3) << " % (rms). At the "
     << "neutral pose (the straight robot's middle at the tank's centre, no objects): eta = "
     << Num(1e3 * f.neutral_m) << " mm.\n\n"
     << "| electrode | 2-D [A/m] | 3-D [A] | I3 / I2 [mm] |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < f.per_electrode_m.size(); ++i) {
    md << "| " << electric::ElectrodeName(static_cast<int>(i)) << " | "
       << Num(f.currents_2d_A_per_m[i], 6) << " | " << Num(f.currents_3d_A[i], 6) << " | "
       << Num(1e3 * f.per_electrode_m[i]) << " |\n";
  }
  md << "\n2-D: " << f.elements_2d << " elements; 3-D: " << f.elements_3d << " triangles.\n";
  return md.str();
}

nlohmann::json RunEtaStudy(const scenario::Scenario& base, const std::filesystem::path& out,
                           const EtaStudyOptions& o) {
  CheckComparable(base);
  if (base.tank.shape != scenario::TankShape::kRectangle)
    throw InputError("tank.shape: the eta study needs a rectangle tank (its walls are a factor)");
  scenario::Scenario s = base;
  s.objects.clear();
  const model::RobotGeometry g = scenario::RobotGeometryOf(s);
  const Vec2 c = s.tank.center_m, half = 0.5 * s.tank.size_m;
  // The robot swims along +x with its middle at the tank's centre.
  const Pose2 centre{Vec2(c.x() + 0.5 * g.length_m, c.y()), 0.0};
  const std::array<double, 2> straight = {0.0, 0.0};

  const std::vector<double> depths =
      o.quick ? std::vector<double>{0.15, 0.3} : std::vector<double>{0.1, 0.2, 0.3, 0.5};
  const double hb = 0.5 * g.height_m;
  const std::vector<double> heights =
      o.quick ? std::vector<double>{hb + 0.01, 0.5 * s.tank.depth_m}
              : std::vector<double>{hb + 0.01, hb + 0.04, 0.5 * s.tank.depth_m,
                                    s.tank.depth_m - hb - 0.04, s.tank.depth_m - hb - 0.01};
  // Joints: an S-bend q1 = -q2 = a (the swimming shape).
  const std::vector<double> bends =
      o.quick ? std::vector<double>{0.0, 0.4} : std::vector<double>{0.0, 0.2, 0.4, 0.6};
  const std::vector<double> walls =
      o.quick ? std::vector<double>{0.05, 0.3} : std::vector<double>{0.03, 0.06, 0.1, 0.2, 0.4};
  const std::vector<double> gaps =
      o.quick ? std::vector<double>{0.02, 0.08} : std::vector<double>{0.02, 0.04, 0.08, 0.16};
  const double radius = 0.04;  // the objects: columns of 4 cm radius beside e1

  const double total =
      depths.size() + heights.size() + bends.size() + walls.size() + 1 + 3.0 * gaps.size();
  Progress bar("eta study (3-D solves)", total, o.progress);
  double done = 0.0;
  const std::function<void()> progress = [&] { bar.Update(++done); };
  nlohmann::json rows = nlohmann::json::array();
  auto row = [&](const std::string& factor, double value, const std::vector<double>& i2,
                 const std::vector<double>& i3) {
    const EtaFit f = FitEta(i2, i3);
    nlohmann::json r;
    r["factor"] = factor;
    r["value"] = value;
    r["eta_m"] = f.eta_m;
    r["per_electrode_m"] = f.per_electrode_m;
    r["misfit_relative"] = f.misfit_relative;
    rows.push_back(r);
  };
  // Water depth (the robot half way up) and height above the floor.
  for (double d : depths) {
    scenario::Scenario v = s;
    v.tank.depth_m = d;
    v.robot.start.depth_m = 0.5 * d;
    if (!(0.5 * d - hb > 0)) continue;
    const Pair p = SolveBoth(v, {{centre, straight}}, progress);
    row("depth_m", d, p.i2[0], p.i3[0]);
  }
  for (double h : heights) {
    scenario::Scenario v = s;
    v.robot.start.depth_m = h;
    const Pair p = SolveBoth(v, {{centre, straight}}, progress);
    row("height_m", h, p.i2[0], p.i3[0]);
  }
  // Joint angles and the distance to the wall on the robot's left, in the base scene; the
  // wall's relative changes against the robot at the tank's centre.
  std::vector<electric::RobotPose> poses;
  for (double a : bends) poses.push_back({centre, {a, -a}});
  for (double w : walls)
    poses.push_back(
        {Pose2{Vec2(centre.position.x(), c.y() + half.y() - w - 0.5 * g.width_m), 0.0}, straight});
  const Pair base_pair = SolveBoth(s, poses, progress);
  for (std::size_t k = 0; k < bends.size(); ++k)
    row("bend_rad", bends[k], base_pair.i2[k], base_pair.i3[k]);
  nlohmann::json changes = nlohmann::json::array();
  auto change = [&](const std::string& cause, double gap, const std::vector<double>& with2,
                    const std::vector<double>& ref2, const std::vector<double>& with3,
                    const std::vector<double>& ref3) {
    for (int e = 0; e < 3; ++e) {  // the measurement electrodes, read as I1..I3
      nlohmann::json r;
      r["cause"] = cause;
      r["gap_m"] = gap;
      r["electrode"] = electric::ElectrodeName(e);
      r["change_2d"] = with2[e] / ref2[e] - 1.0;
      r["change_3d"] = with3[e] / ref3[e] - 1.0;
      r["error"] = r["change_2d"].get<double>() - r["change_3d"].get<double>();
      changes.push_back(r);
    }
  };
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const std::size_t at = bends.size() + k;
    row("wall_m", walls[k], base_pair.i2[at], base_pair.i3[at]);
    change("wall", walls[k], base_pair.i2[at], base_pair.i2[0], base_pair.i3[at], base_pair.i3[0]);
  }
  // Objects: a column beside e1 at gaps from the skin; the robot moves toward it (the reference
  // without the object at the same poses).
  const Vec2 left(0.0, 1.0);
  const Vec2 e1(centre.position.x() - g.electrodes[0].arclength_m, c.y());
  const double far = gaps.back();
  const Vec2 object_at = e1 + (0.5 * g.width_m + far + radius) * left;
  std::vector<electric::RobotPose> near_poses;
  for (double gap : gaps)
    near_poses.push_back({Pose2{centre.position + (far - gap) * left, 0.0}, straight});
  const Pair none = SolveBoth(s, near_poses, progress);
  for (const model::Material m :
       {model::Material::kInsulating, model::Material::kPerfectConductor}) {
    scenario::Scenario v = s;
    scenario::ObjectOptions obj;
    obj.name = m == model::Material::kInsulating ? "insulating" : "conducting";
    obj.center_m.xy = object_at;
    obj.radius_m = radius;
    obj.material = m;
    v.objects = {obj};
    const Pair p = SolveBoth(v, near_poses, progress);
    for (std::size_t k = 0; k < gaps.size(); ++k)
      change(obj.name + " column", gaps[k], p.i2[k], none.i2[k], p.i3[k], none.i3[k]);
  }
  nlohmann::json j;
  j["scenario"] = base.name;
  j["paper_eta_m"] = electric::kPaperEta_m;
  j["elements_2d"] = base_pair.elements_2d;
  j["elements_3d"] = base_pair.elements_3d;
  j["eta"] = rows;
  j["changes"] = changes;
  bar.Finish();
  WriteJson(out / "eta_study.json", j);

  std::ostringstream md;
  md << "# eta study: " << base.name << "\n\n"
     << "eta [mm] (least squares over the five electrodes) and its spread over the electrodes, "
     << "one factor at a time (the others at the scenario's values; the paper's eta is "
     << Num(1e3 * electric::kPaperEta_m) << " mm).\n\n"
     << "| factor | value | eta [mm] | e1 | e2 | e3 | e4 | e5 | misfit [%] |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    md << "| " << r["factor"].get<std::string>() << " | " << Num(r["value"].get<double>()) << " | "
       << Num(1e3 * r["eta_m"].get<double>()) << " |";
    for (double v : r["per_electrode_m"]) md << " " << Num(1e3 * v) << " |";
    md << " " << Num(100 * r["misfit_relative"].get<double>(), 3) << " |\n";
  }
  md << "\nRelative current changes dI/I caused by a wall (against the robot at the tank's "
     << "centre) and by a column of " << Num(100 * radius) << " cm radius beside e1 (against no "
     << "object at the same pose), 2-D (any eta) and 3-D; gap = skin to wall or object [m].\n\n"
     << "| cause | gap [m] | electrode | 2-D [%] | 3-D [%] | 2-D - 3-D [%] |\n"
     << "|---|---|---|---|---|---|\n";
  for (const auto& r : changes) {
    md << "| " << r["cause"].get<std::string>() << " | " << Num(r["gap_m"].get<double>()) << " | "
       << r["electrode"].get<std::string>() << " | " << Num(100 * r["change_2d"].get<double>(), 3)
       << " | " << Num(100 * r["change_3d"].get<double>(), 3) << " | "
       << Num(100 * r["error"].get<double>(), 3) << " |\n";
  }
  md << "\n2-D: " << base_pair.elements_2d << " elements; 3-D: " << base_pair.elements_3d
     << " triangles (the base scene).\n";
  WriteFileAtomic(out / "eta_study.md", md.str());
  return j;
}

}  // namespace efish::studies
