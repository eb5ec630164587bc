#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "efish/calibration/fit.h"
#include "efish/core/error.h"

namespace efish::calibration {
namespace {

CalibrationConfig Coarse() {
  CalibrationConfig c;
  c.scene_element_m =
      0.05;  // coarse meshes: the model is whatever the BEM gives, fit and data alike
  c.robot_element_m = 0.01;
  return c;
}

// Noise-free data from the 3-D model on coarse meshes.
SynthesisOptions Noiseless3d(int configs) {
  SynthesisOptions o;
  o.configs = configs;
  o.model_3d = true;
  o.noise = 0.0;
  o.meshing_3d.robot_element_m = 0.012;
  o.meshing_3d.tank_element_m = 0.25;
  o.meshing_3d.tank_focus_element_m = 0.06;
  o.meshing_3d.object_element_m = 0.015;
  return o;
}

struct Fixture {
  LabData data;
  std::vector<std::array<double, 5>> I2D;
};
const Fixture& Data() {
  static const Fixture f = [] {
    Fixture x;
    SynthesisOptions o;
    o.configs = 16;
    x.data = Synthesize(o, Coarse(), &x.I2D);
    return x;
  }();
  return f;
}

// A fit that cannot say anything is refused, naming the file and the keys, before any 2-D
// solve: nothing free, or eta with the gains (a common factor of the five gains trades with
// eta: Ceres used to return an arbitrary eta "+- 0" with a rank-deficiency warning).
TEST(Calibration, FitsThatCannotBeMadeAreRefused) {
  CalibrationConfig c = Coarse();
  c.source = "calib.yaml";
  c.fit_eta = false;
  try {
    Calibrate(Data().data, c);
    ADD_FAILURE() << "nothing free was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "calib.yaml: fit_eta, fit_gains, fit_offsets and fit_contact are all false: "
              "nothing to fit");
  }
  c.fit_eta = true;
  c.fit_gains = true;
  try {
    Fit(Data().data, Data().I2D, c);
    ADD_FAILURE() << "eta and the gains together were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("calib.yaml: fit_gains with fit_eta: eta and a common "
                                         "factor of the five gains are not separable"),
              std::string::npos)
        << e.what();
  }
  c.fit_eta = false;  // the gains alone, eta fixed: a fit
  EXPECT_NO_THROW(Fit(Data().data, Data().I2D, c));
}

// A configuration the model cannot solve (the robot outside the tank) is one InputError out of
// the parallel solves; it ended the process in std::terminate (exit 134) when thrown inside the
// OpenMP loop.
TEST(Calibration, AConfigurationThatCannotBeSolvedIsAnInputError) {
  LabData data = Data().data;
  data.configurations[3].robot_x_m = 5.0;
  EXPECT_THROW(SolveConfigurations(data, Coarse()), InputError);
}

// An eta held by its bound is flagged (and `efish calibrate` exits 2 naming it); a fit whose eta
// lies inside its bounds is not.
TEST(Calibration, AnEtaHeldByItsBoundIsFlagged) {
  CalibrationConfig c = Coarse();
  const CalibrationResult free = Fit(Data().data, Data().I2D, c);
  EXPECT_TRUE(free.on_bound.empty());
  c.eta_max_m = 0.5 * free.eta_m;
  c.eta_initial_m = 0.25 * free.eta_m;
  const CalibrationResult held = Fit(Data().data, Data().I2D, c);
  ASSERT_EQ(held.on_bound.size(), 1u);
  EXPECT_EQ(held.on_bound[0], "eta_m = eta_max_m");
  EXPECT_DOUBLE_EQ(held.eta_m, c.eta_max_m);
}

TEST(Calibration, RecoversEtaWithinThreeStandardErrorsAndTheErrorIsRight) {
  SynthesisOptions o;
  o.configs = 16;
  LabData d = Data().data;
  std::vector<double> estimates;
  double mean_se = 0.0;
  const int trials = 30;
  for (int k = 0; k < trials; ++k) {
    o.seed = 100 + k;
    Redraw(d, Data().I2D, o);
    const CalibrationResult r = Fit(d, Data().I2D, Coarse());
    ASSERT_TRUE(r.converged);
    if (k == 0) {
      EXPECT_LT(std::abs(r.eta_m - 0.0165), 3 * r.eta_std_error_m);
    }
    estimates.push_back(r.eta_m);
    mean_se += r.eta_std_error_m / trials;
  }
  double mean = 0, var = 0;
  for (double e : estimates) mean += e / trials;
  for (double e : estimates) var += (e - mean) * (e - mean) / (trials - 1);
  const double spread = std::sqrt(var);
  EXPECT_NEAR(mean, 0.0165, 3 * spread / std::sqrt(trials));
  EXPECT_NEAR(mean_se / spread, 1.0, 0.3) << "reported SE " << mean_se << " vs spread " << spread;
}

