#include "efish/calibration/fit.h"

#include "efish/electric/bem2d_model.h"
#include "efish/electric/bem3d_model.h"

#include <ceres/ceres.h>
#include <glog/logging.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "efish/config/schema.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/core/parallel.h"
#include "efish/electric/meshing.h"

namespace efish::calibration {

namespace {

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

// The same with eta linear in depth: eta + slope * dd, dd = the configuration's depth - d_ref.
struct DepthResidual {
  double I2D, measured, sigma, dd;
  template <class T>
  bool operator()(const T* eta, const T* slope, const T* gain, const T* offset, const T* contact,
                  T* r) const {
    using std::abs;
    const T ideal = (eta[0] + slope[0] * T(dd)) * T(I2D);
    const T model = gain[0] * ideal / (T(1.0) + contact[0] * abs(ideal)) + offset[0];
    r[0] = (T(measured) - model) / T(sigma);
    return true;
  }
};

// The water depths of the configurations that have measurements, each once.
std::vector<double> DepthsMeasured(const LabData& data) {
  std::vector<double> depths;
  for (const Measurement& m : data.measurements) {
    const double d = data.configurations[m.config].water_depth_m;
    bool seen = false;
    for (double x : depths) seen = seen || std::abs(x - d) <= 1e-9 * std::max(1.0, std::abs(d));
    if (!seen) depths.push_back(d);
  }
  return depths;
}

// The mean depth over the measurements' configurations, each configuration counted once.
double MeanDepth(const LabData& data) {
  std::vector<bool> seen(data.configurations.size(), false);
  double sum = 0.0;
  int n = 0;
  for (const Measurement& m : data.measurements) {
    if (seen[m.config]) continue;
    seen[m.config] = true;
    sum += data.configurations[m.config].water_depth_m;
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

// Why the data or the free parameters cannot fit the law (empty: they can).
std::string WhyNotIdentifiable(const LabData& data, const CalibrationConfig& cfg) {
  if (cfg.eta_law == EtaLaw::kOne) return "";
  if (!cfg.fit_eta)
    return std::string(ToString(cfg.eta_law)) + " needs fit_eta: true (its etas are fitted)";
  if (cfg.eta_law == EtaLaw::kPerElectrode && cfg.fit_gains)
    return "per_electrode with fit_gains: a per-electrode eta and a per-electrode gain are not "
           "separable (fit one of them)";
  if (cfg.eta_law == EtaLaw::kLinearInDepth) {
    const auto depths = DepthsMeasured(data);
    if (depths.size() < 2) {
      std::ostringstream os;
      os << "linear_in_depth: the data has one water depth (" << (depths.empty() ? 0.0 : depths[0])
         << " m): a law in depth needs configurations at two depths or more";
      return os.str();
    }
  }
  return "";
}

// Why the free parameters cannot be fitted whatever the data (empty: they can).
std::string WhyNotSeparable(const CalibrationConfig& cfg) {
  if (!cfg.fit_eta && !cfg.fit_gains && !cfg.fit_offsets && !cfg.fit_contact)
    return "fit_eta, fit_gains, fit_offsets and fit_contact are all false: nothing to fit";
  if (cfg.fit_eta && cfg.fit_gains && cfg.eta_law != EtaLaw::kPerElectrode)
    return "fit_gains with fit_eta: eta and a common factor of the five gains are not separable "
           "(fit eta alone, or fix it with fit_eta: false and eta_initial_m and fit the gains)";
  return "";
}

void CheckFreeParameters(const CalibrationConfig& cfg) {
  if (const std::string why = WhyNotSeparable(cfg); !why.empty())
    throw InputError(cfg.source + ": " + why);
}

}  // namespace

const schema::EnumTable<Loss>& LossNames() {
  static const schema::EnumTable<Loss> t = {
      {"none", Loss::kNone}, {"huber", Loss::kHuber}, {"cauchy", Loss::kCauchy}};
  return t;
}

const schema::EnumTable<EtaLaw>& EtaLawNames() {
  static const schema::EnumTable<EtaLaw> t = {{"one", EtaLaw::kOne},
                                              {"per_electrode", EtaLaw::kPerElectrode},
                                              {"linear_in_depth", EtaLaw::kLinearInDepth}};
  return t;
}

const char* ToString(EtaLaw law) {
  for (const auto& [name, v] : EtaLawNames())
    if (v == law) return name;
  return "?";
}

const ParameterEstimate& CalibrationResult::Parameter(const std::string& name) const {
  for (const ParameterEstimate& p : parameters)
    if (p.name == name) return p;
  throw InternalError("calibration result: no parameter '" + name + "'");
}

double CalibrationResult::EtaOf(const Configuration& c, int e) const {
  if (law == EtaLaw::kLinearInDepth)
    return eta_m + eta_depth_slope * (c.water_depth_m - depth_ref_m);
  return eta_per_electrode_m[e];
}

double CalibrationResult::ModelCurrent(const Configuration& c, int e, double I2D) const {
  const double ideal = EtaOf(c, e) * I2D;
  return gain[e] * ideal / (1 + contact_per_A[e] * std::abs(ideal)) + offset_A[e];
}

CalibrationConfig CalibrationConfig::Load(const std::filesystem::path& path) {
  return Parse(ReadTextFile(path), path.string());
}

std::string CalibrationConfig::ToYaml() const {
  return schema::EmitYaml(schema::Writer::ToNode(*this));
}

CalibrationConfig CalibrationConfig::Parse(const std::string& text, const std::string& src) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(src + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  CalibrationConfig c;
  c.source = src;
  schema::Reader reader(root, "", src);
  c.Visit(reader);
  reader.Finish();
  // The bounds and the start span three keys: the line is the key that breaks the order.
  auto num = [](double x) {
    std::ostringstream os;
    os << x;
    return os.str();
  };
  const YAML::Node& at = root;
  const std::string bounds = " (eta_min_m " + num(c.eta_min_m) + ", eta_initial_m " +
                             num(c.eta_initial_m) + ", eta_max_m " + num(c.eta_max_m) + ")";
  if (!(c.eta_min_m < c.eta_max_m))
    reader.Fail("eta_min_m", "must be below eta_max_m" + bounds,
                at["eta_min_m"] ? at["eta_min_m"] : at["eta_max_m"]);
  if (c.eta_initial_m < c.eta_min_m || c.eta_initial_m > c.eta_max_m)
    reader.Fail("eta_initial_m", "must lie in [eta_min_m, eta_max_m]" + bounds,
                at["eta_initial_m"]
                    ? at["eta_initial_m"]
                    : (c.eta_initial_m < c.eta_min_m ? at["eta_min_m"] : at["eta_max_m"]));
  return c;
}

namespace {
// The lab tank (a rectangle centred at the origin) with the configuration's object.
model::Scene SceneOfConfiguration(const Configuration& c, const CalibrationConfig& cfg) {
  model::Scene scene;
  scene.conductivity_S_m = cfg.conductivity_S_m;
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(c.tank_width_m, c.tank_height_m));
  if (c.has_object) {
    model::SceneObject object;
    object.name = "object";
    object.shape = model::Shape::Circle(Vec2(c.object_x_m, c.object_y_m), c.object_radius_m);
    object.material =
        c.object_conducting ? model::Material::kPerfectConductor : model::Material::kInsulating;
    object.sphere_z_m = c.object_z_m;
    scene.objects.push_back(object);
  }
  return scene;
}

model::RobotGeometry RobotOfConfiguration(const Configuration& c) {
  model::RobotGeometry g;
  for (int e = 0; e < 5; ++e) g.electrodes[e].potential_V = e < 3 ? c.head_V : c.tail_V;
  return g;
}
}  // namespace

std::vector<std::array<double, 5>> SolveConfigurations(const LabData& data,
                                                       const CalibrationConfig& cfg,
                                                       const CalibrationHooks& hooks) {
  std::array<double, 5> nan;
  nan.fill(std::numeric_limits<double>::quiet_NaN());
  std::vector<std::array<double, 5>> out(data.configurations.size(), nan);
  const int total = static_cast<int>(data.configurations.size());
  int done = 0;
  const electric::ElectricMeshing meshing{cfg.scene_element_m, cfg.robot_element_m};
  for (const Configuration& c : data.configurations) {  // before the parallel loop: no throws in it
    if (c.object_z_m)
      throw InputError("config '" + c.id +
                       "': a sphere object has no 2-D model (the 2-D calibration fits circle "
                       "columns only)");
  }
  ExceptionCarrier carry;  // a bad configuration is an InputError, not std::terminate
#pragma omp parallel for schedule(dynamic)
  for (int k = 0; k < total; ++k)
    carry.Run([&] {
      bool stop = false;
#pragma omp critical(efish_calibration_hooks)
      stop = hooks.stop && hooks.stop();
      if (stop) return;
      const Configuration& c = data.configurations[k];
      const model::Scene scene = SceneOfConfiguration(c, cfg);
      const model::RobotGeometry g = RobotOfConfiguration(c);
      // Per metre of depth: eta 1 m, the fit's eta multiplies them.
      electric::Bem2dModel model(scene, g,
                                 {meshing, /*eta_m=*/1.0, electric::Bem2dModel::Method::kDense});
      const electric::RobotPose pose{
          Pose2{Vec2(c.robot_x_m, c.robot_y_m), DegToRad(c.robot_heading_deg)},
          {DegToRad(c.q1_deg), DegToRad(c.q2_deg)}};
      model.Check(pose);
      const std::vector<double> I = model.Solve(pose).currents_A;
      for (int e = 0; e < 5; ++e) out[k][e] = I[e];
#pragma omp critical(efish_calibration_hooks)
      {
        ++done;
        if (hooks.progress) hooks.progress(done, total);
      }
    });
  carry.Rethrow();
  return out;
}

CalibrationResult Fit(const LabData& data, const std::vector<std::array<double, 5>>& I2D,
                      const CalibrationConfig& cfg) {
  CheckFreeParameters(cfg);
  if (const std::string why = WhyNotIdentifiable(data, cfg); !why.empty())
    throw InputError(cfg.source + ": eta_law: " + why);
  const EtaLaw law = cfg.eta_law;
  std::array<double, 5> eta;  // one and linear_in_depth use eta[0]
  eta.fill(cfg.eta_initial_m);
  double slope = 0.0;
  const double d_ref = law == EtaLaw::kLinearInDepth ? MeanDepth(data) : 0.0;
  std::array<double, 5> gain{1, 1, 1, 1, 1}, offset{}, contact{};
  ceres::Problem problem;
  std::vector<double> sigma(data.measurements.size());
  for (std::size_t i = 0; i < data.measurements.size(); ++i) {
    const Measurement& m = data.measurements[i];
    sigma[i] = m.std_A > 0 ? m.std_A : cfg.relative_sigma * std::max(std::abs(m.current_A), 1e-15);
    ceres::LossFunction* loss = nullptr;
    if (cfg.loss == Loss::kHuber) loss = new ceres::HuberLoss(cfg.loss_scale);
    if (cfg.loss == Loss::kCauchy) loss = new ceres::CauchyLoss(cfg.loss_scale);
    const int e = m.electrode;
    const double I = I2D[m.config][e];
    if (law == EtaLaw::kLinearInDepth) {
      const double dd = data.configurations[m.config].water_depth_m - d_ref;
      auto* cost = new ceres::AutoDiffCostFunction<DepthResidual, 1, 1, 1, 1, 1, 1>(
          new DepthResidual{I, m.current_A, sigma[i], dd});
      problem.AddResidualBlock(cost, loss, &eta[0], &slope, &gain[e], &offset[e], &contact[e]);
    } else {
      auto* cost = new ceres::AutoDiffCostFunction<Residual, 1, 1, 1, 1, 1>(
          new Residual{I, m.current_A, sigma[i]});
      double* eta_block = law == EtaLaw::kPerElectrode ? &eta[e] : &eta[0];
      problem.AddResidualBlock(cost, loss, eta_block, &gain[e], &offset[e], &contact[e]);
    }
  }
  for (double& x : eta) {
    if (!problem.HasParameterBlock(&x)) continue;
    problem.SetParameterLowerBound(&x, 0, cfg.eta_min_m);
    problem.SetParameterUpperBound(&x, 0, cfg.eta_max_m);
    if (!cfg.fit_eta) problem.SetParameterBlockConstant(&x);
  }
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
  // Ceres logs through glog: keep its warnings (rank-deficient Jacobians and the like, which
  // the checks above refuse) off the user's terminal; errors still show.
  FLAGS_minloglevel = google::GLOG_ERROR;
  ceres::Solver::Options opt;
  opt.logging_type = ceres::SILENT;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = 200;
  opt.function_tolerance = 1e-14;
  opt.parameter_tolerance = 1e-14;
  opt.gradient_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);

