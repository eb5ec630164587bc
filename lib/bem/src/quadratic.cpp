#include "efish/bem/quadratic.h"

#include <Eigen/LU>
#include <array>
#include <cmath>
#include <limits>

#include "efish/core/error.h"

namespace efish::bem::quadratic {

namespace {

constexpr double kInv2Pi = 0.5 / kPi;

// 10-point Gauss-Legendre on [-1, 1].
constexpr std::array<double, 10> kGx = {
    -0.9739065285171717, -0.8650633666889845, -0.6794095682990244, -0.4333953941292472,
    -0.1488743389816312, 0.1488743389816312,  0.4333953941292472,  0.6794095682990244,
    0.8650633666889845,  0.9739065285171717};
constexpr std::array<double, 10> kGw = {0.0666713443086881, 0.1494513491505806, 0.2190863625159820,
                                        0.2692667193099963, 0.2955242247147529, 0.2955242247147529,
                                        0.2692667193099963, 0.2190863625159820, 0.1494513491505806,
                                        0.0666713443086881};

std::array<double, 3> Shape(double xi) {
  return {0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)};
}

// int_{-1}^{1} xi^j ln|xi - xi0| d(xi), j = 0, 1, 2.
std::array<double, 3> LogMoments(double xi0) {
  // With t = xi - xi0: int (t + xi0)^j ln|t| dt over [-1 - xi0, 1 - xi0].
  auto F = [](int k, double t) {  // primitive of t^k ln|t|
    if (t == 0.0) return 0.0;
    const double p = std::pow(t, k + 1) / (k + 1);
    return p * (std::log(std::abs(t)) - 1.0 / (k + 1));
  };
  const double lo = -1.0 - xi0, hi = 1.0 - xi0;
  auto I = [&](int k) { return F(k, hi) - F(k, lo); };
  return {I(0), I(1) + xi0 * I(0), I(2) + 2 * xi0 * I(1) + xi0 * xi0 * I(0)};
}

struct Geometry {
  Vec2 c;
  double R, theta0, dtheta;  // element: theta = theta0 + (xi + 1) / 2 * dtheta
  double sign_n;             // n = sign_n * radial unit vector (out of the water)
  Vec2 Point(double xi) const {
    const double t = theta0 + 0.5 * (xi + 1.0) * dtheta;
    return c + R * Vec2(std::cos(t), std::sin(t));
  }
  Vec2 Normal(double xi) const {
    const double t = theta0 + 0.5 * (xi + 1.0) * dtheta;
    return sign_n * Vec2(std::cos(t), std::sin(t));
  }
  double Jacobian() const { return 0.5 * R * std::abs(dtheta); }
};

// Integrals of N_k G and N_k dG/dn over one element seen from x. xi0 = the parameter of x on
// the element when x is one of its nodes, NaN otherwise.
void ElementIntegrals(const Geometry& g, const Vec2& x, double xi0, double log_scale,
                      std::array<double, 3>& Gk, std::array<double, 3>& Hk) {
  Gk = {0, 0, 0};
  Hk = {0, 0, 0};
  const double J = g.Jacobian();
  const double chord = (g.Point(1.0) - g.Point(-1.0)).norm();
  const bool singular = !std::isnan(xi0);
  int sub = 1;
  if (!singular) {
    double dist = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 8; ++i) dist = std::min(dist, (g.Point(-1.0 + 0.25 * i) - x).norm());
    sub = std::clamp(static_cast<int>(std::ceil(4.0 * chord / dist)), 1, 64);
  } else {
    sub = 4;
  }
  for (int s = 0; s < sub; ++s) {
    const double a = -1.0 + 2.0 * s / sub, b = -1.0 + 2.0 * (s + 1) / sub;
    for (std::size_t k = 0; k < kGx.size(); ++k) {
      const double xi = 0.5 * (a + b) + 0.5 * (b - a) * kGx[k];
      const double w = 0.5 * (b - a) * kGw[k] * J;
      const Vec2 r = g.Point(xi) - x;
      const double r2 = r.squaredNorm();
      const auto N = Shape(xi);
      double lnr = 0.5 * std::log(r2);
      // Singular: integrate ln(r / |xi - xi0|) here, the ln|xi - xi0| part analytically below.
      if (singular) lnr -= std::log(std::abs(xi - xi0));
      const double gker = kInv2Pi * (log_scale - lnr);
      const double hker = -kInv2Pi * r.dot(g.Normal(xi)) / r2;
      for (int j = 0; j < 3; ++j) {
        Gk[j] += w * N[j] * gker;
        Hk[j] += w * N[j] * hker;
      }
    }
  }
  if (singular) {
    // N_j are quadratics in xi: combine the analytic moments of xi^p ln|xi - xi0|.
    const auto M = LogMoments(xi0);
    const std::array<std::array<double, 3>, 3> coef = {{{0.0, -0.5, 0.5},   // N1 = (xi^2 - xi)/2
                                                        {1.0, 0.0, -1.0},   // N2 = 1 - xi^2
                                                        {0.0, 0.5, 0.5}}};  // N3 = (xi^2 + xi)/2
    for (int j = 0; j < 3; ++j) {
      const double integral = coef[j][0] * M[0] + coef[j][1] * M[1] + coef[j][2] * M[2];
      Gk[j] -= kInv2Pi * J * integral;
    }
  }
}

}  // namespace