// Data the fitted model did not make: the 3-D model's amperes for the same configurations (a
// column for the object). The 2-D calibration must find the eta that maps its currents onto the
// 3-D ones, as `efish eta` defines it (least squares over all the electrodes), to 5 %; a model
// fitted on four configurations predicts the fifth (held out) to its own misfit.
TEST(Calibration, FitsDataFromThe3dModelWithThe3dEta) {
  const SynthesisOptions o = Noiseless3d(5);
  std::vector<std::array<double, 5>> I2D;
  const LabData data = Synthesize(o, Coarse(), &I2D);
  double num = 0.0, den = 0.0;
  for (const Measurement& m : data.measurements) {
    num += I2D[m.config][m.electrode] * m.current_A;
    den += I2D[m.config][m.electrode] * I2D[m.config][m.electrode];
  }
  const double eta_ls = num / den;
  const CalibrationResult r = Fit(data, I2D, Coarse());
  ASSERT_TRUE(r.converged);
  std::printf("3-D data: eta fitted %.5f m +- %.2g, least squares %.5f m, rms errors", r.eta_m,
              r.eta_std_error_m, eta_ls);
  for (double e : r.rms_relative_error) std::printf(" %.3f", e);
  EXPECT_NEAR(r.eta_m / eta_ls, 1.0, 0.05);
  EXPECT_GT(r.eta_m, 2 * electric::kPaperEta_m);  // far from the 2-D synthesizer's default
  // Held out: fit on configurations 0-3, predict 4.
  LabData train = data;
  train.measurements.clear();
  std::vector<Measurement> test;
  for (const Measurement& m : data.measurements)
    (m.config < 4 ? train.measurements : test).push_back(m);
  const CalibrationResult t = Fit(train, I2D, Coarse());
  double sq = 0.0;
  for (const Measurement& m : test)
    sq += std::pow(t.eta_m * I2D[m.config][m.electrode] / m.current_A - 1.0, 2);
  const double held_out = std::sqrt(sq / test.size());
  std::printf("; held-out rms relative error %.3f\n", held_out);
  EXPECT_LT(held_out, 0.15);
  // The object-induced changes against the configuration without the object: the 2-D model
  // overestimates them (docs/eta.md), and eta cancels from dI/I, so no fit repairs it.
  const ObjectChanges oc = CompareObjectChanges(r, data);
  for (int e = 0; e < 5; ++e) {
    std::printf("e%d: %d pairs, measured dI/I rms %.4f, error %.4f, slope %.2f\n", e + 1,
                oc.pairs[e], oc.measured_rms[e], oc.error_rms[e], oc.slope[e]);
    EXPECT_EQ(oc.pairs[e], 4);
    EXPECT_GT(oc.slope[e], 2.0) << e;  // measured here: 2.9-4.7
  }
}