  CalibrationResult r;
  // A free eta that ends on its bound is held there by the bound, not by the data.
  for (std::size_t k = 0; k < eta.size() && cfg.fit_eta; ++k) {
    if (!problem.HasParameterBlock(&eta[k])) continue;
    const double tol = 1e-9 * (cfg.eta_max_m - cfg.eta_min_m);
    const std::string name = law == EtaLaw::kPerElectrode ? "eta_e" + std::to_string(k + 1) + "_m"
                                                          : std::string("eta_m");
    if (eta[k] <= cfg.eta_min_m + tol) r.on_bound.push_back(name + " = eta_min_m");
    if (eta[k] >= cfg.eta_max_m - tol) r.on_bound.push_back(name + " = eta_max_m");
  }
  r.law = law;
  r.iterations = static_cast<int>(summary.iterations.size());
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  if (!summary.IsSolutionUsable() || !std::isfinite(summary.final_cost)) {
    r.failure = "Ceres found no usable solution (" + summary.message + ")";
  } else if (!r.converged) {
    r.failure = "Ceres did not converge in " + std::to_string(opt.max_num_iterations) +
                " iterations (" + summary.message + ")";
  }
  r.eta_m = eta[0];
  r.eta_per_electrode_m = law == EtaLaw::kPerElectrode ? eta : std::array<double, 5>{};
  if (law != EtaLaw::kPerElectrode) r.eta_per_electrode_m.fill(eta[0]);
  r.eta_depth_slope = slope;
  r.depth_ref_m = d_ref;
  r.gain = gain;
  r.offset_A = offset;
  r.contact_per_A = contact;
  // Covariance of the free parameters, scaled by the reduced chi^2 (the residual variance), so
  // that the standard errors hold whether or not the sigmas were known.
  std::vector<const double*> free, free_etas;
  auto is_free = [&](const double* p) {
    return problem.HasParameterBlock(p) && !problem.IsParameterBlockConstant(p);
  };
  for (const double& x : eta) {
    if (is_free(&x)) free.push_back(&x);
  }
  if (law == EtaLaw::kPerElectrode) free_etas = free;
  if (is_free(&slope)) free.push_back(&slope);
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
    r.model_A[i] =
        r.ModelCurrent(data.configurations[m.config], m.electrode, I2D[m.config][m.electrode]);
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
  r.chi2 = chi2;
  r.free_parameters = p;
  r.reduced_chi2 = n > p ? chi2 / (n - p) : 0.0;
  std::map<const double*, double> var;
  double mean_eta_var = 0.0;  // per_electrode: the variance of the mean of the fitted etas
  if (p > 0) {
    ceres::Covariance::Options co;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks;
    for (const double* b : free) blocks.emplace_back(b, b);
    for (std::size_t a = 0; a < free_etas.size(); ++a)
      for (std::size_t b = a + 1; b < free_etas.size(); ++b)
        blocks.emplace_back(free_etas[a], free_etas[b]);
    const bool computed = cov.Compute(blocks, &problem);
    if (!computed && r.failure.empty())
      r.failure =
          "the covariance of the free parameters cannot be computed (a rank-deficient Jacobian: "
          "the data does not determine every free parameter)";
    if (computed) {
      for (const double* b : free) {
        double v = 0;
        cov.GetCovarianceBlock(b, b, &v);
        var[b] = v * r.reduced_chi2;
      }
      for (const double* a : free_etas) {
        for (const double* b : free_etas) {
          double v = 0;
          cov.GetCovarianceBlock(a, b, &v);
          mean_eta_var += v * r.reduced_chi2;
        }
      }
    }
  }
  auto add = [&](const std::string& name, const double* v) {
    const bool fitted = var.count(v) > 0;
    r.parameters.push_back({name, *v, fitted ? std::sqrt(var[v]) : 0.0, fitted});
  };
  if (law == EtaLaw::kPerElectrode) {
    for (int e = 0; e < 5; ++e) add("eta_e" + std::to_string(e + 1) + "_m", &eta[e]);
  } else {
    add("eta_m", &eta[0]);
    r.eta_std_error_m = r.parameters[0].std_error;
  }
  if (law == EtaLaw::kLinearInDepth) add("eta_depth_slope", &slope);
  for (const ParameterEstimate& e : r.parameters) {
    if (r.failure.empty() && e.fitted && !(std::isfinite(e.value) && std::isfinite(e.std_error)))
      r.failure = e.name + " or its standard error is not finite";
  }
  for (int e = 0; e < 5; ++e) add("gain_e" + std::to_string(e + 1), &gain[e]);
  for (int e = 0; e < 5; ++e) add("offset_e" + std::to_string(e + 1) + "_A", &offset[e]);
  for (int e = 0; e < 5; ++e) add("contact_e" + std::to_string(e + 1) + "_per_A", &contact[e]);
  if (law == EtaLaw::kPerElectrode) {  // the mean of the electrodes that were measured
    double sum = 0.0;
    int k = 0;
    for (int e = 0; e < 5; ++e) {
      if (!problem.HasParameterBlock(&eta[e])) continue;
      sum += eta[e];
      ++k;
    }
    r.eta_m = sum / k;
    r.eta_std_error_m = std::sqrt(mean_eta_var) / k;
  }
  return r;
}

std::vector<EtaLawScore> CompareEtaLaws(const LabData& data,
                                        const std::vector<std::array<double, 5>>& I2D,
                                        const CalibrationConfig& config) {
  bool all_std = true;
  for (const Measurement& m : data.measurements) all_std = all_std && m.std_A > 0;
  std::vector<EtaLawScore> out;
  for (EtaLaw law : {EtaLaw::kOne, EtaLaw::kPerElectrode, EtaLaw::kLinearInDepth}) {
    CalibrationConfig cfg = config;
    cfg.eta_law = law;
    EtaLawScore s;
    s.law = law;
    s.note = WhyNotIdentifiable(data, cfg);
    s.identifiable = s.note.empty();
    if (!s.identifiable) {
      out.push_back(s);
      continue;
    }
    const CalibrationResult r = Fit(data, I2D, cfg);
    const int n = static_cast<int>(data.measurements.size());
    s.parameters = r.free_parameters;
    s.measurements = n;
    s.eta_m = r.eta_m;
    s.chi2 = r.chi2;
    const double fit_term = all_std ? r.chi2 : n * std::log(r.chi2 / n);
    s.aic = fit_term + 2.0 * s.parameters;
    s.bic = fit_term + s.parameters * std::log(static_cast<double>(n));
    // Leave one configuration out: fit on the others, predict its currents.
    double sq = 0.0;
    int predicted = 0;
    std::vector<double> fold_mse;
    for (int k = 0; k < static_cast<int>(data.configurations.size()); ++k) {
      LabData train;
      train.configurations = data.configurations;
      std::vector<const Measurement*> test;
      for (const Measurement& m : data.measurements) {
        if (m.config == k) {
          test.push_back(&m);
        } else {
          train.measurements.push_back(m);
        }
      }
      if (test.empty() || train.measurements.empty() || !WhyNotIdentifiable(train, cfg).empty())
        continue;
      const CalibrationResult t = Fit(train, I2D, cfg);
      if (!t.failure.empty()) continue;  // this fold predicts nothing
      double fold_sq = 0.0;
      for (const Measurement* m : test) {
        const double model =
            t.ModelCurrent(data.configurations[k], m->electrode, I2D[k][m->electrode]);
        fold_sq += std::pow(model / m->current_A - 1.0, 2);
        ++predicted;
      }
      sq += fold_sq;
      fold_mse.push_back(fold_sq / static_cast<double>(test.size()));
      ++s.folds;
    }
    s.held_out_rms = predicted > 0 ? std::sqrt(sq / predicted) : std::nan("");
    // Its standard error from the spread of the folds' mean squares (the folds are the
    // independent units), carried to the rms to first order.
    if (s.folds > 1) {
      double mean = 0.0, var = 0.0;
      for (double x : fold_mse) mean += x / s.folds;
      for (double x : fold_mse) var += (x - mean) * (x - mean) / (s.folds - 1);
      s.held_out_se = std::sqrt(var / s.folds) / (2.0 * s.held_out_rms);
    } else {
      s.held_out_se = std::nan("");
    }
    out.push_back(s);
  }
  return out;
}

EtaLaw PreferredLaw(const std::vector<EtaLawScore>& scores) {
  const EtaLawScore* best = nullptr;
  for (const EtaLawScore& s : scores) {
    if (!s.identifiable || s.folds == 0) continue;
    if (!best || s.held_out_rms < best->held_out_rms) best = &s;
  }
  if (!best) return EtaLaw::kOne;
  // The one-standard-error rule: the simplest law within one standard error of the best.
  const double bound =
      best->held_out_rms + (std::isfinite(best->held_out_se) ? best->held_out_se : 0);
  const EtaLawScore* pick = best;
  for (const EtaLawScore& s : scores) {
    if (!s.identifiable || s.folds == 0 || s.held_out_rms > bound) continue;
    if (s.parameters < pick->parameters) pick = &s;
  }
  return pick->law;
}

ObjectChanges CompareObjectChanges(const CalibrationResult& r, const LabData& data) {
  auto same_but_object = [](const Configuration& a, const Configuration& b) {
    return a.tank_width_m == b.tank_width_m && a.tank_height_m == b.tank_height_m &&
           a.robot_x_m == b.robot_x_m && a.robot_y_m == b.robot_y_m &&
           a.robot_heading_deg == b.robot_heading_deg && a.q1_deg == b.q1_deg &&
           a.q2_deg == b.q2_deg && a.head_V == b.head_V && a.tail_V == b.tail_V &&
           a.water_depth_m == b.water_depth_m && a.robot_axis_height_m == b.robot_axis_height_m;
  };
  const int nc = static_cast<int>(data.configurations.size());
  std::vector<std::array<int, 5>> row(nc);  // measurement index per (config, electrode), -1: none
  for (auto& x : row) x.fill(-1);
  for (std::size_t i = 0; i < data.measurements.size(); ++i)
    row[data.measurements[i].config][data.measurements[i].electrode] = static_cast<int>(i);
  ObjectChanges out;
  std::array<double, 5> mm{}, dd{}, md{}, ee{};
  for (int k = 0; k < nc; ++k) {
    if (!data.configurations[k].has_object) continue;
    int ref = -1;
    for (int j = 0; j < nc && ref < 0; ++j) {
      if (!data.configurations[j].has_object &&
          same_but_object(data.configurations[j], data.configurations[k]))
        ref = j;
    }
    if (ref < 0) continue;
    for (int e = 0; e < 5; ++e) {
      const int a = row[k][e], b = row[ref][e];
      if (a < 0 || b < 0) continue;
      const double measured = data.measurements[a].current_A / data.measurements[b].current_A - 1;
      const double model = r.model_A[a] / r.model_A[b] - 1;
      ++out.pairs[e];
      mm[e] += measured * measured;
      dd[e] += model * model;
      md[e] += model * measured;
      ee[e] += (model - measured) * (model - measured);
    }
  }
  for (int e = 0; e < 5; ++e) {
    if (out.pairs[e] == 0) continue;
    out.measured_rms[e] = std::sqrt(mm[e] / out.pairs[e]);
    out.error_rms[e] = std::sqrt(ee[e] / out.pairs[e]);
    out.slope[e] = mm[e] > 0 ? md[e] / mm[e] : std::nan("");
  }
  return out;
}

namespace {
nlohmann::json Number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}
}  // namespace

