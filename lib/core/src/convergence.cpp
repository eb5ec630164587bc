#include "efish/core/convergence.h"

#include <cmath>

#include "efish/core/error.h"

namespace efish {

void ConvergenceStudy::Add(double h, double error) {
  if (!(h > 0.0) || !std::isfinite(h) || !(error >= 0.0) || !std::isfinite(error)) {
    throw InternalError("ConvergenceStudy::Add: need h > 0 and a finite error >= 0");
  }
  h_.push_back(h);
  e_.push_back(error);
}

std::vector<double> ConvergenceStudy::PairwiseOrders() const {
  std::vector<double> p;
  for (std::size_t i = 0; i + 1 < h_.size(); ++i) {
    p.push_back(std::log(e_[i] / e_[i + 1]) / std::log(h_[i] / h_[i + 1]));
  }
  return p;
}

double ConvergenceStudy::FittedOrder(std::size_t first) const {
  const std::size_t n = h_.size() - first;
  if (first >= h_.size() || n < 2) throw InternalError("ConvergenceStudy: need two levels to fit");
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = first; i < h_.size(); ++i) {
    const double x = std::log(h_[i]), y = std::log(e_[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace efish
