#include "efish/electric/free_space.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <map>
#include <mutex>
#include <sstream>

#include "efish/core/error.h"
#include "efish/electric/bem2d_model.h"

namespace efish::electric {

std::array<double, 2> SteadyJoints(const control::GaitCommand& g, double phi) {
  const double lag = 2 * kPi * g.wave_number / 2;
  return {-g.curvature_rad + g.amplitude_rad * std::cos(phi),
          -g.curvature_rad + g.amplitude_rad * std::cos(phi - lag)};
}

namespace {
std::string Recipe(const model::RobotGeometry& g, const FreeSpaceOptions& o, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << kRecipePrefix << "robot length " << g.length_m << " width " << g.width_m << " joints "
    << g.joint1_m << " " << g.joint2_m << " fin " << g.fin_start_m << " " << g.fin_thickness_m
    << " arcs " << g.arc_segment_m << "; electrodes";
  for (const auto& e : g.electrodes) {
    s << " (" << e.arclength_m << " " << e.size_m << " " << e.side << " " << e.potential_V << ")";
  }
  s << "; gait A " << RadToDeg(o.gait.amplitude_rad) << " deg nu " << o.gait.frequency_hz
    << " Hz k " << o.gait.wave_number;
  if (const auto& m3 = o.model_3d) {
    const Meshing3& m = m3->meshing;
    const char* solver = m3->method == Bem3dModel::Method::kCompressed ? "compressed" : "dense";
    s << "; 3-D model, " << solver;
    if (m3->method == Bem3dModel::Method::kCompressed)
      s << " tolerance " << m3->compress.hmatrix.tolerance
        << (m3->compress.hmatrix.SingleFactors() ? " float factors" : "");
    s << ", robot elements " << m.robot_element_m << " m, electrode elements "
      << m.electrode_element_m << " m ("
      << (m.electrodes == ElectrodeShape3::kPatch ? "patches" : "hemispheres") << "), accuracy "
      << m.accuracy << ", robot mesh " << (m3->bent_robot ? "bent" : "remesh") << "; gamma "
      << o.conductivity_S_m << " S/m";
  } else {
    s << "; robot elements " << o.meshing.robot_element_m << " m; gamma " << o.conductivity_S_m
      << " S/m; eta " << o.eta_m << " m";
  }
  return s.str();
}
}  // namespace

std::unique_ptr<ElectricModel> FreeSpaceModel(const model::RobotGeometry& geometry,
                                              const FreeSpaceOptions& o) {
  model::Scene water;  // unbounded: no tank, no objects
  water.conductivity_S_m = o.conductivity_S_m;
  if (o.model_3d) return std::make_unique<Bem3dModel>(water, geometry, *o.model_3d);
  return std::make_unique<Bem2dModel>(
      water, geometry, Bem2dModel::Options{o.meshing, o.eta_m, Bem2dModel::Method::kDense});
}

std::string FreeSpaceRecipe(const model::RobotGeometry& g, const FreeSpaceOptions& o) {
  // Ten significant digits: the same value always prints the same, and round trips through
  // degrees and radians do not show.
  return Recipe(g, o, 10);
}

std::string FreeSpaceRecipeDifference(const std::string& theirs, const std::string& ours) {
  // Recipe's parts, after its prefix, are "; "-separated.
  auto parts = [](const std::string& line) {
    const std::string body =
        line.rfind(kRecipePrefix, 0) == 0 ? line.substr(kRecipePrefix.size()) : line;
    std::vector<std::string> out;
    std::size_t from = 0;
    for (std::size_t at; (at = body.find("; ", from)) != std::string::npos; from = at + 2)
      out.push_back(body.substr(from, at - from));
    out.push_back(body.substr(from));
    return out;
  };
  const std::vector<std::string> a = parts(theirs), b = parts(ours);
  std::string diff;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? a[i] : "(nothing)";
    const std::string y = i < b.size() ? b[i] : "(nothing)";
    if (x != y) diff += (diff.empty() ? "" : ", ") + ("'" + x + "' where this run has '" + y + "'");
  }
  return diff;
}

