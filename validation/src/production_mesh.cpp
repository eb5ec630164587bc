#include "efish/validation/production_mesh.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "efish/electric/bem2d_model.h"
#include "efish/model/robot_geometry.h"
#include "efish/model/scene.h"

namespace efish::validation {

namespace {

// The default scenario's scene (scenarios/default.yaml), with or without its column A.
model::Scene DefaultScene(bool with_object) {
  model::Scene scene;
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(2.0, 1.5));
  if (with_object) {
    model::SceneObject a;
    a.name = "A";
    a.shape = model::Shape::Circle(Vec2(0.1, -0.12), 0.05);
    scene.objects.push_back(a);
  }
  return scene;
}

// Richardson on the three finest levels (size ratio 2): order from the ratio of successive
// differences, then the limit; a non-monotone sequence has no order (NaN) and its finest value
// as the limit.
void Extrapolate(Extrapolated& q, std::size_t default_level) {
  const std::size_t n = q.values.size();
  const double a = q.values[n - 3], b = q.values[n - 2], c = q.values[n - 1];
  const double d1 = a - b, d2 = b - c;
  if (d1 * d2 > 0) {
    q.order = std::log2(d1 / d2);
    q.limit = c - d2 / (std::pow(2.0, q.order) - 1.0);
  } else {
    q.order = std::numeric_limits<double>::quiet_NaN();
    q.limit = c;
  }
  q.error_at_default = std::abs(q.values[default_level] - q.limit);
}

// The level of the default sizes (scale 1).
std::size_t DefaultLevel(const std::vector<double>& scales) {
  std::size_t level = 0;
  for (std::size_t k = 0; k < scales.size(); ++k) {
    if (scales[k] == 1.0) level = k;
  }
  return level;
}

// e1..e3 with an object signal |dI/I| of at least 0.5 % at the pose.
std::vector<int> SignalElectrodes(const ProductionPose& p) {
  std::vector<int> out;
  for (int e = 0; e < 3; ++e) {
    if (std::abs(p.change[e].limit) >= 0.005) out.push_back(e);
  }
  return out;
}

std::string Sci(double v, const char* format = "%.3e") {
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

ProductionMeshStudy RunProductionMeshStudy(bool quick, const electric::ElectricMeshing& defaults) {
  ProductionMeshStudy study;
  study.defaults = defaults;
  study.scales =
      quick ? std::vector<double>{1.0, 0.5, 0.25} : std::vector<double>{2.0, 1.0, 0.5, 0.25};
  struct Where {
    const char* name;
    Pose2 nose;
  };
  // Beside e3 (right side) and ahead of the nose, 5 cm of water between skin and column.
  const std::vector<Where> where = {
      {"column beside e3 (5 cm gap)", {Vec2(0.165, 0.0), 0.0}},
      {"column ahead of the nose (5 cm gap)", {Vec2(0.0, -0.12), 0.0}}};
  const model::Scene with = DefaultScene(true), without = DefaultScene(false);
  const std::size_t default_level = DefaultLevel(study.scales);
  // I1..I3 with the object, dI/I of e1..e3, and the element count, at one pose and meshing.
  struct Solved {
    int elements = 0;
    std::array<double, 3> current{}, change{};
  };
  auto solve = [&](const Pose2& nose, const electric::ElectricMeshing& meshing) {
    electric::Bem2dModel::Options o;
    o.meshing = meshing;
    o.method = electric::Bem2dModel::Method::kDense;
    electric::Bem2dModel obj(with, model::RobotGeometry{}, o),
        free(without, model::RobotGeometry{}, o);
    const electric::RobotPose at{nose, {0.0, 0.0}};
    obj.Check(at);
    const electric::ElectricSolution a = obj.Solve(at), b = free.Solve(at);
    Solved out;
    out.elements = a.elements;
    for (int e = 0; e < 3; ++e) {
      out.current[e] = a.currents_A[e];
      out.change[e] = a.currents_A[e] / b.currents_A[e] - 1.0;
    }
    return out;
  };
  for (const Where& w : where) {
    ProductionPose pose;
    pose.name = w.name;
    for (double s : study.scales) {
      electric::ElectricMeshing m;
      m.scene_element_m = study.defaults.scene_element_m * s;
      m.robot_element_m = study.defaults.robot_element_m * s;
      const Solved got = solve(w.nose, m);
      pose.elements.push_back(got.elements);
      for (int e = 0; e < 3; ++e) {
        pose.current[e].values.push_back(got.current[e]);
        pose.change[e].values.push_back(got.change[e]);
      }
    }
    for (int e = 0; e < 3; ++e) {
      Extrapolate(pose.current[e], default_level);
      Extrapolate(pose.change[e], default_level);
    }
    study.poses.push_back(pose);
  }
  if (!quick) {
    for (double factor : {1.5, 2.0, 3.0}) {
      SkinVariant v;
      electric::ElectricMeshing m;
      m.scene_element_m = study.defaults.scene_element_m;
      m.robot_element_m = study.defaults.robot_element_m;
      m.robot_skin_element_m = v.skin_m = factor * study.defaults.robot_element_m;
      for (std::size_t k = 0; k < where.size(); ++k) {
        const Solved got = solve(where[k].nose, m);
        const ProductionPose& ref = study.poses[k];
        v.elements.push_back(got.elements);
        std::array<double, 3> current{}, change{};
        for (int e = 0; e < 3; ++e) {
          current[e] = std::abs(got.current[e] / ref.current[e].limit - 1.0);
          change[e] = std::abs(got.change[e] - ref.change[e].limit);
        }
        v.current.push_back(current);
        v.change.push_back(change);
      }
      study.skins.push_back(v);
    }
  }
  return study;
}

std::vector<Verdict> Verdicts(const ProductionMeshStudy& study) {
  std::vector<Verdict> v;
  for (const ProductionPose& p : study.poses) {
    for (int e : SignalElectrodes(p)) {
      const Extrapolated& q = p.change[e];
      const std::string at = p.name + ", e" + std::to_string(e + 1) + ": ";
      v.push_back(Below(at + "dI/I error at the defaults / |dI/I|",
                        q.error_at_default / std::abs(q.limit), 0.1));
      v.push_back(Above(at + "observed order of dI/I", q.order, 0.5));
      v.push_back(Below(at + "observed order of dI/I", q.order, 4.0));
    }
  }
  return v;
}

nlohmann::json ToJson(const ProductionMeshStudy& study) {
  auto quantity = [](const Extrapolated& q) {
    return nlohmann::json{
        {"values", q.values},
        {"order", std::isnan(q.order) ? nlohmann::json(nullptr) : nlohmann::json(q.order)},
        {"limit", q.limit},
        {"error_at_default", q.error_at_default}};
  };
  nlohmann::json poses = nlohmann::json::array();
  for (const ProductionPose& p : study.poses) {
    nlohmann::json j{{"name", p.name}, {"elements", p.elements}};
    for (int e = 0; e < 3; ++e) {
      const std::string name = "e" + std::to_string(e + 1);
      j["current_A"][name] = quantity(p.current[e]);
      j["relative_change"][name] = quantity(p.change[e]);
    }
    poses.push_back(j);
  }
  nlohmann::json skins = nlohmann::json::array();
  for (const SkinVariant& v : study.skins) {
    skins.push_back({{"robot_skin_element_m", v.skin_m},
                     {"elements", v.elements},
                     {"current_relative_error", v.current},
                     {"relative_change_error", v.change}});
  }
  nlohmann::json out{{"scene_element_m", study.defaults.scene_element_m},
                     {"robot_element_m", study.defaults.robot_element_m},
                     {"scales", study.scales},
                     {"poses", poses},
                     {"skins", skins}};
  const nlohmann::json verdicts = VerdictsJson(Verdicts(study));
  out["verdicts"] = verdicts["verdicts"];
  out["pass"] = verdicts["pass"];
  return out;
}

std::string ToMarkdown(const ProductionMeshStudy& study) {
  std::ostringstream os;
  os << "\n## The production mesh\n\n"
     << "The default scenario's scene (2 m x 1.5 m tank, insulating column A of 5 cm radius) "
     << "with the robot straight, dense solves. Element sizes: the defaults (scene "
     << study.defaults.scene_element_m * 1e3 << " mm, robot "
     << study.defaults.robot_element_m * 1e3 << " mm) times the scale. Each quantity is "
     << "extrapolated (Richardson) from the three finest levels; the error is that of the "
     << "default sizes. dI/I = I(with A) / I(without A) - 1.\n";
  for (const ProductionPose& p : study.poses) {
    os << "\n### " << p.name << "\n\n| quantity |";
    for (std::size_t k = 0; k < study.scales.size(); ++k)
      os << " x" << study.scales[k] << " (" << p.elements[k] << ") |";
    os << " order | extrapolated | error at the defaults |\n|---|";
    for (std::size_t k = 0; k < study.scales.size(); ++k) os << "---|";
    os << "---|---|---|\n";
    for (int e = 0; e < 3; ++e) {
      const Extrapolated& q = p.current[e];
      os << "| I" << e + 1 << " [A] |";
      for (double v : q.values) os << " " << Sci(v, "%.6e") << " |";
      os << " " << (std::isnan(q.order) ? "-" : Sci(q.order, "%.2f")) << " | "
         << Sci(q.limit, "%.6e") << " | " << Sci(q.error_at_default / std::abs(q.limit), "%.1e")
         << " (relative) |\n";
    }
    for (int e = 0; e < 3; ++e) {
      const Extrapolated& q = p.change[e];
      os << "| dI" << e + 1 << "/I" << e + 1 << " [%] |";
      for (double v : q.values) os << " " << Sci(100 * v, "%.4f") << " |";
      os << " " << (std::isnan(q.order) ? "-" : Sci(q.order, "%.2f")) << " | "
         << Sci(100 * q.limit, "%.4f") << " | " << Sci(100 * q.error_at_default, "%.1e")
         << " points |\n";
    }
  }
  if (!study.skins.empty()) {
    os << "\n### A coarser skin (`electric.robot_skin_element_size_m`)\n\n"
       << "The default sizes with the robot's skin coarser between the graded zones at its "
       << "electrodes' edges and corners, against the extrapolated values above (the first row: "
       << "the defaults). Errors of I1..I3 relative, of dI/I in points; per pose.\n\n"
       << "| skin [mm] | pose | elements | I1 | I2 | I3 | dI1/I1 | dI2/I2 | dI3/I3 |\n"
       << "|---|---|---|---|---|---|---|---|---|\n";
    const std::size_t default_level = DefaultLevel(study.scales);
    for (std::size_t k = 0; k < study.poses.size(); ++k) {
      const ProductionPose& p = study.poses[k];
      os << "| " << study.defaults.robot_element_m * 1e3 << " | " << k + 1 << " | "
         << p.elements[default_level] << " |";
      for (int e = 0; e < 3; ++e)
        os << " " << Sci(p.current[e].error_at_default / std::abs(p.current[e].limit), "%.1e")
           << " |";
      for (int e = 0; e < 3; ++e)
        os << " " << Sci(100 * p.change[e].error_at_default, "%.1e") << " |";
      os << "\n";
    }
    for (const SkinVariant& v : study.skins) {
      for (std::size_t k = 0; k < v.elements.size(); ++k) {
        os << "| " << v.skin_m * 1e3 << " | " << k + 1 << " | " << v.elements[k] << " |";
        for (int e = 0; e < 3; ++e) os << " " << Sci(v.current[k][e], "%.1e") << " |";
        for (int e = 0; e < 3; ++e) os << " " << Sci(100 * v.change[k][e], "%.1e") << " |";
        os << "\n";
      }
    }
  }
  os << VerdictsMarkdown(Verdicts(study));
  return os.str();
}

}  // namespace efish::validation
