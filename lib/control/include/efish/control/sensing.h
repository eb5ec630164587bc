// Electro-sensory processing and the avoidance law (docs/physics.md section 6; paper IV.B-C).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "efish/core/rules.h"
#include "efish/core/types.h"

namespace efish::control {

inline constexpr int kElectrodes = 5;
using Currents = std::array<double, kElectrodes>;  ///< I_1..I_5 [A], into each electrode

/// Running mean of each current over the last undulation period,
///   Ibar(t) = nu(t) * integral_{t - 1/nu(t)}^{t} I dt,
/// from samples at arbitrary (increasing) times: a ring buffer of the cumulative trapezoidal
/// integral, the window start interpolated within its sample interval (the trapezoid's own
/// interpolant, so the mean is exact for a piecewise-linear signal; for a sinusoid it is exact when
/// the window holds a whole number of samples). The window follows nu at every call. Fixed
/// capacity, no allocation after construction. Before a full period has been seen, the mean is
/// over what there is.
class PeriodMean {
 public:
  /// `capacity`: samples kept (>= the longest period times the sample rate, plus 2).
  explicit PeriodMean(std::size_t capacity = 4096);

  void Add(double t, const Currents& I);
  /// The mean over [t_last - 1/nu, t_last].
  Currents Mean(double frequency_hz) const;
  bool Full(double frequency_hz) const;  ///< a whole period is covered
  void Clear();

 private:
  struct Sample {
    double t;
    Currents I, S;  // value and cumulative integral
  };
  const Sample& At(std::size_t k) const { return buf_[(head_ + k) % buf_.size()]; }
  std::vector<Sample> buf_;
  std::size_t head_ = 0, size_ = 0;
};

/// Free-space mean currents Ibar_inf(alpha) on a grid of alpha (fig. 12): CSV with columns
/// alpha_deg, I1_A .. I5_A (comment lines '#' carry how it was built). Linear interpolation,
/// clamped at the ends.
class FreeSpaceTable {
 public:
  FreeSpaceTable() = default;
  FreeSpaceTable(std::vector<double> alpha_rad, std::vector<Currents> mean);

  /// Loads a table file; a missing column, a non-number, NaN, a duplicate or unsorted alpha
  /// is an InputError naming the file and line.
  static FreeSpaceTable Load(const std::filesystem::path& path);
  void Save(const std::filesystem::path& path, const std::string& header_comment) const;

  Currents At(double alpha_rad) const;
  bool empty() const { return alpha_.empty(); }
  const std::vector<double>& alphas() const { return alpha_; }
  const std::vector<Currents>& means() const { return mean_; }
  /// The file's comment lines ('#' and one space stripped), in order; empty for a built table.
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  std::vector<double> alpha_;
  std::vector<Currents> mean_;
  std::vector<std::string> notes_;
};

/// I^c_i = Ibar_i - Ibar_inf_i(alpha) + Ibar_inf_i(0).
Currents CorrectCurrents(const Currents& mean, const FreeSpaceTable& table, double alpha_rad);

enum class FrontTerm {
  kDeviation,  ///< c_h = beta_h (Ibar_2_inf(0) - I^c_2): zero in free space (default)
  kLiteral,    ///< c_h = beta_h (I^c_2 + Ibar_2_inf(0)), as printed in the paper
  /// c_h = beta_h ref_2 (r_ref - r), r = 2 I^c_2 / (I^c_1 + I^c_3): the front current against the
  /// side ones, insensitive to what lowers all three together (the tank's long-range effect).
  kContrast,
};

inline const schema::EnumTable<FrontTerm> kFrontTerms = {{"deviation", FrontTerm::kDeviation},
                                                         {"literal", FrontTerm::kLiteral},
                                                         {"contrast", FrontTerm::kContrast}};

struct AvoidanceOptions {
  double beta_f = 1000.0;           ///< [1/A] on the left-right difference
  double beta_h = -1000.0;          ///< [1/A]; < 0: an obstacle ahead sends atan2 toward +-pi
  double beta_alpha = 0.25;         ///< [-] alpha = beta_alpha atan2(c_f, c_h) [rad]
  double dead_zone = 0.1;           ///< alpha = 0 while hypot(c_f, c_h) < dead_zone
  double max_curvature_deg = 30.0;  ///< |alpha| saturation [deg]
  FrontTerm front = FrontTerm::kDeviation;
  /// Only a drop of the front signal below its reference steers (deviation / contrast: the
  /// difference is clipped at zero on the free side). Used with a lagged reference, where a
  /// rise only means the robot is turning away.
  bool approach_only = false;
  void Validate() const;
  double max_alpha_rad() const { return DegToRad(max_curvature_deg); }

  /// The scenario keys (in `control`, docs/scenario.md; approach_only follows the baseline).
  template <class V>
  void Visit(V& v) {
    v("beta_f", beta_f);
    v("beta_h", beta_h);
    v("beta_alpha", beta_alpha);
    v("dead_zone", dead_zone, schema::NonNegative());
    v("max_curvature_deg", max_curvature_deg, schema::Range(0.0, 90.0));
    v.Enum("front_term", front, kFrontTerms);
  }
};

struct AvoidanceOutput {
  double c_f = 0, c_h = 0, alpha_rad = 0;
};

/// The avoidance law: an object on the right lowers I3, so c_f > 0 and alpha > 0 (turn left).
/// `reference`: the currents c_h compares against (free space at alpha = 0, or a start baseline).
AvoidanceOutput Avoid(const AvoidanceOptions& options, const Currents& corrected,
                      const Currents& reference);

}  // namespace efish::control