// A lab the fit is not told about (docs/calibration.md "A lab the fit does not know"): the 3-D
// data made with the water 4 % more conductive than the data file says, the electrodes'
// potentials off by up to 0.1 V and the electrodes up to 2 mm from their nominal places. The
// targets, stated before the run: the fitted 2-D model within 10 % rms of every electrode (the
// paper's claim for its own fit), eta moved by the conductivity's 4 % to within 3 % (what the
// potentials and places may add), and the object-induced changes still overestimated (slope > 2:
// no deviation of the lab repairs the 2-D model's dI/I).
TEST(Calibration, ALabThatDiffersFromItsDataFileIsFittedWithinItsTargets) {
  SynthesisOptions o = Noiseless3d(5);
  std::vector<std::array<double, 5>> I2D;
  const LabData nominal = Synthesize(o, Coarse(), &I2D);
  o.lab.conductivity_scale = 1.04;
  o.lab.potential_offsets_V = {0.08, -0.05, 0.03, -0.1, 0.06};
  o.lab.electrode_shifts_m = {0.002, -0.0015, 0.001, -0.002, 0.0015};
  const LabData lab = Synthesize(o, Coarse());
  ASSERT_EQ(lab.measurements.size(), nominal.measurements.size());
  // The data file says the same of both: the deviations are the lab's, not the file's.
  for (std::size_t k = 0; k < lab.configurations.size(); ++k) {
    EXPECT_EQ(lab.configurations[k].head_V, nominal.configurations[k].head_V);
    EXPECT_EQ(lab.configurations[k].object_x_m, nominal.configurations[k].object_x_m);
  }
  const CalibrationResult rn = Fit(nominal, I2D, Coarse());
  const CalibrationResult r = Fit(lab, I2D, Coarse());
  ASSERT_TRUE(rn.converged && r.converged);
  std::printf("eta nominal lab %.5f m, the deviating lab %.5f m (ratio %.4f); rms errors", rn.eta_m,
              r.eta_m, r.eta_m / rn.eta_m);
  for (double e : r.rms_relative_error) std::printf(" %.4f", e);
  std::printf("\n");
  EXPECT_NEAR(r.eta_m / rn.eta_m, 1.04, 0.03);
  for (int e = 0; e < 5; ++e) EXPECT_LT(r.rms_relative_error[e], 0.10) << "e" << e + 1;
  const ObjectChanges oc = CompareObjectChanges(r, lab);
  for (int e = 0; e < 5; ++e) {
    std::printf("e%d: measured dI/I rms %.4f, slope %.2f\n", e + 1, oc.measured_rms[e],
                oc.slope[e]);
    EXPECT_GT(oc.slope[e], 2.0) << "e" << e + 1;
  }
  // The deviations reach the 3-D solve: the currents differ from the nominal lab's.
  double worst = 0.0;
  for (std::size_t i = 0; i < lab.measurements.size(); ++i)
    worst = std::max(
        worst, std::abs(lab.measurements[i].current_A / nominal.measurements[i].current_A - 1.04));
  EXPECT_GT(worst, 1e-3) << "potentials and places changed nothing beyond the conductivity";
}

TEST(Calibration, ALabDeviationNeedsThe3dModel) {
  SynthesisOptions o;
  o.configs = 2;
  o.lab.conductivity_scale = 1.02;
  try {
    Synthesize(o, Coarse());
    ADD_FAILURE() << "a deviating lab on the 2-D model was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("needs the 3-D model"), std::string::npos) << e.what();
  }
  const LabDeviation a = LabDeviation::Draw(3), b = LabDeviation::Draw(3),
                     c = LabDeviation::Draw(4);
  EXPECT_EQ(a.ToJson(), b.ToJson());
  EXPECT_NE(a.ToJson(), c.ToJson());
  EXPECT_LE(std::abs(a.conductivity_scale - 1.0), 0.05);
  for (int e = 0; e < 5; ++e) {
    EXPECT_LE(std::abs(a.potential_offsets_V[e]), 0.1);
    EXPECT_LE(std::abs(a.electrode_shifts_m[e]), 0.002);
  }
}

// 3-D data at two water depths: eta depends on depth (docs/eta.md), so a law linear in depth
// must be preferred, and its eta at each depth must be the least-squares eta of that depth's
// configurations (what `efish eta` computes) to 5 %.
TEST(Calibration, ALawInDepthFitsThe3dModelAtTwoDepths) {
  SynthesisOptions o = Noiseless3d(6);
  o.depths_m = {0.12, 0.3};
  std::vector<std::array<double, 5>> I2D;
  const LabData data = Synthesize(o, Coarse(), &I2D);
  const auto scores = CompareEtaLaws(data, I2D, Coarse());
  for (const EtaLawScore& s : scores) {
    std::printf("%s: %d parameters, aic %.1f, held-out %.4f +- %.4f, eta %.5f\n", ToString(s.law),
                s.parameters, s.aic, s.held_out_rms, s.held_out_se, s.eta_m);
  }
  ASSERT_TRUE(scores[2].identifiable);
  EXPECT_EQ(scores[2].folds, 6);
  EXPECT_LT(scores[2].held_out_rms, scores[0].held_out_rms);
  EXPECT_LT(scores[2].aic, scores[0].aic);
  EXPECT_STREQ(ToString(PreferredLaw(scores)), ToString(EtaLaw::kLinearInDepth));
  CalibrationConfig c = Coarse();
  c.eta_law = EtaLaw::kLinearInDepth;
  const CalibrationResult r = Fit(data, I2D, c);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.depth_ref_m, 0.21, 1e-12);
  for (double depth : o.depths_m) {
    double num = 0.0, den = 0.0;
    for (const Measurement& m : data.measurements) {
      if (data.configurations[m.config].water_depth_m != depth) continue;
      num += I2D[m.config][m.electrode] * m.current_A;
      den += I2D[m.config][m.electrode] * I2D[m.config][m.electrode];
    }
    Configuration at;
    at.water_depth_m = depth;
    std::printf("depth %.2f m: eta of the law %.5f m, least squares %.5f m\n", depth,
                r.EtaOf(at, 0), num / den);
    EXPECT_NEAR(r.EtaOf(at, 0) / (num / den), 1.0, 0.05) << depth;
  }
  EXPECT_GT(r.eta_depth_slope, 0.0);  // shallower water, smaller eta
}