control::FreeSpaceTable SharedFreeSpaceTable(const model::RobotGeometry& geometry,
                                             const FreeSpaceOptions& o,
                                             const std::function<void(double)>& progress) {
  // Every input the table depends on, to the last bit: the recipe at 17 digits and the grid.
  std::ostringstream key;
  key.precision(17);
  key << Recipe(geometry, o, 17) << "; samples " << o.samples_per_period << "; alphas";
  for (double a : o.alphas_deg) key << " " << a;
  static std::mutex mutex;
  static std::map<std::string, std::shared_future<control::FreeSpaceTable>> tables;
  std::promise<control::FreeSpaceTable> promise;
  std::shared_future<control::FreeSpaceTable> table;
  bool mine = false;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    auto it = tables.find(key.str());
    if (it == tables.end()) {
      it = tables.emplace(key.str(), promise.get_future().share()).first;
      mine = true;
    }
    table = it->second;
  }
  if (mine) {
    try {
      promise.set_value(BuildFreeSpaceTable(geometry, o, progress));
    } catch (...) {
      {
        const std::lock_guard<std::mutex> lock(mutex);
        tables.erase(key.str());  // a later call tries again
      }
      promise.set_exception(std::current_exception());
    }
  }
  return table.get();  // the builder's exception, if it failed
}

control::FreeSpaceTable BuildFreeSpaceTable(const model::RobotGeometry& geometry,
                                            const FreeSpaceOptions& o,
                                            const std::function<void(double)>& progress) {
  if (o.alphas_deg.empty()) throw InputError("free-space table: no alpha");
  if (o.samples_per_period < 2 || o.samples_per_period % 2) {
    throw InputError("free-space table: samples_per_period must be even and >= 2");
  }
  const std::unique_ptr<ElectricModel> model = FreeSpaceModel(geometry, o);
  // In 3-D (minutes of solves) the robot's mirror symmetry is used: the body at (-alpha, phi) is
  // the mirror image of the body at (alpha, phi + pi) (SteadyJoints), so the period mean at
  // -alpha is the mean at alpha with each electrode read from its mirror (left <-> right), and at
  // alpha = 0 the second half period mirrors the first. Only when every electrode has a mirror
  // (same place, size and potential on the other side). The 2-D table solves every phase (its
  // values stay as they were, bit for bit).
  std::array<int, control::kElectrodes> mirror{};
  bool symmetric = o.model_3d.has_value() && geometry.electrodes.size() == control::kElectrodes;
  for (int i = 0; symmetric && i < control::kElectrodes; ++i) {
    const auto& a = geometry.electrodes[i];
    mirror[i] = -1;
    for (int j = 0; j < control::kElectrodes; ++j) {
      const auto& b = geometry.electrodes[j];
      if (b.side == -a.side && b.arclength_m == a.arclength_m && b.size_m == a.size_m &&
          b.potential_V == a.potential_V)
        mirror[i] = j;
    }
    symmetric = mirror[i] >= 0;
  }
  auto mirrored = [&](const control::Currents& c) {
    control::Currents m{};
    for (int i = 0; i < control::kElectrodes; ++i) m[i] = c[mirror[i]];
    return m;
  };
  // Per curvature: the earlier grid point at -alpha whose mean it mirrors (-1: solved).
  const std::size_t na = o.alphas_deg.size();
  std::vector<long> from(na, -1);
  int total = 0;
  for (std::size_t k = 0; k < na; ++k) {
    const double a = o.alphas_deg[k];
    const auto at = std::find(o.alphas_deg.begin(), o.alphas_deg.begin() + k, -a);
    if (symmetric && a != 0 && at != o.alphas_deg.begin() + k) from[k] = at - o.alphas_deg.begin();
    total += from[k] >= 0          ? 0
             : symmetric && a == 0 ? o.samples_per_period / 2
                                   : o.samples_per_period;
  }
  std::vector<double> alphas;
  std::vector<control::Currents> means;
  int done = 0;
  for (std::size_t k = 0; k < na; ++k) {
    control::GaitCommand g = o.gait;
    g.curvature_rad = DegToRad(o.alphas_deg[k]);
    control::Currents mean{};
    if (from[k] >= 0) {
      mean = mirrored(means[from[k]]);
    } else {
      const bool half = symmetric && o.alphas_deg[k] == 0;  // and the other half mirrored
      const int n = half ? o.samples_per_period / 2 : o.samples_per_period;
      for (int j = 0; j < n; ++j) {
        const double phi = 2 * kPi * j / o.samples_per_period;
        const std::vector<double> I =
            model->Solve(RobotPose{Pose2{}, SteadyJoints(g, phi)}).currents_A;
        control::Currents c{};
        for (int i = 0; i < control::kElectrodes; ++i) c[i] = I[i];
        const control::Currents m = half ? mirrored(c) : control::Currents{};
        for (int i = 0; i < control::kElectrodes; ++i)
          mean[i] += (half ? c[i] + m[i] : c[i]) / o.samples_per_period;
        if (progress) progress(static_cast<double>(++done) / total);
      }
    }
    alphas.push_back(g.curvature_rad);
    means.push_back(mean);
  }
  return control::FreeSpaceTable(std::move(alphas), std::move(means));
}

}  // namespace efish::electric
