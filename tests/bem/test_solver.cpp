#include "efish/bem/solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "efish/core/error.h"
#include "element_table.h"

namespace efish::bem {
namespace {

ElementBc Dirichlet(double v, int electrode = -1) {
  return {Bc::kDirichlet, v, electrode};
}
ElementBc Neumann(double g) {
  return {Bc::kNeumann, g, -1};
}

Mesh Annulus(double a, double b, int n, double scale = 1.0) {
  Mesh m;
  AddCircle(
      m, Vec2::Zero(), b * scale, 2 * n, true, [](const Vec2&) { return Dirichlet(1.0, 1); },
      "outer");
  AddCircle(
      m, Vec2::Zero(), a * scale, n, false, [](const Vec2&) { return Dirichlet(0.0, 0); }, "inner");
  return m;
}

TEST(Solver, AnnulusCurrentMatchesTheClosedForm) {
  const double a = 0.1, b = 0.4;
  const Mesh m = Annulus(a, b, 128);
  ValidateMesh(m);
  const Solution s = SolveDense(m);
  const auto I = ElectrodeCurrents(m, s, 0.04, 1.0);
  const double exact = 2 * kPi * 0.04 * (1.0 - 0.0) / std::log(b / a);
  EXPECT_NEAR(I[0] / exact, 1.0, 2e-3);   // into the inner electrode (lower potential)
  EXPECT_NEAR(I[1] / exact, -1.0, 2e-3);  // out of the outer one
  EXPECT_LT(std::abs(ConservationResidual(m, s, 0.04, 1.0)), 1e-3 * exact);
}

// The degenerate scale itself: the annulus of radii 0.25 and 1 between electrodes at 0 and 1 V,
// whose outer circle has logarithmic capacity 1 in the unit used. The exact current is
// I = 2 pi gamma / ln 4 through both. With the plain ln(1/r) kernel the single layer of the
// outer circle's constant density vanishes on it, so that component of the flux is
// undetermined: the inner current stays right, the outer one is 20 % off at every mesh and the
// currents do not conserve. With ln(ell/r) (ell = the mesh diameter) both converge at second
// order.
TEST(Solver, DegenerateScaleAnnulusIsSolvedWhereThePlainKernelFails) {
  const double exact = 2 * kPi * 0.04 / std::log(4.0);
  std::vector<double> inner, outer;
  for (int n : {32, 64, 128}) {
    const Mesh m = Annulus(0.25, 1.0, n);
    const auto I = ElectrodeCurrents(m, SolveDense(m), 0.04, 1.0);
    inner.push_back(std::abs(I[0] / exact - 1));
    outer.push_back(std::abs(-I[1] / exact - 1));
    SolveOptions plain;
    plain.log_scale = 0.0;  // ln(ell) = 0: the textbook ln(1/r)
    const Solution p = SolveDense(m, plain);
    const auto Ip = ElectrodeCurrents(m, p, 0.04, 1.0);
    std::printf("n %3d: outer current error %.2e with ln(ell/r), %.2e with ln(1/r)\n", n,
                outer.back(), std::abs(-Ip[1] / exact - 1));
    EXPECT_GT(std::abs(-Ip[1] / exact - 1), 0.1) << n;
    EXPECT_GT(std::abs(ConservationResidual(m, p, 0.04, 1.0)), 0.1 * exact) << n;
  }
  for (int i = 0; i + 1 < 3; ++i) {
    EXPECT_GT(std::log2(inner[i] / inner[i + 1]), 1.9) << i;
    EXPECT_GT(std::log2(outer[i] / outer[i + 1]), 1.9) << i;
  }
}

TEST(Solver, CurrentsAreIndependentOfTheLengthUnit) {
  // Metres and millimetres: with ell = the mesh diameter they are the same discrete problem (the
  // kernel's scaling; the degenerate scale itself is checked above).
  for (double b : {0.4, 1.7 / 2, 2.5}) {
    const Mesh m = Annulus(0.1, b, 64, 1.0), mm = Annulus(0.1, b, 64, 1000.0);
    const auto I = ElectrodeCurrents(m, SolveDense(m), 0.04, 1.0);
    const auto Imm = ElectrodeCurrents(mm, SolveDense(mm), 0.04, 1.0);
    EXPECT_NEAR(Imm[0] / I[0], 1.0, 1e-9) << b;
  }
}

TEST(Solver, InsulatingCylinderInUniformField) {
  const double a = 0.05, E0 = 2.0;
  Mesh m;
  AddCircle(
      m, Vec2::Zero(), a, 256, false, [](const Vec2&) { return Neumann(0.0); }, "cyl");
  SolveOptions opt;
  opt.incident = [E0](const Vec2& x) { return -E0 * x.x(); };
  const Solution s = SolveDense(m, opt);
  double err = 0.0;
  for (int i = 0; i < m.size(); ++i) {
    const Vec2 c = m.elements[i].Midpoint();
    const double t = std::atan2(c.y(), c.x());
    err = std::max(err, std::abs(s.phi(i) - (-2 * E0 * a * std::cos(t))));
  }
  EXPECT_LT(err, 1e-3 * E0 * a);
  // Far field: phi -> -E0 x; field at a point off the cylinder against the exact solution.
  const Vec2 x(0.12, 0.07);
  const double r = x.norm(), t = std::atan2(x.y(), x.x());
  const FieldSample f = EvaluateField(m, s, x, opt);
  EXPECT_NEAR(f.phi, -E0 * r * std::cos(t) - E0 * a * a * std::cos(t) / r, 1e-5);
  const double er = E0 * std::cos(t) * (1 - a * a / (r * r));
  const double et = -E0 * std::sin(t) * (1 + a * a / (r * r));
  EXPECT_NEAR(f.e.x(), er * std::cos(t) - et * std::sin(t), 1e-4);
  EXPECT_NEAR(f.e.y(), er * std::sin(t) + et * std::cos(t), 1e-4);
}

TEST(Solver, ConductingAndConductiveCylinders) {
  const double a = 0.05, E0 = 1.0;
  SolveOptions opt;
  opt.incident = [E0](const Vec2& x) { return -E0 * x.x(); };
  for (double k : {0.2, 5.0, -1.0}) {  // -1: perfect conductor
    Mesh m;
    if (k < 0) {
      AddCircle(
          m, Vec2::Zero(), a, 256, false, [](const Vec2&) { return Neumann(0.0); }, "c",
          BoundaryKind::kFloating);
    } else {
      AddCircle(
          m, Vec2::Zero(), a, 256, false, [](const Vec2&) { return Neumann(0.0); }, "c",
          BoundaryKind::kTransmission, k);
    }
    const Solution s = SolveDense(m, opt);
    const double b2 = k < 0 ? 1.0 : (k - 1) / (k + 1);
    double err_q = 0.0;
    for (int i = 0; i < m.size(); ++i) {
      const Vec2 c = m.elements[i].Midpoint();
      const double t = std::atan2(c.y(), c.x());
      err_q = std::max(err_q, std::abs(s.q(i) - E0 * std::cos(t) * (1 + b2)));
    }
    EXPECT_LT(err_q, 2e-3 * E0) << k;
    if (k < 0) {
      EXPECT_NEAR(s.floating_potential[0], 0.0, 1e-12);
    } else {
      // Inside: uniform field 2/(1+k) E0 along x.
      const FieldSample f = EvaluateField(m, s, Vec2(0.01, 0.02), opt);
      EXPECT_NEAR(f.e.x(), 2 / (1 + k) * E0, 1e-3) << k;
      EXPECT_NEAR(f.e.y(), 0.0, 1e-3) << k;
    }
  }
}

TEST(Solver, RejectsBadGeometry) {
  Mesh m = Annulus(0.1, 0.4, 32);
  Mesh crossing;
  AddCircle(
      crossing, Vec2(0.35, 0.0), 0.1, 32, false, [](const Vec2&) { return Neumann(0.0); }, "rock");
  Append(m, crossing);
  EXPECT_THROW(ValidateMesh(m), InputError);
  Mesh outside = Annulus(0.1, 0.4, 32);
  Mesh far;
  AddCircle(
      far, Vec2(2.0, 0.0), 0.1, 32, false, [](const Vec2&) { return Neumann(0.0); }, "far");
  Append(outside, far);
  try {
    ValidateMesh(outside);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "far lies outside the tank");
  }
  Mesh open = Annulus(0.1, 0.4, 32);
  open.elements[3].b += Vec2(1e-3, 0);
  EXPECT_THROW(ValidateMesh(open), InputError);
}

// Meshing::size_of_tag: a segment of a coarse tag is cut at its size between the graded zones at
// its singular ends, which stay as element_size cuts them; a size <= 0 is element_size's.
TEST(Mesh, ATagOfItsOwnSizeIsCoarseOnlyBetweenItsGradedZones) {
  // A 0.2 m x 0.1 m box: tag 1 on the bottom side, tag 0 elsewhere.
  const TaggedPolygon box{{{0, 0}, {0.2, 0}, {0.2, 0.1}, {0, 0.1}}, {1, 0, 0, 0}, {}};
  Meshing fine{0.004, Grading::kAlgebraic};
  fine.graded_zone = 0.012;
  Meshing coarse = fine;
  coarse.size_of_tag = [](int tag) { return tag == 0 ? 0.01 : 0.0; };
  Mesh a, b;
  AddPolygon(
      a, box, true, [](int) { return ElementBc{}; }, fine, "a");
  AddPolygon(
      b, box, true, [](int) { return ElementBc{}; }, coarse, "b");
  // Elements of the bottom side (tag 1, y = 0) and of the graded zones (within 12 mm of a
  // corner) are the same; the rest of tag 0 is cut at 10 mm.
  auto graded_or_bottom = [](const Element& e) {
    const Vec2 m = e.Midpoint();
    const bool corner = (m.x() < 0.012 || m.x() > 0.188) && (m.y() < 0.012 || m.y() > 0.088);
    return m.y() == 0.0 || corner;
  };
  std::vector<Element> ka, kb;
  for (const Element& e : a.elements)
    if (graded_or_bottom(e)) ka.push_back(e);
  for (const Element& e : b.elements)
    if (graded_or_bottom(e)) kb.push_back(e);
  ASSERT_EQ(ka.size(), kb.size());
  for (std::size_t i = 0; i < ka.size(); ++i) {
    EXPECT_EQ(ka[i].a, kb[i].a) << i;
    EXPECT_EQ(ka[i].b, kb[i].b) << i;
  }
  double longest = 0.0;
  for (const Element& e : b.elements) longest = std::max(longest, e.Length());
  EXPECT_GT(longest, 0.008);  // the middle of the top side: (0.2 - 0.024) / 18
  EXPECT_LE(longest, 0.01 + 1e-12);
  EXPECT_LT(b.size(), a.size());
  coarse.size_of_tag = [](int) { return 0.0; };  // no size of its own: the same mesh
  Mesh c;
  AddPolygon(
      c, box, true, [](int) { return ElementBc{}; }, coarse, "c");
  ASSERT_EQ(c.size(), a.size());
  for (int i = 0; i < a.size(); ++i) EXPECT_EQ(c.elements[i].a, a.elements[i].a) << i;
}

}  // namespace
}  // namespace efish::bem