nlohmann::json ToJson(const CalibrationResult& r, const LabData& data,
                      const std::vector<EtaLawScore>& laws) {
  nlohmann::json j;
  j["converged"] = r.converged;
  j["on_bound"] = r.on_bound;
  j["failure"] = r.failure.empty() ? nlohmann::json() : nlohmann::json(r.failure);
  j["iterations"] = r.iterations;
  j["eta_law"] = ToString(r.law);
  j["eta_m"] = r.eta_m;
  j["eta_std_error_m"] = r.eta_std_error_m;
  if (r.law == EtaLaw::kPerElectrode) j["eta_per_electrode_m"] = r.eta_per_electrode_m;
  if (r.law == EtaLaw::kLinearInDepth) {
    j["eta_depth_slope"] = r.eta_depth_slope;
    j["depth_ref_m"] = r.depth_ref_m;
  }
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
  if (const ObjectChanges oc = CompareObjectChanges(r, data); oc.Total() > 0) {
    j["object_changes"] = nlohmann::json::array();
    for (int e = 0; e < 5; ++e) {
      j["object_changes"].push_back({{"electrode", "e" + std::to_string(e + 1)},
                                     {"pairs", oc.pairs[e]},
                                     {"measured_rms", oc.measured_rms[e]},
                                     {"model_minus_measured_rms", oc.error_rms[e]},
                                     {"slope_model_on_measured", Number(oc.slope[e])}});
    }
  }
  if (!laws.empty()) {
    j["eta_laws"] = nlohmann::json::array();
    for (const EtaLawScore& s : laws) {
      nlohmann::json l = {{"law", ToString(s.law)}, {"identifiable", s.identifiable}};
      if (s.identifiable) {
        l.update({{"free_parameters", s.parameters},
                  {"measurements", s.measurements},
                  {"eta_m", s.eta_m},
                  {"chi2", s.chi2},
                  {"aic", s.aic},
                  {"bic", s.bic},
                  {"held_out_rms_relative_error", Number(s.held_out_rms)},
                  {"held_out_std_error", Number(s.held_out_se)},
                  {"held_out_folds", s.folds}});
      } else {
        l["why_not"] = s.note;
      }
      j["eta_laws"].push_back(l);
    }
    j["preferred_eta_law"] = ToString(PreferredLaw(laws));
  }
  return j;
}

