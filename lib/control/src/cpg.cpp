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

void Cpg::Step(double h, StageSetPoints& stages) {
  Pack(y_);
  Derivative(y_, k1_);
  SetPointsOf(y_, k1_, stages[0].q, stages[0].q_dot);
  tmp_ = y_ + 0.5 * h * k1_;
  Derivative(tmp_, k2_);
  SetPointsOf(tmp_, k2_, stages[1].q, stages[1].q_dot);
  tmp_ = y_ + 0.5 * h * k2_;
  Derivative(tmp_, k3_);
  SetPointsOf(tmp_, k3_, stages[2].q, stages[2].q_dot);
  tmp_ = y_ + h * k3_;
  Derivative(tmp_, k4_);
  SetPointsOf(tmp_, k4_, stages[3].q, stages[3].q_dot);
  tmp_ = y_ + h / 6 * (k1_ + 2 * k2_ + 2 * k3_ + k4_);
  Unpack(tmp_);
  t_ += h;
}

void Cpg::SetPointsOf(const Eigen::VectorXd& y, const Eigen::VectorXd& dy, Eigen::VectorXd& q,
                      Eigen::VectorXd& q_dot) const {
  // q_d,i = x_i + r_i cos(theta_i); its derivative dx_i + dr_i cos(theta_i) - r_i sin(theta_i)
  // dtheta_i/dt.
  const int n = options_.joints;
  q.resize(n);
  q_dot.resize(n);
  for (int i = 0; i < n; ++i) {
    const double theta = y(i), r = y(n + i), dr = y(2 * n + i), x = y(3 * n + i), dx = y(4 * n + i);
    q(i) = x + r * std::cos(theta);
    q_dot(i) = dx + dr * std::cos(theta) - r * std::sin(theta) * dy(i);
  }
}

void Cpg::SetPoints(Eigen::VectorXd& qd, Eigen::VectorXd& qd_dot) const {
  Pack(y_);
  Derivative(y_, d_);
  SetPointsOf(y_, d_, qd, qd_dot);
}

}  // namespace efish::control
