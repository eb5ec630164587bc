#include "efish/control/sensing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "efish/core/error.h"
#include "efish/core/io.h"

namespace efish::control {

PeriodMean::PeriodMean(std::size_t capacity) : buf_(std::max<std::size_t>(capacity, 3)) {}

void PeriodMean::Clear() {
  head_ = size_ = 0;
}

void PeriodMean::Add(double t, const Currents& I) {
  Sample s{t, I, {}};
  if (size_ > 0) {
    const Sample& last = At(size_ - 1);
    if (!(t > last.t)) throw InternalError("PeriodMean: sample times must increase");
    for (int i = 0; i < kElectrodes; ++i)
      s.S[i] = last.S[i] + 0.5 * (t - last.t) * (I[i] + last.I[i]);
  } else {
    s.S.fill(0.0);
  }
  if (size_ == buf_.size()) {
    head_ = (head_ + 1) % buf_.size();
    --size_;
  }
  buf_[(head_ + size_) % buf_.size()] = s;
  ++size_;
}

bool PeriodMean::Full(double nu) const {
  return size_ >= 2 && At(size_ - 1).t - At(0).t >= 1.0 / nu - 1e-12;
}

Currents PeriodMean::Mean(double nu) const {
  Currents out{};
  if (size_ == 0) return out;
  const Sample& last = At(size_ - 1);
  if (size_ == 1) return last.I;
  const double start = std::max(last.t - 1.0 / nu, At(0).t);
  // Find the interval [k, k+1] holding the window start (binary search on the ring).
  std::size_t lo = 0, hi = size_ - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (At(mid).t <= start ? lo : hi) = mid;
  }
  const Sample &a = At(lo), &b = At(hi);
  const double h = b.t - a.t, tau = std::clamp(start - a.t, 0.0, h);
  const double span = last.t - start;
  for (int i = 0; i < kElectrodes; ++i) {
    // S(start) by the trapezoid of the linear interpolant between a and b.
    const double I_start = a.I[i] + (b.I[i] - a.I[i]) * tau / h;
    const double S_start = a.S[i] + 0.5 * tau * (a.I[i] + I_start);
    out[i] = span > 0 ? (last.S[i] - S_start) / span : last.I[i];
  }
  return out;
}

FreeSpaceTable::FreeSpaceTable(std::vector<double> alpha, std::vector<Currents> mean)
    : alpha_(std::move(alpha)), mean_(std::move(mean)) {
  if (alpha_.size() != mean_.size() || alpha_.empty()) {
    throw InternalError("FreeSpaceTable: one row of means per alpha, at least one");
  }
  for (std::size_t i = 1; i < alpha_.size(); ++i) {
    if (!(alpha_[i] > alpha_[i - 1])) throw InternalError("FreeSpaceTable: alphas must increase");
  }
}

FreeSpaceTable FreeSpaceTable::Load(const std::filesystem::path& path) {
  const std::string src = path.string();
  const CsvData d = ParseCsv(ReadTextFile(path), src);
  const std::size_t ca = d.Column("alpha_deg", src);
  std::array<std::size_t, kElectrodes> ci;
  for (int i = 0; i < kElectrodes; ++i) ci[i] = d.Column("I" + std::to_string(i + 1) + "_A", src);
  std::vector<double> alpha;
  std::vector<Currents> mean;
  for (std::size_t r = 0; r < d.cells.size(); ++r) {
    const std::string where = src + ":" + std::to_string(d.line_numbers[r]);
    auto number = [&](std::size_t c) {
      const std::string& cell = d.cells[r][c];
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(v)) {
        throw InputError(where + ": column " + d.columns[c] + ": expected a finite number, got '" +
                         cell + "'");
      }
      return v;
    };
    const double a = number(ca) * std::numbers::pi / 180.0;
    if (!alpha.empty() && !(a > alpha.back())) {
      throw InputError(where + ": alpha_deg must increase strictly (duplicate or unsorted row)");
    }
    Currents I;
    for (int i = 0; i < kElectrodes; ++i) I[i] = number(ci[i]);
    alpha.push_back(a);
    mean.push_back(I);
  }
  if (alpha.empty()) throw InputError(src + ": the table has no rows");
  FreeSpaceTable table(std::move(alpha), std::move(mean));
  table.notes_ = d.comments;
  return table;
}