std::string ToMarkdown(const CalibrationResult& r, const LabData& data,
                       const std::vector<EtaLawScore>& laws) {
  std::ostringstream os;
  os << std::setprecision(5);
  os << "# Calibration report\n\n"
     << data.measurements.size() << " measurements, " << data.configurations.size()
     << " configurations; " << (r.converged ? "converged" : "NOT converged") << " in "
     << r.iterations << " iterations; reduced chi^2 = " << r.reduced_chi2 << ".\n\n"
     << "**eta = " << r.eta_m << " m +- " << r.eta_std_error_m << "** (1 standard error), "
     << "fitted to these measurements with the 2-D model's currents of their configurations. "
     << "With it, the model is within 10 % of " << 100 * r.within_10_percent
     << " % of the same measurements: a fit to its own data, not a prediction"
     << (laws.empty() ? "" : " (the eta laws' held-out errors below are one)")
     << ". The paper reports all of its measurements within 10 % "
     << "of its model with eta = " << 1e3 * electric::kPaperEta_m
     << " mm, likewise fitted to them.\n\n";
  if (!r.failure.empty())
    os << "**The fit failed: " << r.failure << ". Its values below are not estimates.**\n\n";
  for (const std::string& b : r.on_bound)
    os << "**" << b << ": the fit ended on the bound, which holds it there, not the data.** "
       << "Widen eta_min_m / eta_max_m.\n\n";
  if (r.law == EtaLaw::kPerElectrode)
    os << "eta law: per_electrode (eta above is the mean of the electrodes' etas).\n\n";
  if (r.law == EtaLaw::kLinearInDepth)
    os << "eta law: linear_in_depth, eta(d) = " << r.eta_m << " m + " << r.eta_depth_slope
       << " x (d - " << r.depth_ref_m << " m).\n\n";
  os << "| parameter | value | std error |\n|---|---|---|\n";
  for (const auto& p : r.parameters) {
    if (p.fitted) os << "| " << p.name << " | " << p.value << " | " << p.std_error << " |\n";
  }
  os << "\n| electrode | rms relative error |\n|---|---|\n";
  for (int e = 0; e < 5; ++e) os << "| e" << e + 1 << " | " << r.rms_relative_error[e] << " |\n";
  if (const ObjectChanges oc = CompareObjectChanges(r, data); oc.Total() > 0) {
    os << "\n## Object-induced changes\n\nEach configuration with an object against the one "
          "without it that is otherwise the same: the relative change dI/I of the currents, "
          "measured and modelled.\n\n| electrode | pairs | rms measured dI/I | rms (model - "
          "measured) | slope model on measured |\n|---|---|---|---|---|\n";
    for (int e = 0; e < 5; ++e) {
      os << "| e" << e + 1 << " | " << oc.pairs[e] << " | " << 100 * oc.measured_rms[e] << " % | "
         << 100 * oc.error_rms[e] << " % | " << oc.slope[e] << " |\n";
    }
  }
  if (!laws.empty()) {
    os << "\n## What eta depends on\n\nEach law fitted to all the data (AIC, BIC: lower is "
          "better) and, leaving one configuration out at a time, fitted to the others and used "
          "to predict it (held-out rms relative error).\n\n"
          "| eta law | free parameters | chi^2 | AIC | BIC | held-out rms error | folds | eta [m] "
          "(per_electrode: mean; linear_in_depth: at the mean depth) |\n"
          "|---|---|---|---|---|---|---|---|\n";
    for (const EtaLawScore& s : laws) {
      os << "| " << ToString(s.law) << (s.law == r.law ? " (fitted)" : "") << " | ";
      if (!s.identifiable) {
        os << "not identifiable: " << s.note << " | | | | | | |\n";
        continue;
      }
      os << s.parameters << " | " << s.chi2 << " | " << s.aic << " | " << s.bic << " | ";
      if (s.folds == 0) {
        os << "n/a (no configuration can be held out and the rest still fit) | 0 | ";
      } else {
        os << 100 * s.held_out_rms << " % +- " << 100 * s.held_out_se << " % | " << s.folds
           << " | ";
      }
      os << s.eta_m << " |\n";
    }
    os << "\nPreferred (the simplest law whose held-out error is within one standard error of "
          "the smallest): **"
       << ToString(PreferredLaw(laws)) << "**.\n";
  }
  return os.str();
}