TEST(Calibration, HuberResistsOutliersWhereLeastSquaresIsBiased) {
  SynthesisOptions o;
  o.configs = 16;
  o.outliers = 0.05;
  o.seed = 7;
  LabData d = Data().data;
  Redraw(d, Data().I2D, o);
  int outliers = 0;
  for (std::size_t i = 0; i < d.measurements.size(); ++i) {
    const auto& m = d.measurements[i];
    outliers += std::abs(m.current_A / (0.0165 * Data().I2D[m.config][m.electrode]) - 1.5) < 1e-12;
  }
  ASSERT_GE(outliers, 2);
  CalibrationConfig plain = Coarse(), huber = Coarse();
  huber.loss = Loss::kHuber;
  const double e_plain = std::abs(Fit(d, Data().I2D, plain).eta_m / 0.0165 - 1);
  const double e_huber = std::abs(Fit(d, Data().I2D, huber).eta_m / 0.0165 - 1);
  EXPECT_LT(e_huber, 0.01);
  EXPECT_GT(e_plain, 0.01);
  EXPECT_GT(e_plain, 3 * e_huber);
}

TEST(Calibration, GainsAndOffsetsCanBeFitted) {
  SynthesisOptions o;
  o.configs = 16;
  o.gains = {1.1, 0.9, 1.0, 1.05, 0.95};
  o.noise = 0.002;
  LabData d = Data().data;
  Redraw(d, Data().I2D, o);
  CalibrationConfig c = Coarse();
  c.fit_eta = false;  // gains and eta are not separable: fix eta, fit the gains
  c.eta_initial_m = 0.0165;
  c.fit_gains = true;
  const CalibrationResult r = Fit(d, Data().I2D, c);
  for (int e = 0; e < 5; ++e)
    EXPECT_NEAR(r.Parameter("gain_e" + std::to_string(e + 1)).value, o.gains[e], 0.01) << e;
  EXPECT_EQ(r.within_10_percent, 1.0);
}

// Data made with one eta (2-D model, 1 % noise): the comparison must not prefer a law with
// more parameters, and a per-electrode eta or a depth slope it fits must be what the data hold.
TEST(Calibration, EtaLawsAreComparedAndTheExtraParametersOfAWrongLawAreNotPreferred) {
  const LabData& d = Data().data;
  CalibrationConfig c = Coarse();
  const auto scores = CompareEtaLaws(d, Data().I2D, c);
  ASSERT_EQ(scores.size(), 3u);
  EXPECT_EQ(scores[0].law, EtaLaw::kOne);
  EXPECT_EQ(scores[0].folds, 16);
  EXPECT_LT(scores[0].aic, scores[1].aic);  // per_electrode: 4 parameters more, for noise
  EXPECT_FALSE(scores[2].identifiable);     // one depth
  EXPECT_NE(scores[2].note.find("one water depth (0.3 m)"), std::string::npos) << scores[2].note;
  EXPECT_STREQ(ToString(PreferredLaw(scores)), ToString(EtaLaw::kOne));
  c.eta_law = EtaLaw::kPerElectrode;
  const CalibrationResult r = Fit(d, Data().I2D, c);
  for (int e = 0; e < 5; ++e) {
    const ParameterEstimate& p = r.Parameter("eta_e" + std::to_string(e + 1) + "_m");
    EXPECT_NEAR(p.value, 0.0165, 3 * p.std_error) << e;
  }
  EXPECT_NEAR(r.eta_m, 0.0165, 3 * r.eta_std_error_m);
  EXPECT_GT(r.eta_std_error_m, 0.0);

  // The same data said to come from two depths (the 2-D model has none): a slope within its
  // error of zero, and the one eta still preferred by AIC.
  LabData two = d;
  for (std::size_t k = 1; k < two.configurations.size(); k += 2)
    two.configurations[k].water_depth_m = 0.15;
  c.eta_law = EtaLaw::kLinearInDepth;
  const CalibrationResult depth = Fit(two, Data().I2D, c);
  const ParameterEstimate& slope = depth.Parameter("eta_depth_slope");
  EXPECT_NEAR(depth.depth_ref_m, 0.225, 1e-12);
  EXPECT_GT(slope.std_error, 0.0);
  EXPECT_LT(std::abs(slope.value), 3 * slope.std_error);
  const auto s2 = CompareEtaLaws(two, Data().I2D, Coarse());
  ASSERT_TRUE(s2[2].identifiable);
  std::printf("one: bic %.3f held-out %.5f +- %.5f; depth: bic %.3f held-out %.5f +- %.5f\n",
              s2[0].bic, s2[0].held_out_rms, s2[0].held_out_se, s2[2].bic, s2[2].held_out_rms,
              s2[2].held_out_se);
  // A spurious parameter lowers chi^2 by a chi^2(1) draw: AIC (penalty 2) takes it 16 % of the
  // time (it does on this draw), BIC (ln 80 = 4.4) 4 %; the held-out error cannot tell a
  // difference of a hair, so the one-standard-error rule keeps the one eta.
  EXPECT_LT(s2[0].bic, s2[2].bic);
  EXPECT_STREQ(ToString(PreferredLaw(s2)), ToString(EtaLaw::kOne));
}