void FreeSpaceTable::Save(const std::filesystem::path& path, const std::string& comment) const {
  std::string text;
  std::string line;
  for (char c : comment) {
    if (c == '\n') {
      text += "# " + line + "\n";
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) text += "# " + line + "\n";
  CsvTable t({"alpha_deg", "I1_A", "I2_A", "I3_A", "I4_A", "I5_A"});
  for (std::size_t k = 0; k < alpha_.size(); ++k) {
    t.AddRow({std::round(alpha_[k] * 180.0 / std::numbers::pi * 1e9) / 1e9, mean_[k][0],
              mean_[k][1], mean_[k][2], mean_[k][3], mean_[k][4]});
  }
  WriteFileAtomic(path, text + t.ToString());
}

Currents FreeSpaceTable::At(double a) const {
  if (alpha_.empty()) throw InternalError("FreeSpaceTable::At on an empty table");
  if (alpha_.size() == 1 || a <= alpha_.front()) return mean_.front();
  if (a >= alpha_.back()) return mean_.back();
  const auto it = std::upper_bound(alpha_.begin(), alpha_.end(), a);
  const std::size_t k = static_cast<std::size_t>(it - alpha_.begin()) - 1;
  const double f = (a - alpha_[k]) / (alpha_[k + 1] - alpha_[k]);
  Currents out;
  for (int i = 0; i < kElectrodes; ++i) out[i] = (1 - f) * mean_[k][i] + f * mean_[k + 1][i];
  return out;
}

Currents CorrectCurrents(const Currents& mean, const FreeSpaceTable& table, double alpha) {
  if (table.empty()) return mean;
  const Currents at = table.At(alpha), zero = table.At(0.0);
  Currents c;
  for (int i = 0; i < kElectrodes; ++i) c[i] = mean[i] - at[i] + zero[i];
  return c;
}

void AvoidanceOptions::Validate() const {
  if (!(dead_zone >= 0) || !(max_curvature_deg > 0) || !std::isfinite(beta_f) ||
      !std::isfinite(beta_h) || !std::isfinite(beta_alpha)) {
    throw InputError(
        "control: beta_f, beta_h, beta_alpha must be finite, dead_zone >= 0 and "
        "max_curvature_deg > 0");
  }
}

AvoidanceOutput Avoid(const AvoidanceOptions& o, const Currents& Ic, const Currents& free0) {
  AvoidanceOutput out;
  out.c_f = o.beta_f * (Ic[0] - Ic[2]);
  switch (o.front) {
    case FrontTerm::kDeviation:
      out.c_h = o.beta_h * (o.approach_only ? std::max(0.0, free0[1] - Ic[1]) : free0[1] - Ic[1]);
      break;
    case FrontTerm::kLiteral:
      out.c_h = o.beta_h * (Ic[1] + free0[1]);
      break;
    case FrontTerm::kContrast: {
      const double r = 2 * Ic[1] / (Ic[0] + Ic[2]), r_ref = 2 * free0[1] / (free0[0] + free0[2]);
      out.c_h = o.beta_h * free0[1] * (o.approach_only ? std::max(0.0, r_ref - r) : r_ref - r);
      break;
    }
  }
  if (std::hypot(out.c_f, out.c_h) < o.dead_zone) return out;
  out.alpha_rad = std::clamp(o.beta_alpha * std::atan2(out.c_f, out.c_h), -o.max_alpha_rad(),
                             o.max_alpha_rad());
  return out;
}

}  // namespace efish::control
