#include "efish/control/cpg.h"

#include <cmath>
#include <numbers>

#include "efish/core/error.h"

namespace efish::control {

void CpgOptions::Validate() const {
  if (joints < 1) throw InputError("cpg: joints must be >= 1");
  if (!(rate > 0)) throw InputError("cpg: cpg_rate must be positive");
  if (!(coupling >= 0)) throw InputError("cpg: coupling must be >= 0");
}

Cpg::Cpg(CpgOptions options, GaitCommand initial) : options_(options) {
  options_.Validate();
  Reset(initial);
}

void Cpg::Reset(const GaitCommand& command) {
  const int n = options_.joints;
  command_ = command;
  nu_f_ = command.frequency_hz;
  lag_f_ = 2 * std::numbers::pi * command.wave_number / n;
  theta_.resize(n);
  for (int i = 0; i < n; ++i) theta_(i) = -lag_f_ * i;
  r_ = dr_ = x_ = dx_ = Eigen::VectorXd::Zero(n);
  t_ = 0.0;
  for (Eigen::VectorXd* v : {&y_, &d_, &k1_, &k2_, &k3_, &k4_, &tmp_}) v->setZero(5 * n + 2);
}

void Cpg::Pack(Eigen::VectorXd& y) const {
  const int n = options_.joints;
  y.segment(0, n) = theta_;
  y.segment(n, n) = r_;
  y.segment(2 * n, n) = dr_;
  y.segment(3 * n, n) = x_;
  y.segment(4 * n, n) = dx_;
  y(5 * n) = nu_f_;
  y(5 * n + 1) = lag_f_;
}

void Cpg::Unpack(const Eigen::VectorXd& y) {
  const int n = options_.joints;
  theta_ = y.segment(0, n);
  r_ = y.segment(n, n);
  dr_ = y.segment(2 * n, n);
  x_ = y.segment(3 * n, n);
  dx_ = y.segment(4 * n, n);
  nu_f_ = y(5 * n);
  lag_f_ = y(5 * n + 1);
}

void Cpg::Derivative(const Eigen::VectorXd& y, Eigen::VectorXd& d) const {
  const int n = options_.joints;
  const auto theta = y.segment(0, n), r = y.segment(n, n), dr = y.segment(2 * n, n);
  const auto x = y.segment(3 * n, n), dx = y.segment(4 * n, n);
  const double nu = y(5 * n), lag = y(5 * n + 1);
  const double a = options_.rate, b = options_.rate, w = options_.coupling;
  const double R = command_.amplitude_rad, X = -command_.curvature_rad;
  for (int i = 0; i < n; ++i) {
    double dtheta = 2 * std::numbers::pi * nu;
    // phi_{i,i+1} = -lag, phi_{i,i-1} = +lag; the coupling term is sin(theta_j - theta_i - phi_ij).
    if (i + 1 < n) dtheta += w * r(i + 1) * std::sin(theta(i + 1) - theta(i) + lag);
    if (i > 0) dtheta += w * r(i - 1) * std::sin(theta(i - 1) - theta(i) - lag);
    d(i) = dtheta;
    d(n + i) = dr(i);
    d(2 * n + i) = a * (a / 4 * (R - r(i)) - dr(i));
    d(3 * n + i) = dx(i);
    d(4 * n + i) = b * (b / 4 * (X - x(i)) - dx(i));
  }
  d(5 * n) = options_.rate * (command_.frequency_hz - nu);
  d(5 * n + 1) = options_.rate * (2 * std::numbers::pi * command_.wave_number / n - lag);
}

void Cpg::Step(double h) {
  Pack(y_);
  Derivative(y_, k1_);
  tmp_ = y_ + 0.5 * h * k1_;
  Derivative(tmp_, k2_);
  tmp_ = y_ + 0.5 * h * k2_;
  Derivative(tmp_, k3_);
  tmp_ = y_ + h * k3_;
  Derivative(tmp_, k4_);
  tmp_ = y_ + h / 6 * (k1_ + 2 * k2_ + 2 * k3_ + k4_);
  Unpack(tmp_);
  t_ += h;
}

void Cpg::SetPoints(Eigen::VectorXd& qd, Eigen::VectorXd& qd_dot) const {
  Pack(y_);
  Derivative(y_, d_);
  const Eigen::VectorXd& d = d_;
  const int n = options_.joints;
  qd.resize(n);
  qd_dot.resize(n);
  for (int i = 0; i < n; ++i) {
    qd(i) = x_(i) + r_(i) * std::cos(theta_(i));
    qd_dot(i) = dx_(i) + dr_(i) * std::cos(theta_(i)) - r_(i) * std::sin(theta_(i)) * d(i);
  }
}

}  // namespace efish::control