LabData Synthesize(const SynthesisOptions& o, const CalibrationConfig& cfg,
                   std::vector<std::array<double, 5>>* I2D_out) {
  if (!o.model_3d && o.lab.Any())
    throw InputError(
        "synthesis: a lab that differs from its data file (conductivity, potentials, electrode "
        "places) needs the 3-D model (--model 3d): the 2-D model's data are the fit's own");
  LabData data;
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < o.configs; ++k) {
    Configuration c;
    c.id = "c" + std::to_string(k);
    c.robot_x_m = -0.2;
    c.robot_y_m = 0.0;
    // The first configuration at each depth has no object (the reference of the object-induced
    // changes); the others an insulating cylinder scanned around the head.
    const std::size_t references = o.model_3d ? std::max<std::size_t>(1, o.depths_m.size()) : 1;
    if (static_cast<std::size_t>(k) >= references) {
      const TaggedPolygon outline = model::RobotOutline(
          model::RobotGeometry{}, Pose2{Vec2(c.robot_x_m, c.robot_y_m), 0.0}, {0, 0});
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
    if (o.depths_m.empty()) throw InputError("synthesis: give at least one water depth");
    for (std::size_t k = 0; k < data.configurations.size(); ++k)
      data.configurations[k].water_depth_m = o.depths_m[k % o.depths_m.size()];
    RedrawAround(data, SolveConfigurations3d(data, cfg, o.meshing_3d, o.lab), o);
  } else {
    Redraw(data, I2D, o);
  }
  if (I2D_out) *I2D_out = I2D;
  return data;
}

