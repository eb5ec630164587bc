// Observed orders of convergence from (h, error) pairs.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace efish {

/// A refinement study: mesh sizes h (any consistent measure, e.g. 1/n) and errors.
class ConvergenceStudy {
 public:
  /// Adds one refinement level; h > 0 and error >= 0 (finite), else InternalError.
  void Add(double h, double error);

  std::size_t size() const { return h_.size(); }
  const std::vector<double>& h() const { return h_; }
  const std::vector<double>& errors() const { return e_; }

  /// p_i = log(e_i / e_{i+1}) / log(h_i / h_{i+1}) between consecutive levels (in insertion order).
  std::vector<double> PairwiseOrders() const;

  /// Least-squares slope of log(e) against log(h) over levels [first, size).
  double FittedOrder(std::size_t first = 0) const;

 private:
  std::vector<double> h_, e_;
};

}  // namespace efish
