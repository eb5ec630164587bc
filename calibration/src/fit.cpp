#include "efish/calibration/fit.h"

#include "efish/electric/bem3d_model.h"

#include <ceres/ceres.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "efish/bem/solver.h"
#include "efish/config/schema.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/electric/meshing.h"

namespace efish::calibration {

namespace {

struct ConfigFile {
  bool fit_eta = true, fit_gains = false, fit_offsets = false, fit_contact = false;
  std::string loss = "none";
  double loss_scale = 2.0, eta_initial_m = 0.01, eta_min_m = 1e-4, eta_max_m = 1.0;
  double relative_sigma = 0.01, conductivity_S_m = kWaterConductivity_S_m, scene_element_m = 0.02,
         robot_element_m = 0.006;
  template <class V>
  void Visit(V& v) {
    v("fit_eta", fit_eta);
    v("fit_gains", fit_gains);
    v("fit_offsets", fit_offsets);
    v("fit_contact", fit_contact);
    v("loss", loss);
    v("loss_scale", loss_scale, schema::Positive());
    v("eta_initial_m", eta_initial_m, schema::Positive());
    v("eta_min_m", eta_min_m, schema::Positive());
    v("eta_max_m", eta_max_m, schema::Positive());
    v("relative_sigma", relative_sigma, schema::Positive());
    v("conductivity_S_m", conductivity_S_m, schema::Positive());
    v("scene_element_m", scene_element_m, schema::Positive());
    v("robot_element_m", robot_element_m, schema::Positive());
  }
};

struct Residual {
  double I2D, measured, sigma;
  template <class T>
  bool operator()(const T* eta, const T* gain, const T* offset, const T* contact, T* r) const {
    using std::abs;
    const T ideal = eta[0] * T(I2D);
    const T model = gain[0] * ideal / (T(1.0) + contact[0] * abs(ideal)) + offset[0];
    r[0] = (T(measured) - model) / T(sigma);
    return true;
  }
};

}  // namespace

CalibrationConfig CalibrationConfig::Load(const std::filesystem::path& path) {
  const std::string src = path.string();
  YAML::Node root;
  try {
    root = YAML::Load(ReadTextFile(path));
  } catch (const YAML::ParserException& e) {
    throw InputError(src + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  ConfigFile f;
  schema::Reader reader(root, "", src);
  f.Visit(reader);
  reader.Finish();
  CalibrationConfig c;
  c.fit_eta = f.fit_eta;
  c.fit_gains = f.fit_gains;
  c.fit_offsets = f.fit_offsets;
  c.fit_contact = f.fit_contact;
  if (f.loss == "none") {
    c.loss = Loss::kNone;
  } else if (f.loss == "huber") {
    c.loss = Loss::kHuber;
  } else if (f.loss == "cauchy") {
    c.loss = Loss::kCauchy;
  } else {
    throw InputError(src + ": loss: expected one of {none, huber, cauchy}, got '" + f.loss + "'");
  }
  if (!(f.eta_min_m < f.eta_max_m) || f.eta_initial_m < f.eta_min_m ||
      f.eta_initial_m > f.eta_max_m) {
    throw InputError(src +
                     ": need eta_min_m <= eta_initial_m <= eta_max_m and eta_min_m < eta_max_m");
  }
  c.loss_scale = f.loss_scale;
  c.eta_initial_m = f.eta_initial_m;
  c.eta_min_m = f.eta_min_m;
  c.eta_max_m = f.eta_max_m;
  c.relative_sigma = f.relative_sigma;
  c.conductivity_S_m = f.conductivity_S_m;
  c.scene_element_m = f.scene_element_m;
  c.robot_element_m = f.robot_element_m;
  return c;
}

namespace {
// The lab tank (a rectangle centred at the origin) with the configuration's object.
Scene SceneOfConfiguration(const Configuration& c, const CalibrationConfig& cfg) {
  Scene scene;
  scene.conductivity_S_m = cfg.conductivity_S_m;
  scene.tank = Shape::Rectangle(Vec2::Zero(), Vec2(c.tank_width_m, c.tank_height_m));
  if (c.has_object) {
    SceneObject object;
    object.name = "object";
    object.shape = Shape::Circle(Vec2(c.object_x_m, c.object_y_m), c.object_radius_m);
    object.material = c.object_conducting ? Material::kPerfectConductor : Material::kInsulating;
    object.sphere_z_m = c.object_z_m;
    scene.objects.push_back(object);
  }
  return scene;
}

RobotGeometry RobotOfConfiguration(const Configuration& c) {
  RobotGeometry g;
  for (int e = 0; e < 5; ++e) g.electrodes[e].potential_V = e < 3 ? c.head_V : c.tail_V;
  return g;
}
}  // namespace

std::vector<std::array<double, 5>> SolveConfigurations(const LabData& data,
                                                       const CalibrationConfig& cfg) {
  std::vector<std::array<double, 5>> out(data.configurations.size());
  const ElectricMeshing meshing{cfg.scene_element_m, cfg.robot_element_m};
  for (const Configuration& c : data.configurations) {  // before the parallel loop: no throws in it
    if (c.object_z_m)
      throw InputError("config '" + c.id +
                       "': a sphere object has no 2-D model (the 2-D calibration fits circle "
                       "columns only)");
  }
#pragma omp parallel for schedule(dynamic)
  for (int k = 0; k < static_cast<int>(data.configurations.size()); ++k) {
    const Configuration& c = data.configurations[k];
    const Scene scene = SceneOfConfiguration(c, cfg);
    const RobotGeometry g = RobotOfConfiguration(c);
    bem::Mesh mesh = BuildSceneMesh(scene, meshing);
    const bem::Mesh robot =
        BuildRobotMesh(g, Pose2{Vec2(c.robot_x_m, c.robot_y_m), DegToRad(c.robot_heading_deg)},
                       {DegToRad(c.q1_deg), DegToRad(c.q2_deg)}, meshing);
    ValidateElectricScene(mesh, robot);
    bem::Append(mesh, robot);
    const auto I = bem::ElectrodeCurrents(mesh, bem::SolveDense(mesh), cfg.conductivity_S_m, 1.0);
    for (int e = 0; e < 5; ++e) out[k][e] = I[e];
  }
  return out;
}

CalibrationResult Fit(const LabData& data, const std::vector<std::array<double, 5>>& I2D,
                      const CalibrationConfig& cfg) {
  double eta = cfg.eta_initial_m;
  std::array<double, 5> gain{1, 1, 1, 1, 1}, offset{}, contact{};
  ceres::Problem problem;
  std::vector<double> sigma(data.measurements.size());
  for (std::size_t i = 0; i < data.measurements.size(); ++i) {
    const Measurement& m = data.measurements[i];
    sigma[i] = m.std_A > 0 ? m.std_A : cfg.relative_sigma * std::max(std::abs(m.current_A), 1e-15);
    ceres::LossFunction* loss = nullptr;
    if (cfg.loss == Loss::kHuber) loss = new ceres::HuberLoss(cfg.loss_scale);
    if (cfg.loss == Loss::kCauchy) loss = new ceres::CauchyLoss(cfg.loss_scale);
    auto* cost = new ceres::AutoDiffCostFunction<Residual, 1, 1, 1, 1, 1>(
        new Residual{I2D[m.config][m.electrode], m.current_A, sigma[i]});
    problem.AddResidualBlock(cost, loss, &eta, &gain[m.electrode], &offset[m.electrode],
                             &contact[m.electrode]);
  }
  problem.SetParameterLowerBound(&eta, 0, cfg.eta_min_m);
  problem.SetParameterUpperBound(&eta, 0, cfg.eta_max_m);
  if (!cfg.fit_eta) problem.SetParameterBlockConstant(&eta);
  for (int e = 0; e < 5; ++e) {
    if (!problem.HasParameterBlock(&gain[e])) continue;
    if (!cfg.fit_gains) problem.SetParameterBlockConstant(&gain[e]);
    if (!cfg.fit_offsets) problem.SetParameterBlockConstant(&offset[e]);
    if (!cfg.fit_contact) {
      problem.SetParameterBlockConstant(&contact[e]);
    } else {
      problem.SetParameterLowerBound(&contact[e], 0, 0.0);
    }
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = 200;
  opt.function_tolerance = 1e-14;
  opt.parameter_tolerance = 1e-14;
  opt.gradient_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);

  CalibrationResult r;
  r.iterations = static_cast<int>(summary.iterations.size());
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  // Covariance of the free parameters, scaled by the reduced chi^2 (the residual variance), so
  // that the standard errors hold whether or not the sigmas were known.
  std::vector<const double*> free;
  auto is_free = [&](const double* p) {
    return problem.HasParameterBlock(p) && !problem.IsParameterBlockConstant(p);
  };
  if (is_free(&eta)) free.push_back(&eta);
  for (int e = 0; e < 5; ++e) {
    for (const double* p : {&gain[e], &offset[e], &contact[e]}) {
      if (is_free(p)) free.push_back(p);
    }
  }
  const int n = static_cast<int>(data.measurements.size()), p = static_cast<int>(free.size());
  double chi2 = 0.0;
  r.model_A.resize(n);
  r.residual_sigma.resize(n);
  std::array<double, 5> sq{}, cnt{};
  int within = 0;
  for (int i = 0; i < n; ++i) {
    const Measurement& m = data.measurements[i];
    const double ideal = eta * I2D[m.config][m.electrode];
    r.model_A[i] = gain[m.electrode] * ideal / (1 + contact[m.electrode] * std::abs(ideal)) +
                   offset[m.electrode];
    r.residual_sigma[i] = (m.current_A - r.model_A[i]) / sigma[i];
    chi2 += r.residual_sigma[i] * r.residual_sigma[i];
    const double rel = (m.current_A - r.model_A[i]) / m.current_A;
    sq[m.electrode] += rel * rel;
    cnt[m.electrode] += 1;
    within += std::abs(rel) <= 0.10 ? 1 : 0;
  }
  for (int e = 0; e < 5; ++e)
    r.rms_relative_error[e] = cnt[e] > 0 ? std::sqrt(sq[e] / cnt[e]) : 0.0;
  r.within_10_percent = static_cast<double>(within) / n;
  r.reduced_chi2 = n > p ? chi2 / (n - p) : 0.0;
  std::map<const double*, double> var;
  if (p > 0) {
    ceres::Covariance::Options co;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks;
    for (const double* b : free) blocks.emplace_back(b, b);
    if (cov.Compute(blocks, &problem)) {
      for (const double* b : free) {
        double v = 0;
        cov.GetCovarianceBlock(b, b, &v);
        var[b] = v * r.reduced_chi2;
      }
    }
  }
  auto add = [&](const std::string& name, const double* v) {
    const bool fitted = var.count(v) > 0;
    r.parameters.push_back({name, *v, fitted ? std::sqrt(var[v]) : 0.0, fitted});
  };
  add("eta_m", &eta);
  for (int e = 0; e < 5; ++e) add("gain_e" + std::to_string(e + 1), &gain[e]);
  for (int e = 0; e < 5; ++e) add("offset_e" + std::to_string(e + 1) + "_A", &offset[e]);
  for (int e = 0; e < 5; ++e) add("contact_e" + std::to_string(e + 1) + "_per_A", &contact[e]);
  r.eta_m = eta;
  r.eta_std_error_m = r.parameters[0].std_error;
  return r;
}

nlohmann::json ToJson(const CalibrationResult& r, const LabData& data) {
  nlohmann::json j;
  j["converged"] = r.converged;
  j["iterations"] = r.iterations;
  j["eta_m"] = r.eta_m;
  j["eta_std_error_m"] = r.eta_std_error_m;
  j["reduced_chi2"] = r.reduced_chi2;
  j["within_10_percent"] = r.within_10_percent;
  j["rms_relative_error_per_electrode"] = r.rms_relative_error;
  j["parameters"] = nlohmann::json::array();
  for (const auto& p : r.parameters) {
    j["parameters"].push_back(
        {{"name", p.name}, {"value", p.value}, {"std_error", p.std_error}, {"fitted", p.fitted}});
  }
  j["measurements"] = nlohmann::json::array();
  for (std::size_t i = 0; i < data.measurements.size(); ++i) {
    const Measurement& m = data.measurements[i];
    const Configuration& c = data.configurations[m.config];
    const double d =
        c.has_object
            ? std::hypot(c.object_x_m - c.robot_x_m, c.object_y_m - c.robot_y_m) - c.object_radius_m
            : std::nan("");
    j["measurements"].push_back({{"line", m.line},
                                 {"config", c.id},
                                 {"electrode", "e" + std::to_string(m.electrode + 1)},
                                 {"measured_A", m.current_A},
                                 {"model_A", r.model_A[i]},
                                 {"residual_sigma", r.residual_sigma[i]},
                                 {"object_distance_m", d}});
  }
  return j;
}

std::string ToMarkdown(const CalibrationResult& r, const LabData& data) {
  std::ostringstream os;
  os << std::setprecision(5);
  os << "# Calibration report\n\n"
     << data.measurements.size() << " measurements, " << data.configurations.size()
     << " configurations; " << (r.converged ? "converged" : "NOT converged") << " in "
     << r.iterations << " iterations; reduced chi^2 = " << r.reduced_chi2 << ".\n\n"
     << "**eta = " << r.eta_m << " m +- " << r.eta_std_error_m << "** (1 standard error); "
     << 100 * r.within_10_percent
     << " % of the measurements within 10 % of the model (paper: all within 10 % with "
     << "eta = 16.5).\n\n| parameter | value | std error |\n|---|---|---|\n";
  for (const auto& p : r.parameters) {
    if (p.fitted) os << "| " << p.name << " | " << p.value << " | " << p.std_error << " |\n";
  }
  os << "\n| electrode | rms relative error |\n|---|---|\n";
  for (int e = 0; e < 5; ++e) os << "| e" << e + 1 << " | " << r.rms_relative_error[e] << " |\n";
  return os.str();
}

LabData Synthesize(const SynthesisOptions& o, const CalibrationConfig& cfg,
                   std::vector<std::array<double, 5>>* I2D_out) {
  LabData data;
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < o.configs; ++k) {
    Configuration c;
    c.id = "c" + std::to_string(k);
    c.robot_x_m = -0.2;
    c.robot_y_m = 0.0;
    if (k > 0) {  // config 0: no object; then an insulating cylinder scanned around the head
      const TaggedPolygon outline =
          RobotOutline(RobotGeometry{}, Pose2{Vec2(c.robot_x_m, c.robot_y_m), 0.0}, {0, 0});
      for (int attempt = 0; attempt < 1000; ++attempt) {
        const Vec2 p(c.robot_x_m - 0.15 + 0.35 * u(rng), -0.15 + 0.3 * u(rng));
        const double radius = 0.02 + 0.02 * u(rng);
        const double gap = DistanceToPolygon(p, outline.vertices) - radius;
        if (PointInPolygon(p, outline.vertices) || gap < 0.01 || gap > 0.12) continue;
        c.has_object = true;
        c.object_x_m = p.x();
        c.object_y_m = p.y();
        c.object_radius_m = radius;
        break;
      }
    }
    data.configurations.push_back(c);
    for (int e = 0; e < 5; ++e) data.measurements.push_back({k, e, 0.0, 0.0, 0});
  }
  const auto I2D = SolveConfigurations(data, cfg);
  if (o.model_3d) {
    for (Configuration& c : data.configurations) c.water_depth_m = o.depth_m;
    RedrawAround(data, SolveConfigurations3d(data, cfg, o.meshing_3d), o);
  } else {
    Redraw(data, I2D, o);
  }
  if (I2D_out) *I2D_out = I2D;
  return data;
}

std::vector<std::array<double, 5>> SolveConfigurations3d(const LabData& data,
                                                         const CalibrationConfig& cfg,
                                                         const Meshing3& meshing) {
  std::vector<std::array<double, 5>> out(data.configurations.size());
  for (std::size_t k = 0; k < data.configurations.size(); ++k) {
    const Configuration& c = data.configurations[k];
    const Scene scene = SceneOfConfiguration(c, cfg);
    const RobotGeometry g = RobotOfConfiguration(c);
    Bem3dModel::Options o;
    o.meshing = meshing;
    o.depth_m = c.water_depth_m;
    o.axis_height_m = c.robot_axis_height_m.value_or(0.5 * c.water_depth_m);
    o.method = Bem3dModel::Method::kDense;
    Bem3dModel model(scene, g, o);
    const RobotPose pose{Pose2{Vec2(c.robot_x_m, c.robot_y_m), DegToRad(c.robot_heading_deg)},
                         {DegToRad(c.q1_deg), DegToRad(c.q2_deg)}};
    model.Check(pose);
    const ElectricSolution s = model.Solve(pose);
    for (int e = 0; e < 5; ++e) out[k][e] = s.currents_A[e];
  }
  return out;
}

namespace {
// The noise draw around gain * eta * I (2-D, per metre) or gain * I (amperes): the same
// arithmetic as before the 3-D path existed.
void Draw(LabData& data, const std::vector<std::array<double, 5>>& currents,
          const SynthesisOptions& o, bool per_metre) {
  std::mt19937 rng(o.seed * 7919 + 13);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int line = 2;
  for (Measurement& m : data.measurements) {
    const double clean = per_metre
                             ? o.gains[m.electrode] * o.eta_m * currents[m.config][m.electrode]
                             : o.gains[m.electrode] * currents[m.config][m.electrode];
    double value = clean * (1.0 + o.noise * noise(rng));
    if (u(rng) < o.outliers) value = clean * 1.5;
    m.current_A = value;
    m.std_A = o.write_std && o.noise > 0 ? o.noise * std::abs(clean) : 0.0;
    m.line = line++;
  }
}

}  // namespace

void Redraw(LabData& data, const std::vector<std::array<double, 5>>& I2D,
            const SynthesisOptions& o) {
  Draw(data, I2D, o, true);
}

void RedrawAround(LabData& data, const std::vector<std::array<double, 5>>& currents_A,
                  const SynthesisOptions& o) {
  Draw(data, currents_A, o, false);
}

}  // namespace efish::calibration
