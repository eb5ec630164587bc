#include "efish/control/sensorimotor.h"

#include <cmath>

namespace efish::control {

Sensorimotor::Sensorimotor(SensorimotorOptions options, FreeSpaceTable table, GaitCommand initial)
    : options_(std::move(options)), table_(std::move(table)), initial_(initial) {
  options_.avoidance.approach_only = options_.baseline == Baseline::kLagged;
  options_.avoidance.Validate();
  Reset();
}

void Sensorimotor::Reset() {
  means_ = PeriodMean(options_.capacity);
  // Period mean of the body's actual curvature (minus the mean joint angle): the curvature the
  // mean currents were measured at, used by the correction.
  curvature_ = PeriodMean(options_.capacity);
  have_baseline_ = false;
  history_.clear();
  turn_sign_ = 0;
  held_alpha_ = last_active_t_ = 0.0;
  free0_ = table_.empty() ? Currents{} : table_.At(0.0);
  next_change_ = 0;
  command_ = in_effect_ = initial_;
  report_ = SensorimotorReport{};
  report_.command = command_;
}

const SensorimotorReport& Sensorimotor::Update(double t, const SensedCurrents* sensed) {
  const auto& schedule = options_.schedule;
  while (next_change_ < schedule.size() && schedule[next_change_].t_s <= t + 1e-12) {
    const GaitChange& st = schedule[next_change_++];
    if (st.amplitude_rad) command_.amplitude_rad = *st.amplitude_rad;
    if (st.frequency_hz) command_.frequency_hz = *st.frequency_hz;
    if (st.wave_number) command_.wave_number = *st.wave_number;
    if (st.curvature_rad) command_.curvature_rad = *st.curvature_rad;
  }
  SensorimotorReport& r = report_;
  if (sensed) {
    r.I = sensed->I;
    // The means follow the frequency the CPG is running at (the last command sent).
    const double nu = in_effect_.frequency_hz;
    means_.Add(sensed->t_s, r.I);
    curvature_.Add(sensed->t_s, {sensed->alpha_body_rad, 0, 0, 0, 0});
    r.Ibar = means_.Mean(nu);
    const double alpha_body = curvature_.Mean(nu)[0];
    r.Ic = options_.correction ? CorrectCurrents(r.Ibar, table_, alpha_body) : r.Ibar;
    if (!have_baseline_ && means_.Full(nu)) {
      baseline_ = options_.baseline == Baseline::kStart ? r.Ic : free0_;
      have_baseline_ = true;
    }
    if (options_.baseline == Baseline::kLagged) {
      // The reference is the latest full-period corrected mean at least one period old (none
      // during the first two periods).
      have_baseline_ = false;
      if (means_.Full(nu)) {
        history_.emplace_back(sensed->t_s, r.Ic);
        const double t_ref = sensed->t_s - 1.0 / nu + 1e-9;
        while (history_.size() > 1 && history_[1].first <= t_ref) history_.pop_front();
        if (history_.front().first <= t_ref) {
          baseline_ = history_.front().second;
          have_baseline_ = true;
        }
      }
    }
    if (options_.closed_loop) {
      // The first period only fills the mean: no steering on partial information.
      AvoidanceOutput a =
          have_baseline_ ? Avoid(options_.avoidance, r.Ic, baseline_) : AvoidanceOutput{};
      if (options_.hold_turn_periods > 0) {
        if (a.alpha_rad != 0.0) {
          if (turn_sign_ == 0) turn_sign_ = a.alpha_rad > 0 ? 1 : -1;
          a.alpha_rad = turn_sign_ * std::abs(a.alpha_rad);
          held_alpha_ = a.alpha_rad;
          last_active_t_ = sensed->t_s;
        } else if (turn_sign_ != 0 &&
                   sensed->t_s - last_active_t_ < options_.hold_turn_periods / nu) {
          a.alpha_rad = held_alpha_;
        } else {
          turn_sign_ = 0;
        }
      }
      r.c_f = a.c_f;
      r.c_h = a.c_h;
      command_.curvature_rad = a.alpha_rad;
    }
  }
  in_effect_ = command_;
  r.command = command_;
  return r;
}

}  // namespace efish::control