double Result::Current(int id, double conductivity, double eta) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].bc.electrode == id) sum += nodes[i].weight * q(static_cast<Eigen::Index>(i));
  }
  return -conductivity * eta * sum;
}

Result Solve(const std::vector<Circle>& circles, const IncidentField& incident) {
  if (circles.empty()) throw InputError("quadratic BEM: no boundary");
  // Nodes and element geometry.
  struct Elem {
    Geometry g;
    int circle;
    std::array<int, 3> node;
  };
  std::vector<Node> nodes;
  std::vector<Elem> elems;
  std::vector<int> first_node;
  bool bounded = false, dirichlet = false;
  double diameter = 0.0;
  for (std::size_t ci = 0; ci < circles.size(); ++ci) {
    const Circle& c = circles[ci];
    if (c.elements < 2 || !(c.radius > 0)) throw InputError(c.name + ": bad circle");
    bounded |= c.outer;
    diameter = std::max(diameter, 2 * c.radius);
    const double sign = c.outer ? 1.0 : -1.0;  // water on the left
    const int nn = 2 * c.elements, base = static_cast<int>(nodes.size());
    first_node.push_back(base);
    const double dtheta = sign * 2.0 * kPi / c.elements;
    for (int e = 0; e < c.elements; ++e) {
      Geometry g{c.center, c.radius, e * dtheta, dtheta, c.outer ? 1.0 : -1.0};
      elems.push_back(
          {g, static_cast<int>(ci), {base + 2 * e, base + 2 * e + 1, base + (2 * e + 2) % nn}});
    }
    for (int j = 0; j < nn; ++j) {
      const double t = j * 0.5 * dtheta;
      const Vec2 x = c.center + c.radius * Vec2(std::cos(t), std::sin(t));
      const ElementBc bc = c.kind == BoundaryKind::kMixed ? c.bc(x) : ElementBc{};
      dirichlet |= c.kind == BoundaryKind::kMixed && bc.type == Bc::kDirichlet;
      const double J = 0.5 * c.radius * std::abs(dtheta);
      nodes.push_back({x, static_cast<int>(ci), bc, (j % 2 ? 4.0 / 3.0 : 2.0 / 3.0) * J});
    }
  }
  for (const auto& a : circles) {
    for (const auto& b : circles)
      diameter = std::max(diameter, (a.center - b.center).norm() + a.radius + b.radius);
  }
  const double log_scale = std::log(diameter);
  const int nn = static_cast<int>(nodes.size());

  // Layout, as for constant elements.
  std::vector<int> primary(nn), trans(nn, -1), floating(circles.size(), -1);
  int idx = 0;
  for (std::size_t ci = 0; ci < circles.size(); ++ci) {
    for (int j = first_node[ci]; j < first_node[ci] + 2 * circles[ci].elements; ++j) {
      primary[j] = idx++;
      if (circles[ci].kind == BoundaryKind::kTransmission) trans[j] = idx++;
    }
    if (circles[ci].kind == BoundaryKind::kFloating) floating[ci] = idx++;
  }
  int constant = -1;
  bool gauge = false;
  if (bounded && !dirichlet) {
    constant = idx++;
    gauge = true;
  } else if (!bounded && dirichlet) {
    constant = idx++;
  }
  if (incident && bounded) throw InputError("an incident field needs unbounded water");
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(idx, idx);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(idx);

  for (int i = 0; i < nn; ++i) {
    const int row = primary[i], row_in = trans[i];
    const Circle& ci = circles[nodes[i].circle];
    // Jump terms (smooth boundary: 1/2).
    auto add_phi = [&](int r, int node, double coef) {
      const Circle& cm = circles[nodes[node].circle];
      switch (cm.kind) {
        case BoundaryKind::kMixed:
          if (nodes[node].bc.type == Bc::kDirichlet) {
            rhs(r) -= coef * nodes[node].bc.value;
          } else {
            A(r, primary[node]) += coef;
          }
          break;
        case BoundaryKind::kFloating:
          A(r, floating[nodes[node].circle]) += coef;
          break;
        case BoundaryKind::kTransmission:
          A(r, primary[node]) += coef;
          break;
      }
    };
    auto add_q = [&](int r, int node, double coef) {  // coef multiplies q
      const Circle& cm = circles[nodes[node].circle];
      switch (cm.kind) {
        case BoundaryKind::kMixed:
          if (nodes[node].bc.type == Bc::kDirichlet) {
            A(r, primary[node]) += coef;
          } else {
            rhs(r) -= coef * nodes[node].bc.value;
          }
          break;
        case BoundaryKind::kFloating:
          A(r, primary[node]) += coef;
          break;
        case BoundaryKind::kTransmission:
          A(r, trans[node]) += coef;
          break;
      }
    };
    add_phi(row, i, 0.5);
    if (row_in >= 0) add_phi(row_in, i, 0.5);
    for (const Elem& e : elems) {
      double xi0 = std::numeric_limits<double>::quiet_NaN();
      for (int k = 0; k < 3; ++k) {
        if (e.node[k] == i) xi0 = -1.0 + k;
      }
      std::array<double, 3> Gk, Hk;
      ElementIntegrals(e.g, nodes[i].x, xi0, log_scale, Gk, Hk);
      for (int k = 0; k < 3; ++k) {
        add_phi(row, e.node[k], Hk[k]);
        add_q(row, e.node[k], -Gk[k]);
        if (row_in >= 0 && e.circle == nodes[i].circle) {
          add_phi(row_in, e.node[k], -Hk[k]);
          add_q(row_in, e.node[k], Gk[k] / ci.conductivity_ratio);
        }
      }
    }
    if (constant >= 0) A(row, constant) -= 1.0;
    if (incident) rhs(row) += incident(nodes[i].x);
  }
  for (int j = 0; j < nn; ++j) {
    const Circle& c = circles[nodes[j].circle];
    const double w = nodes[j].weight;
    if (c.kind == BoundaryKind::kFloating) A(floating[nodes[j].circle], primary[j]) += w;
    if (constant < 0) continue;
    if (gauge) {
      if (c.outer) A(constant, primary[j]) += w;
      continue;
    }
    if (c.kind == BoundaryKind::kTransmission) {
      A(constant, trans[j]) += w;
    } else if (c.kind == BoundaryKind::kFloating || nodes[j].bc.type == Bc::kDirichlet) {
      A(constant, primary[j]) += w;
    } else {
      rhs(constant) -= w * nodes[j].bc.value;
    }
  }

  const Eigen::VectorXd x = A.partialPivLu().solve(rhs);
  Result res;
  res.nodes = nodes;
  res.phi.resize(nn);
  res.q.resize(nn);
  res.floating_potential.assign(circles.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t c = 0; c < circles.size(); ++c) {
    if (floating[c] >= 0) res.floating_potential[c] = x(floating[c]);
  }
  for (int j = 0; j < nn; ++j) {
    const Circle& c = circles[nodes[j].circle];
    const double u = x(primary[j]);
    switch (c.kind) {
      case BoundaryKind::kMixed:
        if (nodes[j].bc.type == Bc::kDirichlet) {
          res.phi(j) = nodes[j].bc.value;
          res.q(j) = u;
        } else {
          res.phi(j) = u;
          res.q(j) = nodes[j].bc.value;
        }
        break;
      case BoundaryKind::kFloating:
        res.phi(j) = res.floating_potential[nodes[j].circle];
        res.q(j) = u;
        break;
      case BoundaryKind::kTransmission:
        res.phi(j) = u;
        res.q(j) = x(trans[j]);
        break;
    }
  }
  res.constant = constant >= 0 ? x(constant) : 0.0;
  return res;
}

}  // namespace efish::bem::quadratic