bool LabDeviation::Any() const {
  if (conductivity_scale != 1.0) return true;
  for (int e = 0; e < 5; ++e)
    if (potential_offsets_V[e] != 0.0 || electrode_shifts_m[e] != 0.0) return true;
  return false;
}

nlohmann::json LabDeviation::ToJson() const {
  return {{"conductivity_scale", conductivity_scale},
          {"potential_offsets_V", potential_offsets_V},
          {"electrode_shifts_m", electrode_shifts_m}};
}

LabDeviation LabDeviation::Draw(unsigned seed) {
  std::mt19937 rng(seed * 104729 + 7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  LabDeviation d;
  d.conductivity_scale = 1.0 + 0.05 * u(rng);
  for (int e = 0; e < 5; ++e) d.potential_offsets_V[e] = 0.1 * u(rng);
  for (int e = 0; e < 5; ++e) d.electrode_shifts_m[e] = 0.002 * u(rng);
  return d;
}

std::vector<std::array<double, 5>> SolveConfigurations3d(const LabData& data,
                                                         const CalibrationConfig& cfg,
                                                         const electric::Meshing3& meshing,
                                                         const LabDeviation& lab) {
  if (!(lab.conductivity_scale > 0))
    throw InputError("synthesis: the lab's conductivity scale must be positive");
  CalibrationConfig in_lab = cfg;
  in_lab.conductivity_S_m *= lab.conductivity_scale;
  std::vector<std::array<double, 5>> out(data.configurations.size());
  for (std::size_t k = 0; k < data.configurations.size(); ++k) {
    const Configuration& c = data.configurations[k];
    const model::Scene scene = SceneOfConfiguration(c, in_lab);
    model::RobotGeometry g = RobotOfConfiguration(c);
    for (int e = 0; e < 5; ++e) {
      g.electrodes[e].potential_V += lab.potential_offsets_V[e];
      g.electrodes[e].arclength_m += lab.electrode_shifts_m[e];
    }
    electric::Bem3dModel::Options o;
    o.meshing = meshing;
    o.depth_m = c.water_depth_m;
    o.axis_height_m = c.robot_axis_height_m.value_or(0.5 * c.water_depth_m);
    o.method = electric::Bem3dModel::Method::kDense;
    electric::Bem3dModel model(scene, g, o);
    const electric::RobotPose pose{
        Pose2{Vec2(c.robot_x_m, c.robot_y_m), DegToRad(c.robot_heading_deg)},
        {DegToRad(c.q1_deg), DegToRad(c.q2_deg)}};
    model.Check(pose);
    const electric::ElectricSolution s = model.Solve(pose);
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

void CheckCalibration(const LabData& data, const CalibrationConfig& config) {
  CheckFreeParameters(config);
  // The dense 2-D solves' memory (the matrix and its LU, 16 N^2 bytes, one per thread), before
  // any mesh is made: a tiny element size would otherwise run for hours or exhaust the memory.
  double largest = 0.0;
  for (const Configuration& c : data.configurations) {
    const model::RobotGeometry g = RobotOfConfiguration(c);
    double n = 2 * (c.tank_width_m + c.tank_height_m) / config.scene_element_m +
               2 * (g.length_m + g.width_m) / config.robot_element_m;
    if (c.has_object) n += 2 * kPi * c.object_radius_m / config.scene_element_m;
    largest = std::max(largest, n);
  }
  const double threads = std::min<double>(omp_get_max_threads(), data.configurations.size());
  const double bytes = 16.0 * largest * largest * std::max(1.0, threads),
               limit = PhysicalMemoryBytes();
  if (limit > 0 && bytes > limit) {
    std::ostringstream os;
    os.precision(3);
    os << config.source << ": scene_element_m, robot_element_m: the 2-D meshes would have up to "
       << largest << " elements and their dense solves (" << threads << " at a time) about "
       << bytes / 1e9 << " GB, more than this machine's " << limit / 1e9
       << " GB of memory: use larger element sizes";
    throw InputError(os.str());
  }
  // Each residual (I - I_model) / sigma must be a finite number for the fit to have one.
  for (const Measurement& m : data.measurements) {
    const double sigma =
        m.std_A > 0 ? m.std_A : config.relative_sigma * std::max(std::abs(m.current_A), 1e-15);
    if (!std::isfinite(m.current_A / sigma) || std::abs(m.current_A) >= 1e3) {
      std::ostringstream os;
      os << (data.source.empty() ? std::string("lab data") : data.source) << ":" << m.line
         << ": a current of " << m.current_A << " A with sigma " << sigma
         << " A: the fit's residual (I - I_model) / sigma would not be a finite number, or the "
            "current exceeds 1 kA (check current and current_unit)";
      throw InputError(os.str());
    }
  }
  if (const std::string why = WhyNotIdentifiable(data, config); !why.empty())
    throw InputError(config.source + ": eta_law: " + why);
}

Calibration Calibrate(const LabData& data, const CalibrationConfig& config,
                      const CalibrationHooks& hooks) {
  CheckCalibration(data, config);  // before the 2-D solves
  Calibration c;
  c.currents_2d = SolveConfigurations(data, config, hooks);
  for (const auto& I : c.currents_2d) c.configurations_solved += std::isnan(I[0]) ? 0 : 1;
  auto stopped = [&] { return hooks.stop && hooks.stop(); };
  if (stopped() || c.configurations_solved < static_cast<int>(c.currents_2d.size())) {
    c.interrupted = true;
    return c;
  }
  c.result = Fit(data, c.currents_2d, config);
  c.fitted = true;
  if (stopped()) {
    c.interrupted = true;
    return c;
  }
  if (!c.result.failure.empty()) return c;  // a law's comparison would fit the same data
  if (config.compare_eta_laws) c.laws = CompareEtaLaws(data, c.currents_2d, config);
  return c;
}

}  // namespace efish::calibration
