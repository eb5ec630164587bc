#include "efish/validation/bem_convergence.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>

#include "efish/bem/quadratic.h"
#include "efish/bem/solver.h"
#include "efish/core/convergence.h"
#include "efish/validation/robot_mms.h"

namespace efish::validation {

namespace {

using bem::Bc;
using bem::BoundaryKind;
using bem::ElementBc;

constexpr double kE0 = 1.0;  // applied field [V/m]
constexpr double kA = 0.05;  // cylinder radius [m]
constexpr double kB = 0.2;   // tank / outer radius [m]

double Angle(const Vec2& x, const Vec2& c = Vec2::Zero()) {
  return std::atan2(x.y() - c.y(), x.x() - c.x());
}

// One analytic case: geometry + exact boundary data, solvable with both element types.
struct CircleSpec {
  Vec2 center;
  double radius;
  double relative_n;  // elements relative to the main circle
  bool outer;
  BoundaryKind kind;
  double ratio;
  std::function<ElementBc(const Vec2&)> bc;
  std::function<double(double theta)> exact_phi;  // null = not compared
  std::function<double(double theta)> exact_q;
};
struct Case {
  std::string name, description;
  std::vector<CircleSpec> circles;
  bem::IncidentField incident;
  double scale_phi = kE0 * kA, scale_q = kE0;
  int current_electrode = -1;  // compare this electrode's current
  double exact_current = 0.0;  // with gamma = eta = 1
};

struct Errors {
  double phi = 0, q = 0, current = 0;
};

Errors SolveConstant(const Case& c, int n) {
  bem::Mesh mesh;
  for (const auto& s : c.circles) {
    const int ns = std::max(3, static_cast<int>(std::lround(n * s.relative_n)));
    bem::AddCircle(mesh, s.center, s.radius, ns, s.outer, s.bc, "circle", s.kind, s.ratio);
  }
  bem::SolveOptions opt;
  opt.incident = c.incident;
  const bem::Solution sol = bem::SolveDense(mesh, opt);
  Errors err;
  for (int m = 0; m < mesh.size(); ++m) {
    const auto& e = mesh.elements[m];
    const auto& s = c.circles[e.boundary];
    const double t = Angle(e.Midpoint(), s.center);
    if (s.exact_phi)
      err.phi = std::max(err.phi, std::abs(sol.phi(m) - s.exact_phi(t)) / c.scale_phi);
    if (s.exact_q) err.q = std::max(err.q, std::abs(sol.q(m) - s.exact_q(t)) / c.scale_q);
  }
  if (c.current_electrode >= 0) {
    const auto I = bem::ElectrodeCurrents(mesh, sol, 1.0, 1.0);
    err.current = std::abs(I[c.current_electrode] - c.exact_current) / std::abs(c.exact_current);
  }
  return err;
}

Errors SolveQuadratic(const Case& c, int n) {
  std::vector<bem::quadratic::Circle> circles;
  for (const auto& s : c.circles) {
    bem::quadratic::Circle q;
    q.name = "circle";
    q.center = s.center;
    q.radius = s.radius;
    q.elements = std::max(2, static_cast<int>(std::lround(n * s.relative_n)));
    q.outer = s.outer;
    q.kind = s.kind;
    q.conductivity_ratio = s.ratio;
    q.bc = s.bc;
    circles.push_back(q);
  }
  const auto res = bem::quadratic::Solve(circles, c.incident);
  Errors err;
  for (std::size_t j = 0; j < res.nodes.size(); ++j) {
    const auto& s = c.circles[res.nodes[j].circle];
    const double t = Angle(res.nodes[j].x, s.center);
    const auto i = static_cast<Eigen::Index>(j);
    if (s.exact_phi)
      err.phi = std::max(err.phi, std::abs(res.phi(i) - s.exact_phi(t)) / c.scale_phi);
    if (s.exact_q) err.q = std::max(err.q, std::abs(res.q(i) - s.exact_q(t)) / c.scale_q);
  }
  if (c.current_electrode >= 0) {
    err.current = std::abs(res.Current(c.current_electrode, 1.0, 1.0) - c.exact_current) /
                  std::abs(c.exact_current);
  }
  return err;
}

ElementBc Neumann(double g) {
  return {Bc::kNeumann, g, -1};
}
ElementBc Dirichlet(double v, int electrode) {
  return {Bc::kDirichlet, v, electrode};
}

std::vector<Case> AnalyticCases() {
  std::vector<Case> cases;
  const auto uniform = [](const Vec2& x) { return -kE0 * x.x(); };
  // Unbounded cylinder in a uniform field: outside phi = -E0 r cos t + E0 b2 a^2 cos t / r.
  auto cylinder = [&](const std::string& name, const std::string& what, BoundaryKind kind,
                      double k) {
    const double b2 = kind == BoundaryKind::kFloating ? 1.0
                      : kind == BoundaryKind::kMixed  ? -1.0
                                                      : (k - 1) / (k + 1);
    Case c{name, what, {}, uniform};
    CircleSpec s{Vec2::Zero(), kA, 1.0, false, kind, k, [](const Vec2&) { return Neumann(0.0); },
                 {},           {}};
    if (kind != BoundaryKind::kFloating)
      s.exact_phi = [b2](double t) { return -kE0 * kA * (1 - b2) * std::cos(t); };
    if (kind != BoundaryKind::kMixed)
      s.exact_q = [b2](double t) { return kE0 * (1 + b2) * std::cos(t); };
    c.circles.push_back(s);
    return c;
  };
  cases.push_back(cylinder("cylinder_insulating_unbounded",
                           "insulating cylinder (a = 5 cm) in a uniform field, unbounded water",
                           BoundaryKind::kMixed, 0.0));
  cases.push_back(cylinder("cylinder_conducting_unbounded",
                           "perfectly conducting (floating) cylinder in a uniform field, unbounded",
                           BoundaryKind::kFloating, 0.0));
  cases.push_back(cylinder("cylinder_conductive_unbounded",
                           "cylinder of conductivity 5x the water's in a uniform field, unbounded",
                           BoundaryKind::kTransmission, 5.0));
  // Cylinder centred in a circular tank (r = b) with Neumann data dphi/dr = -E0 cos t on r = b:
  // phi = A (r - b2 a^2 / r) cos t, A = -E0 / (1 + b2 a^2 / b^2).
  auto in_tank = [&](const std::string& name, const std::string& what, bool conducting) {
    const double b2 = conducting ? 1.0 : -1.0;
    const double A = -kE0 / (1 + b2 * kA * kA / (kB * kB));
    Case c{name, what, {}, {}};
    CircleSpec tank{Vec2::Zero(),
                    kB,
                    2.0,
                    true,
                    BoundaryKind::kMixed,
                    1.0,
                    [](const Vec2& x) { return Neumann(-kE0 * std::cos(Angle(x))); },
                    [=](double t) { return A * (kB - b2 * kA * kA / kB) * std::cos(t); },
                    {}};
    CircleSpec cyl{Vec2::Zero(),
                   kA,
                   1.0,
                   false,
                   conducting ? BoundaryKind::kFloating : BoundaryKind::kMixed,
                   1.0,
                   [](const Vec2&) { return Neumann(0.0); },
                   {},
                   {}};
    if (conducting) {
      cyl.exact_q = [=](double t) { return -A * (1 + b2) * std::cos(t); };  // n = -r
    } else {
      cyl.exact_phi = [=](double t) { return A * (kA - b2 * kA) * std::cos(t); };
    }
    c.circles = {tank, cyl};
    return c;
  };
  cases.push_back(in_tank("cylinder_insulating_in_tank",
                          "insulating cylinder (a = 5 cm) centred in a circular tank (b = 20 cm), "
                          "Neumann data of a uniform field on the tank",
                          false));
  cases.push_back(
      in_tank("cylinder_conducting_in_tank",
              "conducting cylinder centred in a circular tank, Neumann data on the tank", true));
  {  // Annulus a < r < b: phi(a) = 0, phi(b) = 1.
    Case c{"annulus", "annulus a = 5 cm < r < b = 20 cm, phi(a) = 0 V, phi(b) = 1 V", {}, {}};
    const double lg = std::log(kB / kA);
    CircleSpec outer{Vec2::Zero(),
                     kB,
                     2.0,
                     true,
                     BoundaryKind::kMixed,
                     1.0,
                     [](const Vec2&) { return Dirichlet(1.0, 1); },
                     {},
                     [=](double) { return 1.0 / (kB * lg); }};
    CircleSpec inner{Vec2::Zero(),
                     kA,
                     1.0,
                     false,
                     BoundaryKind::kMixed,
                     1.0,
                     [](const Vec2&) { return Dirichlet(0.0, 0); },
                     {},
                     [=](double) { return -1.0 / (kA * lg); }};
    c.circles = {outer, inner};
    c.scale_q = 1.0 / (kA * lg);
    c.current_electrode = 0;
    c.exact_current = 2 * kPi / lg;
    cases.push_back(c);
  }
  {  // Two cylinders (a, centre distance d) at -V/2 and +V/2, unbounded water.
    const double d = 0.25, V = 1.0;
    Case c{"two_cylinders",
           "two cylindrical electrodes (a = 5 cm, d = 25 cm) at -0.5 V and +0.5 V, "
           "unbounded water",
           {},
           {}};
    CircleSpec left{Vec2(-d / 2, 0),
                    kA,
                    1.0,
                    false,
                    BoundaryKind::kMixed,
                    1.0,
                    [](const Vec2&) { return Dirichlet(-0.5, 0); },
                    {},
                    {}};
    CircleSpec right{Vec2(d / 2, 0),
                     kA,
                     1.0,
                     false,
                     BoundaryKind::kMixed,
                     1.0,
                     [](const Vec2&) { return Dirichlet(0.5, 1); },
                     {},
                     {}};
    c.circles = {left, right};
    c.current_electrode = 0;
    c.exact_current = kPi * V / std::acosh(d / (2 * kA));
    cases.push_back(c);
  }
  return cases;
}

// Fits the order on the quantity with the largest error at the finest level; a case whose
// errors all stay below kRoundOff is exact to round-off (a single circle makes the double layer
// rank one, so quadratic nodal values of cos(theta) data come out exact) and gets no order.
constexpr double kRoundOff = 1e-8;

}  // namespace

void FinishStudy(CaseStudy& s, const std::vector<double>& h,
                 const std::vector<std::string>& eligible) {
  const std::vector<double>* e = nullptr;
  if (s.order_quantity == "potential") e = &s.error_potential;  // preset by the case
  auto allowed = [&](const std::string& name) {
    return eligible.empty() || std::find(eligible.begin(), eligible.end(), name) != eligible.end();
  };
  if (!e)
    for (auto [v, name] : {std::pair{&s.error_potential, "potential"},
                           {&s.error_flux, "flux"},
                           {&s.error_current, "current"}}) {
      if (!v->empty() && allowed(name) && (!e || v->back() > e->back())) {
        e = v;
        s.order_quantity = name;
      }
    }
  if (*std::max_element(e->begin(), e->end()) < kRoundOff) {
    s.exact = true;
    s.order_fitted = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  ConvergenceStudy study;
  for (std::size_t i = 0; i < h.size(); ++i) study.Add(h[i], std::max((*e)[i], 1e-300));
  s.orders_pairwise = study.PairwiseOrders();
  s.order_fitted = study.FittedOrder(h.size() >= 3 ? h.size() - 3 : 0);
}

std::vector<CaseStudy> RunBemConvergence(const BemConvergenceOptions& options) {
  std::vector<CaseStudy> out;
  for (const Case& c : AnalyticCases()) {
    for (ElementType type : {ElementType::kConstant, ElementType::kQuadratic}) {
      CaseStudy s;
      s.name = c.name;
      s.description = c.description;
      s.element = type;
      s.expected_order = type == ElementType::kConstant ? 2.0 : 3.0;
      const auto& levels =
          type == ElementType::kConstant ? options.levels_constant : options.levels_quadratic;
      std::vector<double> h;
      bool has_phi = false, has_q = false;
      for (const auto& cs : c.circles) {
        has_phi |= static_cast<bool>(cs.exact_phi);
        has_q |= static_cast<bool>(cs.exact_q);
      }
      for (int n : levels) {
        const Errors e =
            type == ElementType::kConstant ? SolveConstant(c, n) : SolveQuadratic(c, n);
        s.n.push_back(n);
        h.push_back(1.0 / n);
        if (has_phi) s.error_potential.push_back(e.phi);
        if (has_q) s.error_flux.push_back(e.q);
        if (c.current_electrode >= 0) s.error_current.push_back(e.current);
      }
      FinishStudy(s, h);
      out.push_back(std::move(s));
    }
  }
  if (options.include_robot) {
    CaseStudy s = RobotManufacturedStudy(options.levels_robot);
    std::vector<double> h;
    for (int n : s.n) h.push_back(1.0 / n);
    FinishStudy(s, h);
    out.push_back(std::move(s));
  }
  return out;
}

nlohmann::json ToJson(const std::vector<CaseStudy>& cases) {
  nlohmann::json j;
  j["cases"] = nlohmann::json::array();
  for (const auto& c : cases) {
    nlohmann::json k;
    k["name"] = c.name;
    k["description"] = c.description;
    k["element"] = c.element == ElementType::kConstant ? "constant" : "quadratic";
    k["n"] = c.n;
    auto list = [](const std::vector<double>& v) {
      return v.empty() ? nlohmann::json(nullptr) : nlohmann::json(v);
    };
    k["error_potential"] = list(c.error_potential);
    k["error_flux"] = list(c.error_flux);
    k["error_current"] = list(c.error_current);
    k["order_quantity"] = c.order_quantity;
    k["order_fitted"] = c.exact ? nlohmann::json(nullptr) : nlohmann::json(c.order_fitted);
    k["exact_to_roundoff"] = c.exact;
    k["passed"] = c.Passed();
    k["orders_pairwise"] = c.orders_pairwise;
    k["expected_order"] = c.expected_order;
    j["cases"].push_back(k);
  }
  return j;
}

std::string ToMarkdown(const std::vector<CaseStudy>& cases, const std::string& title,
                       const std::string& levels, const std::string& note) {
  std::ostringstream os;
  os << "# " << title << "\n\n"
     << "Errors are relative: potential / (E0 a) or / V, flux / E0 or / its scale, current / "
        "|exact|.\n"
     << levels << ". Orders are fitted by least\n"
     << "squares over the three finest levels, on the quantity with the largest error. Expected:\n"
     << "constant elements 2, quadratic 3 (pass: observed > expected - 0.1). A case whose errors "
        "all\n"
     << "stay below 1e-8 is exact to round-off (no order).\n\n"
     << (note.empty() ? "" : note + "\n\n")
     << "| case | element | fitted on | observed order | expected | pass "
        "|\n|---|---|---|---|---|---|\n";
  for (const auto& c : cases) {
    os << "| " << c.name << " | "
       << (c.element == ElementType::kConstant ? "constant" : "quadratic") << " | "
       << c.order_quantity << " | ";
    if (c.exact) {
      os << "exact to round-off";
    } else {
      os << std::fixed << std::setprecision(2) << c.order_fitted;
    }
    os << " | " << std::fixed << std::setprecision(1) << c.expected_order << " | "
       << (c.Passed() ? "yes" : "NO") << " |\n";
  }
  os << "\n";
  for (const auto& c : cases) {
    os << "## " << c.name << " ("
       << (c.element == ElementType::kConstant ? "constant" : "quadratic") << ")\n\n"
       << c.description << "\n\n| n | potential | flux | current |\n|---|---|---|---|\n";
    os << std::scientific << std::setprecision(3);
    for (std::size_t i = 0; i < c.n.size(); ++i) {
      auto cell = [&](const std::vector<double>& v) {
        std::ostringstream s;
        if (v.empty()) {
          s << "-";
        } else {
          s << std::scientific << std::setprecision(3) << v[i];
        }
        return s.str();
      };
      os << "| " << c.n[i] << " | " << cell(c.error_potential) << " | " << cell(c.error_flux)
         << " | " << cell(c.error_current) << " |\n";
    }
    os << std::defaultfloat << "\nPairwise orders (" << c.order_quantity << "):";
    for (double p : c.orders_pairwise) os << " " << std::fixed << std::setprecision(2) << p;
    os << std::defaultfloat << "\n\n";
  }
  return os.str();
}

}  // namespace efish::validation
