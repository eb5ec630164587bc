#include "efish/sim/exploration.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "efish/core/error.h"

namespace efish::sim {

ExplorationMeter::ExplorationMeter(const std::optional<model::Shape>& tank,
                                   const std::vector<model::Shape>& obstacles, double cell_m)
    : tank_(tank), cell_(cell_m) {
  if (!(cell_m > 0)) throw InputError("exploration grid: the cell size must be positive");
  if (!tank_) return;  // unbounded water: no area to cover
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  if (tank_->kind == model::Shape::Kind::kCircle) {
    lo = tank_->center - Vec2::Constant(tank_->radius);
    hi = tank_->center + Vec2::Constant(tank_->radius);
  } else {
    for (const Vec2& v : tank_->vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  }
  origin_ = lo;
  nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_ - 1e-9)));
  ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_ - 1e-9)));
  free_.assign(static_cast<std::size_t>(nx_) * ny_, 0);
  visited_.assign(free_.size(), 0);
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const Vec2 c = origin_ + cell_ * Vec2(i + 0.5, j + 0.5);
      bool free = tank_->Contains(c);
      for (const model::Shape& o : obstacles) free = free && !o.Contains(c);
      free_[static_cast<std::size_t>(j) * nx_ + i] = free;
      free_cells_ += free;
    }
  }
}

void ExplorationMeter::Add(double t, const Vec2& nose, bool touching) {
  if (touching && !touching_) {
    ++contacts_;
    contact_points_.push_back(nose);
    if (!first_contact_s_) first_contact_s_ = t;
  }
  touching_ = touching;
  if (last_) {
    path_ += (nose - *last_).norm();
  } else {
    first_t_ = t;
  }
  last_ = nose;
  last_t_ = t;
  if (!tank_) return;
  const int i = static_cast<int>(std::floor((nose.x() - origin_.x()) / cell_));
  const int j = static_cast<int>(std::floor((nose.y() - origin_.y()) / cell_));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return;
  const std::size_t k = static_cast<std::size_t>(j) * nx_ + i;
  if (free_[k] && !visited_[k]) {
    visited_[k] = 1;
    ++visited_cells_;
  }
}

Exploration ExplorationMeter::Result() const {
  Exploration e;
  e.contacts = contacts_;
  e.contact_points_m = contact_points_;
  e.first_contact_s = first_contact_s_;
  e.free_cells = free_cells_;
  e.visited_cells = visited_cells_;
  if (tank_ && free_cells_ > 0) e.coverage = static_cast<double>(visited_cells_) / free_cells_;
  e.path_length_m = path_;
  e.mean_speed_m_s = last_t_ > first_t_ ? path_ / (last_t_ - first_t_) : 0.0;
  e.safe_explore = contacts_ == 0 && e.coverage && *e.coverage >= kSafeExploreCoverage;
  return e;
}

}  // namespace efish::sim