namespace efish::bem {
namespace {

// A tank, a circle and a small body: far pairs (d / L ~ 1000), near ones, and three boundaries.
Mesh KernelTestMesh() {
  Mesh m;
  TaggedPolygon tank{{{-1, -0.7}, {1, -0.7}, {1, 0.7}, {-1, 0.7}}, {0, 0, 0, 0}, {}};
  AddPolygon(
      m, tank, true, [](int) { return ElementBc{}; }, Meshing{0.05, Grading::kAlgebraic}, "t");
  AddCircle(
      m, Vec2(0.3, 0.2), 0.05, 40, false, [](const Vec2&) { return ElementBc{}; }, "c");
  TaggedPolygon body{{{-0.2, 0.0}, {0.1, -0.02}, {0.1, 0.02}}, {1, 0, 0}, {}};
  AddPolygon(
      m, body, false, [](int) { return ElementBc{}; }, Meshing{0.004, Grading::kAlgebraic}, "b");
  return m;
}

TEST(Solver, FastKernelRowsMatchThePerPairClosedForms) {
  const Mesh m = KernelTestMesh();
  std::vector<double> Gf(m.size()), Hf(m.size()), Gr(m.size()), Hr(m.size());
  const double ls = LogScaleOf(m);
  for (KernelPath path : {KernelPath::kFast, KernelPath::kAngleSeries}) {
    SCOPED_TRACE(static_cast<int>(path));
    double worst = 0.0, worst_h = 0.0;
    for (int l = 0; l < m.size(); l += 7) {
      KernelRow(m, l, 0, m.size(), ls, Gf.data(), Hf.data(), path);
      KernelRow(m, l, 0, m.size(), ls, Gr.data(), Hr.data(), KernelPath::kReference);
      for (int k = 0; k < m.size(); ++k) {
        worst = std::max(
            {worst, std::abs(Gf[k] - Gr[k]) / m.elements[k].Length(), std::abs(Hf[k] - Hr[k])});
        worst_h = std::max(worst_h, std::abs(Hf[k] - Hr[k]));
      }
      // A sub-range (the block path) must give the same values.
      const int b = m.boundaries[1].first, e = b + m.boundaries[1].count;
      KernelRow(m, l, b, e, ls, Gf.data(), Hf.data(), path);
      for (int k = b; k < e; ++k) EXPECT_NEAR(Gf[k - b], Gr[k], 1e-14);
    }
    // Both closed forms cancel ~ eps * distance / length for far elements (d/L ~ 1000 here).
    EXPECT_LT(worst, 1e-11);
    // The angles (H) need no such allowance: the series and atan2 agree to round-off.
    EXPECT_LT(worst_h, 1e-15);
  }
}

// The fast step's rows (element_table.h) must be KernelRow(kAngleSeries)'s numbers to the bit,
// so that its exact blocks did not move when they were moved onto the tables: every row, on the
// whole mesh, on one boundary, and on ranges that cut a boundary (an end not chained to the
// next element's) or hold no self pair.
TEST(Solver, TableRowsGiveTheAngleSeriesKernelRowsBitForBit) {
  const Mesh m = KernelTestMesh();
  const double ls = LogScaleOf(m);
  const int n = m.size(), c0 = m.boundaries[1].first, c1 = c0 + m.boundaries[1].count;
  ElementTable whole, circle;
  whole.Assign(m, 0, n, ls);
  circle.Assign(m, c0, c1, ls);
  const std::vector<std::pair<int, int>> ranges = {{0, n},           {c0, c1},    {c0 - 5, c0 + 7},
                                                   {c0 + 3, c1 - 4}, {c1 - 2, n}, {n - 1, n}};
  std::vector<double> Gk(n), Hk(n), Gt(n), Ht(n);
  long compared = 0, differ = 0;
  for (int l = 0; l < n; ++l) {
    for (const auto& [m0, m1] : ranges) {
      KernelRow(m, l, m0, m1, ls, Gk.data(), Hk.data(), KernelPath::kAngleSeries);
      SeriesRow(whole, whole.mx[l], whole.my[l], l, m0, m1, Gt.data(), Ht.data());
      for (int k = 0; k < m1 - m0; ++k) {
        differ += Gk[k] != Gt[k] || Hk[k] != Ht[k];
        ++compared;
      }
    }
    // A table of one boundary, its index shifted; rows from elsewhere have no self pair.
    KernelRow(m, l, c0, c1, ls, Gk.data(), Hk.data(), KernelPath::kAngleSeries);
    const int self = l >= c0 && l < c1 ? l - c0 : -1;
    SeriesRow(circle, whole.mx[l], whole.my[l], self, 0, c1 - c0, Gt.data(), Ht.data());
    for (int k = 0; k < c1 - c0; ++k) {
      differ += Gk[k] != Gt[k] || Hk[k] != Ht[k];
      ++compared;
    }
  }
  EXPECT_GT(compared, 100000);
  EXPECT_EQ(differ, 0) << "of " << compared << " pairs";
}

}  // namespace
}  // namespace efish::bem