// Per-electrode amplifier gains the fit is not told about: a per-electrode eta absorbs them and
// must win, by AIC and by the held-out error, with each electrode's eta = eta * gain.
TEST(Calibration, APerElectrodeEtaWinsWhereTheElectrodesDiffer) {
  SynthesisOptions o;
  o.configs = 16;
  o.gains = {1.0, 1.06, 0.96, 1.0, 1.03};
  LabData d = Data().data;
  Redraw(d, Data().I2D, o);
  const auto scores = CompareEtaLaws(d, Data().I2D, Coarse());
  EXPECT_LT(scores[1].aic, scores[0].aic);
  EXPECT_LT(scores[1].held_out_rms, scores[0].held_out_rms);
  EXPECT_STREQ(ToString(PreferredLaw(scores)), ToString(EtaLaw::kPerElectrode));
  CalibrationConfig c = Coarse();
  c.eta_law = EtaLaw::kPerElectrode;
  const CalibrationResult r = Fit(d, Data().I2D, c);
  for (int e = 0; e < 5; ++e)
    EXPECT_NEAR(r.eta_per_electrode_m[e] / (0.0165 * o.gains[e]), 1.0, 0.01) << e;
}

// On noise-free data from the fitted model itself the object-induced changes are reproduced
// exactly: slope 1, no error (the check of CompareObjectChanges' bookkeeping).
TEST(Calibration, ObjectChangesOfTheModelsOwnDataAreExact) {
  SynthesisOptions o;
  o.configs = 16;
  o.noise = 0.0;
  LabData d = Data().data;
  Redraw(d, Data().I2D, o);
  const ObjectChanges oc = CompareObjectChanges(Fit(d, Data().I2D, Coarse()), d);
  for (int e = 0; e < 5; ++e) {
    EXPECT_EQ(oc.pairs[e], 15);
    EXPECT_GT(oc.measured_rms[e], 1e-3) << e;
    EXPECT_LT(oc.error_rms[e], 1e-9) << e;
    EXPECT_NEAR(oc.slope[e], 1.0, 1e-9) << e;
  }
  // Without the reference configuration there is nothing to compare.
  LabData no_ref = d;
  no_ref.configurations[0].has_object = true;
  no_ref.configurations[0].object_x_m = 0.3;
  no_ref.configurations[0].object_radius_m = 0.02;
  EXPECT_EQ(CompareObjectChanges(Fit(d, Data().I2D, Coarse()), no_ref).Total(), 0);
}

