#include "efish/control/sensing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "efish/core/error.h"
#include "efish/core/types.h"
#include "efish/electric/free_space.h"

namespace efish::control {
namespace {

Currents Constant(double c) {
  Currents I;
  I.fill(c);
  return I;
}

TEST(PeriodMean, SinusoidPlusConstantGivesTheConstant) {
  PeriodMean pm(1000);
  const double c = 1.7e-3, a = 2e-4, rate = 20.0;
  double phase = 0.3;
  double nu = 0.8;
  int n = 0;
  for (; n < 200; ++n) {  // 10 s at 0.8 Hz
    pm.Add(n / rate, Constant(c + a * std::sin(phase)));
    phase += 2 * kPi * nu / rate;
  }
  EXPECT_TRUE(pm.Full(nu));
  EXPECT_NEAR(pm.Mean(nu)[0], c, 1e-12 * c);
  // The frequency changes (the signal's too, phase continuous): once a whole new period has
  // passed the mean is exact again over the new window.
  nu = 1.0;
  // The last old-regime sample is n - 1; 21 more samples make a window [n, n + 20] of 20 new steps.
  for (int k = 0; k < 21; ++k, ++n) {
    pm.Add(n / rate, Constant(c + a * std::sin(phase)));
    phase += 2 * kPi * nu / rate;
  }
  EXPECT_NEAR(pm.Mean(nu)[2], c, 1e-12 * c);
}

TEST(PeriodMean, WindowStartInsideAnIntervalIsExactForLinearSignals) {
  PeriodMean pm(100);
  for (int n = 0; n < 50; ++n) pm.Add(0.05 * n, Constant(1.0 + 0.3 * (0.05 * n)));
  // Window of 1/0.7 s: mean of a linear signal = its value at the window centre.
  const double t_end = 0.05 * 49, T = 1 / 0.7;
  EXPECT_NEAR(pm.Mean(0.7)[1], 1.0 + 0.3 * (t_end - T / 2), 1e-13);
}

TEST(Avoidance, TurnsAwayFromTheSideWhoseCurrentDrops) {
  AvoidanceOptions o;
  o.beta_f = o.beta_h = 1e3;
  o.dead_zone = 0.01;
  const Currents free0 = {1.7e-3, 1.83e-3, 1.7e-3, -2.6e-3, -2.6e-3};
  Currents right = free0, left = free0;
  right[2] -= 1e-4;  // object on the right: I3 drops
  left[0] -= 1e-4;
  EXPECT_GT(Avoid(o, right, free0).alpha_rad, 0.0);  // turn left
  EXPECT_LT(Avoid(o, left, free0).alpha_rad, 0.0);   // turn right
  EXPECT_EQ(Avoid(o, free0, free0).alpha_rad, 0.0);  // free space: dead zone
  Currents both = right;
  both[1] -= 5e-4;  // and something in front
  EXPECT_GT(Avoid(o, both, free0).c_h, 0.0);
  o.beta_alpha = 10.0;
  EXPECT_DOUBLE_EQ(Avoid(o, right, free0).alpha_rad, o.max_alpha_rad());  // saturation
  o.front = FrontTerm::kLiteral;
  EXPECT_NEAR(Avoid(o, free0, free0).c_h, o.beta_h * 2 * free0[1], 1e-15);
}

TEST(Avoidance, ContrastFrontTermIgnoresACommonScaleOfTheHeadCurrents) {
  AvoidanceOptions o;
  o.beta_f = o.beta_h = 1e3;
  o.dead_zone = 0.0;
  o.front = FrontTerm::kContrast;
  const Currents ref = {1.7e-3, 1.83e-3, 1.7e-3, -2.6e-3, -2.6e-3};
  Currents scaled = ref, ahead = ref;
  for (int i = 0; i < 3; ++i) scaled[i] *= 0.9;  // the tank lowers all three together
  ahead[1] -= 5e-5;                              // something in front lowers I2 only
  EXPECT_NEAR(Avoid(o, scaled, ref).c_h, 0.0, 1e-15);
  // r = 2 I2 / (I1 + I3) drops by 5e-5 / 1.7e-3, times beta_h I2_ref.
  EXPECT_NEAR(Avoid(o, ahead, ref).c_h, 1e3 * ref[1] * (5e-5 / 1.7e-3), 1e-12);
  o.front = FrontTerm::kDeviation;
  EXPECT_GT(std::abs(Avoid(o, scaled, ref).c_h), 0.1);  // the plain deviation sees the scale
  // Approach only: a front signal above its reference does not steer.
  o.front = FrontTerm::kContrast;
  o.approach_only = true;
  Currents freer = ref;
  freer[1] += 5e-5;
  EXPECT_EQ(Avoid(o, freer, ref).c_h, 0.0);
  EXPECT_NEAR(Avoid(o, ahead, ref).c_h, 1e3 * ref[1] * (5e-5 / 1.7e-3), 1e-12);
  o.approach_only = false;
  EXPECT_LT(Avoid(o, freer, ref).c_h, 0.0);
}

TEST(FreeSpaceTable, InterpolatesAndRejectsBadFiles) {
  const FreeSpaceTable t({-0.1, 0.0, 0.2}, {Constant(1.0), Constant(2.0), Constant(4.0)});
  EXPECT_DOUBLE_EQ(t.At(0.1)[0], 3.0);
  EXPECT_DOUBLE_EQ(t.At(-1.0)[4], 1.0);  // clamped
  const Currents c = CorrectCurrents(Constant(5.0), t, 0.1);
  EXPECT_DOUBLE_EQ(c[3], 5.0 - 3.0 + 2.0);
  const auto dir = std::filesystem::temp_directory_path();
  t.Save(dir / "efish_fs.csv", "test\nbuilt for: a robot");
  const FreeSpaceTable loaded = FreeSpaceTable::Load(dir / "efish_fs.csv");
  EXPECT_NEAR(loaded.At(0.2)[2], 4.0, 1e-9);  // alpha_deg to 1e-9
  EXPECT_EQ(loaded.notes(), (std::vector<std::string>{"test", "built for: a robot"}));
  EXPECT_TRUE(t.notes().empty());
  auto bad = [&](const std::string& text, const std::string& expect) {
    std::ofstream(dir / "efish_fs_bad.csv") << text;
    try {
      FreeSpaceTable::Load(dir / "efish_fs_bad.csv");
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  bad("alpha_deg,I1_A,I2_A,I3_A,I4_A\n0,1,2,3,4\n", "missing column 'I5_A'");
  bad("alpha_deg,I1_A,I2_A,I3_A,I4_A,I5_A\n0,1,2,nan,4,5\n",
      ":2: column I3_A: expected a finite number");
  bad("alpha_deg,I1_A,I2_A,I3_A,I4_A,I5_A\n0,1,2,3,4,5\n0,1,2,3,4,5\n",
      ":3: alpha_deg must increase");
}

TEST(FreeSpaceTable, BuiltTableIsMirrorSymmetric) {
  electric::FreeSpaceOptions o;
  o.alphas_deg = {-20, -10, 0, 10, 20};
  o.samples_per_period = 8;
  o.meshing.robot_element_m = 0.006;
  const FreeSpaceTable t = electric::BuildFreeSpaceTable(model::RobotGeometry{}, o);
  const auto& m = t.means();
  for (int k = 0; k < 5; ++k) {
    const auto& a = m[k];
    const auto& b = m[4 - k];
    EXPECT_NEAR(a[0] / b[2], 1.0, 1e-9);  // I1(alpha) = I3(-alpha)
    EXPECT_NEAR(a[1] / b[1], 1.0, 1e-9);  // I2 even
    EXPECT_NEAR(a[3] / b[4], 1.0, 1e-9);  // I4(alpha) = I5(-alpha)
  }
  EXPECT_GT(m[4][0], m[2][0]);  // bending left (alpha > 0) raises the left current
  EXPECT_LT(m[4][2], m[2][2]);
}

// In 3-D the table is solved with the 3-D model in unbounded water and uses the mirror symmetry
// (the mean at -alpha from the one at alpha, the half period at alpha = 0): it agrees with the
// mean of direct solves at every phase and curvature to the mesh's asymmetry (its triangulation
// is not mirror symmetric: 2-9e-5 on e1 and e3 at this coarse mesh, inside its discretisation
// error of ~1e-2), where a wrong mirror (no left-right swap, or e1 read for e2) is off by 1-12 %;
// and it is the 3-D model's, not the 2-D one times a factor (the 2-D/3-D ratio differs per
// electrode).
TEST(FreeSpaceTable, ThreeDimensionalTableIsTheMeanOfDirectSolves) {
  electric::FreeSpaceOptions o;
  o.alphas_deg = {-30, 0, 30};
  o.samples_per_period = 4;
  electric::Bem3dModel::Options m3;
  m3.meshing.robot_element_m = 0.03;
  m3.meshing.electrode_element_m = 0.012;
  m3.method = electric::Bem3dModel::Method::kCompressed;
  o.model_3d = m3;
  const model::RobotGeometry g;
  const FreeSpaceTable t = electric::BuildFreeSpaceTable(g, o);
  const auto model = electric::FreeSpaceModel(g, o);
  for (std::size_t k = 0; k < o.alphas_deg.size(); ++k) {
    GaitCommand gait = o.gait;
    gait.curvature_rad = DegToRad(o.alphas_deg[k]);
    Currents direct{};
    for (int j = 0; j < o.samples_per_period; ++j) {
      const auto I =
          model->Solve(electric::RobotPose{Pose2{}, electric::SteadyJoints(gait, 2 * kPi * j / 4)})
              .currents_A;
      for (int i = 0; i < kElectrodes; ++i) direct[i] += I[i] / 4;
    }
    for (int i = 0; i < kElectrodes; ++i)
      EXPECT_NEAR(t.means()[k][i] / direct[i], 1.0, 1e-3) << o.alphas_deg[k] << " e" << i + 1;
  }
  EXPECT_GT(t.means()[2][0], t.means()[1][0]);  // bending left raises the left current
  electric::FreeSpaceOptions o2 = o;
  o2.model_3d.reset();
  const FreeSpaceTable t2 = electric::BuildFreeSpaceTable(g, o2);
  const double r1 = t.means()[1][0] / t2.means()[1][0], r4 = t.means()[1][3] / t2.means()[1][3];
  EXPECT_GT(std::abs(r1 / r4 - 1.0), 1e-3) << r1 << " " << r4;
}

// The table a study's runs share: built once for the same inputs (threads asking at once wait for
// it), bit for bit the table BuildFreeSpaceTable makes, and a new one when any input differs.
TEST(FreeSpaceTable, SharedTablesAreTheBuiltOnesPerInput) {
  electric::FreeSpaceOptions o;
  o.alphas_deg = {-20, 0, 20};
  o.samples_per_period = 4;
  o.meshing.robot_element_m = 0.007;
  const FreeSpaceTable built = electric::BuildFreeSpaceTable(model::RobotGeometry{}, o);
  std::vector<FreeSpaceTable> shared(4, FreeSpaceTable({0.0}, {Constant(0.0)}));
  std::vector<std::thread> threads;
  for (auto& t : shared)
    threads.emplace_back([&] { t = electric::SharedFreeSpaceTable(model::RobotGeometry{}, o); });
  for (auto& t : threads) t.join();
  for (const auto& t : shared) {
    ASSERT_EQ(t.alphas(), built.alphas());
    for (std::size_t k = 0; k < built.means().size(); ++k)
      for (int i = 0; i < kElectrodes; ++i) EXPECT_EQ(t.means()[k][i], built.means()[k][i]);
  }
  electric::FreeSpaceOptions other = o;
  other.eta_m *= 2.0;  // currents scale with eta: a different table, not the cached one
  const FreeSpaceTable doubled = electric::SharedFreeSpaceTable(model::RobotGeometry{}, other);
  EXPECT_DOUBLE_EQ(doubled.means()[1][0], 2.0 * built.means()[1][0]);
}

}  // namespace
}  // namespace efish::control