TEST(Calibration, LawsTheDataCannotFitAreRefusedNamingTheKey) {
  CalibrationConfig c = Coarse();
  c.source = "calib.yaml";
  c.eta_law = EtaLaw::kLinearInDepth;
  try {
    Fit(Data().data, Data().I2D, c);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "calib.yaml: eta_law: linear_in_depth: the data has one water depth (0.3 m): a law "
              "in depth needs configurations at two depths or more");
  }
  c.eta_law = EtaLaw::kPerElectrode;
  c.fit_gains = true;
  EXPECT_THROW(Fit(Data().data, Data().I2D, c), InputError);
  const auto yaml = std::filesystem::temp_directory_path() / "efish_calib_law.yaml";
  std::ofstream(yaml) << "eta_law: per_electrod\n";
  try {
    CalibrationConfig::Load(yaml);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("eta_law: expected one of {one, per_electrode, "
                                         "linear_in_depth}, got 'per_electrod'"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(yaml) << "eta_law: linear_in_depth\ncompare_eta_laws: false\n";
  const CalibrationConfig loaded = CalibrationConfig::Load(yaml);
  EXPECT_EQ(loaded.eta_law, EtaLaw::kLinearInDepth);
  EXPECT_FALSE(loaded.compare_eta_laws);
}

std::string Header() {
  return "config,tank_width_m,tank_height_m,robot_x_m,robot_y_m,robot_heading_deg,q1_deg,q2_deg,"
         "object_shape,"
         "object_x_m,object_y_m,object_radius_m,object_class,electrode,head_V,tail_V,current,"
         "current_unit\n";
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseLabData(text, "lab.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Every key of the calibration file, read by the scenario's schema reader: one line naming the
// file, the line and the key, with the rule.
TEST(Calibration, EachKeyOfABadCalibrationFileIsNamedWithItsLine) {
  auto error = [](const std::string& text) {
    try {
      CalibrationConfig::Parse(text, "calib.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  for (const char* key : {"fit_eta", "fit_gains", "fit_offsets", "fit_contact", "compare_eta_laws"})
    EXPECT_EQ(error(std::string("relative_sigma: 0.02\n") + key + ": perhaps\n"),
              std::string("calib.yaml:2: ") + key + ": expected true or false, got 'perhaps'");
  for (const char* key : {"loss_scale", "eta_initial_m", "eta_min_m", "eta_max_m", "relative_sigma",
                          "conductivity_S_m", "scene_element_m", "robot_element_m"}) {
    EXPECT_EQ(error(std::string("fit_eta: true\n") + key + ": 0\n"),
              std::string("calib.yaml:2: ") + key + ": expected a positive number, got 0");
    EXPECT_EQ(error(std::string(key) + ": [1]\n"),
              std::string("calib.yaml:1: ") + key + ": expected a positive number, got a list");
  }
  EXPECT_EQ(error("loss: l1\n"),
            "calib.yaml:1: loss: expected one of {none, huber, cauchy}, got 'l1'");
  EXPECT_EQ(error("fit_eta: true\neta_law: two\n"),
            "calib.yaml:2: eta_law: expected one of {one, per_electrode, linear_in_depth}, got "
            "'two'");
  EXPECT_EQ(error("eta_min_m: 0.5\neta_max_m: 0.1\n"),
            "calib.yaml:1: eta_min_m: must be below eta_max_m (eta_min_m 0.5, eta_initial_m 0.01, "
            "eta_max_m 0.1)");
  EXPECT_EQ(error("eta_min_m: 0.001\neta_initial_m: 2\n"),
            "calib.yaml:2: eta_initial_m: must lie in [eta_min_m, eta_max_m] (eta_min_m 0.001, "
            "eta_initial_m 2, eta_max_m 1)");
  EXPECT_EQ(error("eta_min_m: 0.02\n"),
            "calib.yaml:1: eta_initial_m: must lie in [eta_min_m, eta_max_m] (eta_min_m 0.02, "
            "eta_initial_m 0.01, eta_max_m 1)");
  EXPECT_NE(error("fit_eta: true\nfit_gain: true\n")
                .find("calib.yaml:2: fit_gain: unknown key (known keys here: "),
            std::string::npos);
  EXPECT_EQ(error("loss: huber\nloss: cauchy\n"),
            "calib.yaml:2: loss: duplicate key (first at line 1)");
  const CalibrationConfig c =
      CalibrationConfig::Parse("loss: cauchy\neta_law: per_electrode\n", "c");
  EXPECT_EQ(c.loss, Loss::kCauchy);
  EXPECT_EQ(c.eta_law, EtaLaw::kPerElectrode);
  EXPECT_STREQ(ToString(EtaLaw::kLinearInDepth), "linear_in_depth");
  // Printed resolved (efish calibrate --check), read back: the same options.
  CalibrationConfig d;
  d.loss = Loss::kHuber;
  d.eta_law = EtaLaw::kLinearInDepth;
  d.fit_gains = true;
  d.eta_max_m = 0.25;
  d.robot_element_m = 0.004;
  const CalibrationConfig e = CalibrationConfig::Parse(d.ToYaml(), "printed");
  EXPECT_EQ(e.loss, d.loss);
  EXPECT_EQ(e.eta_law, d.eta_law);
  EXPECT_EQ(e.fit_gains, d.fit_gains);
  EXPECT_EQ(e.eta_max_m, d.eta_max_m);
  EXPECT_EQ(e.robot_element_m, d.robot_element_m);
  EXPECT_NE(d.ToYaml().find("compare_eta_laws: true"), std::string::npos) << d.ToYaml();
}

TEST(LabData, ParsesAndRejectsBadFilesNamingTheLine) {
  const std::string row = "a,2,1.5,0,0,0,0,0,circle,0.1,0.1,0.02,insulating,e1,-5,5,1.2,mA\n";
  const LabData d = ParseLabData(Header() + row, "lab.csv");
  ASSERT_EQ(d.measurements.size(), 1u);
  EXPECT_DOUBLE_EQ(d.measurements[0].current_A, 1.2e-3);
  EXPECT_NE(ErrorOf("config,current\na,1\n").find("missing column 'tank_width_m'"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(Header() + "a,2,1.5,0,0,0,0,0,circle,0.1,0.1,0.02,insulating,e1,-5,5,1.2,kA\n"),
            "lab.csv:2: unknown current unit 'kA' (expected A, mA, uA or nA)");
  EXPECT_EQ(ErrorOf(Header() + "a,2,1.5,0,0,0,0,0,circle,0.1,0.1,0.02,insulating,e1,-5,5,nan,mA\n"),
            "lab.csv:2: column current: expected a finite number, got 'nan'");
  EXPECT_EQ(ErrorOf(Header() + row + row), "lab.csv:3: duplicate row for config 'a' electrode e1");
  // A misspelled optional column is an error, not a column silently ignored.
  const std::string misspelled = Header().substr(0, Header().size() - 1) + ",current_sd\n";
  EXPECT_NE(ErrorOf(misspelled + row.substr(0, row.size() - 1) + ",0.01\n")
                .find("lab.csv: column 'current_sd' is not a column of the lab format (config, "),
            std::string::npos);
  EXPECT_NE(ErrorOf(Header() + "a,2,1.5,0,0,0,0,0,circle,0.1,0.1,0.02,insulating,e7,-5,5,1,mA\n")
                .find("unknown electrode 'e7'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Header() + "a,2,1.5,0,0,0,0,0,square,0.1,0.1,0.02,insulating,e1,-5,5,1,mA\n")
                .find("object_shape"),
            std::string::npos);
}

// Rows the fit cannot use, refused naming the line (each was accepted before: joints the outline
// is not tested for fitted as given; equal potentials fitted to eta = its start value +- inf;
// a configuration redefined with other joints kept the first; a quoted decimal comma read as
// two cells).
TEST(LabData, RowsTheModelCannotUseAreRefused) {
  EXPECT_EQ(ErrorOf(Header() + "a,2,1.5,0,0,0,100,0,none,0,0,0,insulating,e1,-5,5,1.2,mA\n"),
            "lab.csv:2: q1_deg, q2_deg: joint angle q1 = 100 deg is outside the +-90 deg the "
            "robot's outline is tested for");
  EXPECT_EQ(ErrorOf(Header() + "a,2,1.5,0,0,0,0,0,none,0,0,0,insulating,e1,5,5,1.2,mA\n"),
            "lab.csv:2: head_V = tail_V = 5 V: no current flows between the robot's electrodes, "
            "so the row says nothing of eta, the gains or the contact terms");
  EXPECT_EQ(ErrorOf(Header() + "a,2,1.5,0,0,0,0,0,none,0,0,0,insulating,e1,-5,5,1.2,mA\n" +
                    "a,2,1.5,0,0,0,10,0,none,0,0,0,insulating,e2,-5,5,1.2,mA\n"),
            "lab.csv:3: config 'a' was given a different geometry on an earlier line");
  EXPECT_EQ(ErrorOf(Header() + "a,2,1.5,0,0,0,0,0,none,0,0,0,insulating,e1,-5,5,\"1,2\",mA\n"),
            "lab.csv:2: column current: expected a finite number, got '1,2'");
  const LabData quoted = ParseLabData(
      Header() + "\"a, b\",2,1.5,0,0,0,0,0,none,0,0,0,insulating,e1,-5,5, \"1.5\" ,mA\n",
      "lab.csv");
  EXPECT_EQ(quoted.configurations[0].id, "a, b");
  EXPECT_DOUBLE_EQ(quoted.measurements[0].current_A, 1.5e-3);
  EXPECT_EQ(ErrorOf(Header() + "a,2,1.5,0,0,0,0,0,none,0,0,0,insulating,e1,-5,5,\"1.2,mA\n"),
            "lab.csv:2: a quoted cell is not closed on its line (cells 17 on)");
}

// A fit whose residuals are not numbers is refused before the solves; a fit the data cannot
// determine is a failure the command reports (it printed eta at its start value "+- inf" and
// exited 0).
TEST(Calibration, AFitThatFailsSaysWhy) {
  LabData data = Data().data;
  data.source = "lab.csv";
  data.measurements[2].current_A = 1e308;
  data.measurements[2].std_A = 1e-6;
  try {
    CheckCalibration(data, Coarse());
    ADD_FAILURE() << "a residual of 1e314 sigmas was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lab.csv:" + std::to_string(data.measurements[2].line) +
                                         ": a current of 1e+308 A"),
              std::string::npos)
        << e.what();
  }
  // The 2-D currents all zero: nothing determines eta.
  std::vector<std::array<double, 5>> zero(Data().I2D.size());
  for (auto& z : zero) z.fill(0.0);
  const CalibrationResult r = Fit(Data().data, zero, Coarse());
  EXPECT_FALSE(r.failure.empty());
  EXPECT_TRUE(Fit(Data().data, Data().I2D, Coarse()).failure.empty());
  // Element sizes the memory cannot hold are refused before any mesh is made.
  CalibrationConfig tiny = Coarse();
  tiny.source = "calib.yaml";
  tiny.scene_element_m = 1e-5;
  try {
    CheckCalibration(Data().data, tiny);
    ADD_FAILURE() << "a 1e-5 m element was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("calib.yaml: scene_element_m, robot_element_m: the 2-D "
                                          "meshes would have up to ",
                                          0),
              0u)
        << e.what();
  }
}

// The optional 3-D columns: old files (without them) keep the defaults, new values are checked
// naming the line, and a saved file reads back the same.
TEST(LabData, ThreeDimensionalColumnsAreOptionalAndChecked) {
  const std::string old_row = "a,2,1.5,0,0,0,0,0,circle,0.1,0.1,0.02,insulating,e1,-5,5,1.2,mA\n";
  const LabData old = ParseLabData(Header() + old_row, "lab.csv");
  EXPECT_EQ(old.configurations[0].water_depth_m, 0.3);
  EXPECT_FALSE(old.configurations[0].robot_axis_height_m);
  EXPECT_FALSE(old.configurations[0].object_z_m);
  const std::string header =
      Header().substr(0, Header().size() - 1) + ",water_depth_m,robot_axis_height_m,object_z_m\n";
  const std::string base = "a,2,1.5,0,0,0,0,0,";
  const LabData d = ParseLabData(
      header + base + "sphere,0.1,0.1,0.02,conducting,e1,-5,5,1.2,mA,0.2,0.08,0.05\n", "lab.csv");
  const Configuration& c = d.configurations[0];
  EXPECT_EQ(c.water_depth_m, 0.2);
  EXPECT_EQ(*c.robot_axis_height_m, 0.08);
  EXPECT_EQ(*c.object_z_m, 0.05);
  // Empty cells keep the defaults.
  const LabData e =
      ParseLabData(header + base + "circle,0.1,0.1,0.02,insulating,e1,-5,5,1.2,mA,,,\n", "lab.csv");
  EXPECT_EQ(e.configurations[0].water_depth_m, 0.3);
  EXPECT_EQ(ErrorOf(header + base + "circle,0.1,0.1,0.02,insulating,e1,-5,5,1.2,mA,deep,,\n"),
            "lab.csv:2: column water_depth_m: expected a finite number, got 'deep'");
  EXPECT_NE(ErrorOf(header + base + "circle,0.1,0.1,0.02,insulating,e1,-5,5,1.2,mA,0.2,0.25,\n")
                .find("lab.csv:2: robot_axis_height_m must lie between"),
            std::string::npos);
  EXPECT_NE(ErrorOf(header + base + "sphere,0.1,0.1,0.02,insulating,e1,-5,5,1.2,mA,0.2,,0.01\n")
                .find("lab.csv:2: the sphere"),
            std::string::npos);
  EXPECT_NE(ErrorOf(header + base + "sphere,0.1,0.1,0.02,insulating,e1,-5,5,1.2,mA,0.2,,\n")
                .find("lab.csv:2: object_shape sphere needs column object_z_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf(header + base + "circle,0.1,0.1,0.02,insulating,e1,-5,5,1.2,mA,0.2,,0.1\n")
                .find("object_z_m is for object_shape sphere only"),
            std::string::npos);
  // Round trip through the writer.
  const auto path = std::filesystem::temp_directory_path() / "efish_lab_3d.csv";
  SaveLabData(d, path);
  const LabData back = LoadLabData(path);
  EXPECT_EQ(back.configurations[0].water_depth_m, 0.2);
  EXPECT_EQ(*back.configurations[0].object_z_m, 0.05);
  EXPECT_EQ(*back.configurations[0].robot_axis_height_m, 0.08);
  // A sphere has no 2-D model: the 2-D calibration refuses it by configuration.
  EXPECT_THROW(SolveConfigurations(d, Coarse()), InputError);
}

}  // namespace
}  // namespace efish::calibration
