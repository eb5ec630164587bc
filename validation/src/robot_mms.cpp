#include "efish/validation/robot_mms.h"

#include <cmath>

#include "efish/bem/solver.h"
#include "efish/model/robot_geometry.h"

namespace efish::validation {

namespace {

// u = 0.5 exp(2x) cos(2y) + 0.3 ln|z - z_s|, z_s inside the robot's head (outside the water).
const Vec2 kSource(-0.28 + 0.01, 0.05 - 0.003);
double U(const Vec2& x) {
  return 0.5 * std::exp(2 * x.x()) * std::cos(2 * x.y()) + 0.3 * std::log((x - kSource).norm());
}
Vec2 GradU(const Vec2& x) {
  const Vec2 d = x - kSource;
  return Vec2(std::exp(2 * x.x()) * std::cos(2 * x.y()),
              -std::exp(2 * x.x()) * std::sin(2 * x.y())) +
         0.3 * d / d.squaredNorm();
}

const Pose2 kNose{Vec2(-0.25, 0.05), 0.3};
const std::array<double, 2> kJoints = {DegToRad(20.0), DegToRad(-15.0)};

}  // namespace

bem::Mesh RobotInTankMesh(double robot_h, bool manufactured) {
  bem::Mesh mesh;
  TaggedPolygon tank{{{-1.0, -0.75}, {1.0, -0.75}, {1.0, 0.75}, {-1.0, 0.75}}, {0, 0, 0, 0}, {}};
  bem::Meshing tank_meshing;
  tank_meshing.element_size = 4 * robot_h;
  tank_meshing.grading = bem::Grading::kAlgebraic;
  bem::AddPolygon(
      mesh, tank, true, [](int) { return bem::ElementBc{}; }, tank_meshing, "tank");
  model::RobotGeometry geometry;
  geometry.arc_segment_m = robot_h;  // the arcs are refined with the mesh (vertices on the curve)
  const TaggedPolygon outline = model::RobotOutline(geometry, kNose, kJoints);
  bem::Meshing robot_meshing = tank_meshing;
  robot_meshing.element_size = robot_h;
  bem::AddPolygon(
      mesh, outline, false,
      [](int tag) {
        return tag == model::kSkinTag ? bem::ElementBc{}
                                      : bem::ElementBc{bem::Bc::kDirichlet, 0.0, tag - 1};
      },
      robot_meshing, "robot");
  if (manufactured) {
    for (auto& e : mesh.elements) {
      const Vec2 c = e.Midpoint();
      e.bc.value = e.bc.type == bem::Bc::kDirichlet ? U(c) : GradU(c).dot(e.Normal());
    }
  }
  return mesh;
}

CaseStudy RobotManufacturedStudy(const std::vector<int>& levels) {
  CaseStudy s;
  s.name = "robot_in_tank_manufactured";
  s.description =
      "AmphiBot (q = 20, -15 deg) in a 2 m x 1.5 m tank; u = 0.5 exp(2x) cos(2y) + 0.3 ln|z - z_s| "
      "(z_s inside the head): Dirichlet on the 5 electrodes, Neumann elsewhere; robot elements "
      "0.4 m / n, tank elements 4x longer, both graded algebraically (beta = 2) toward corners and "
      "electrode edges. Errors: potential on the Neumann elements / max|u|, flux on the electrode "
      "elements / max|grad u| (max norm), electrode currents / max|I|.";
  s.element = ElementType::kConstant;
  s.expected_order = 2.0;
  s.order_quantity = "potential";  // the pointwise flux at electrode edges is not O(h^2) (docs)
  for (int n : levels) {
    const bem::Mesh mesh = RobotInTankMesh(0.4 / n, true);
    const bem::Solution sol = bem::SolveDense(mesh);
    double eu = 0, eq = 0, su = 0, sq = 0;
    std::vector<double> current(mesh.ElectrodeCount(), 0.0), exact(mesh.ElectrodeCount(), 0.0);
    static const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                 0.8611363115940526};
    static const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                 0.3478548451374538};
    for (int m = 0; m < mesh.size(); ++m) {
      const auto& e = mesh.elements[m];
      const Vec2 c = e.Midpoint();
      su = std::max(su, std::abs(U(c)));
      sq = std::max(sq, GradU(c).norm());
      if (e.bc.type == bem::Bc::kNeumann) {
        eu = std::max(eu, std::abs(sol.phi(m) - U(c)));
      } else {
        eq = std::max(eq, std::abs(sol.q(m) - GradU(c).dot(e.Normal())));
        current[e.bc.electrode] -= sol.q(m) * e.Length();
        for (int k = 0; k < 4; ++k) {  // exact flux through the element (Gauss, 4 points)
          const Vec2 y = c + 0.5 * gx[k] * (e.b - e.a);
          exact[e.bc.electrode] -= 0.5 * gw[k] * e.Length() * GradU(y).dot(e.Normal());
        }
      }
    }
    double ei = 0, si = 0;
    for (std::size_t i = 0; i < current.size(); ++i) {
      ei = std::max(ei, std::abs(current[i] - exact[i]));
      si = std::max(si, std::abs(exact[i]));
    }
    s.n.push_back(n);
    s.error_potential.push_back(eu / su);
    s.error_flux.push_back(eq / sq);
    s.error_current.push_back(ei / si);
  }
  return s;
}

}  // namespace efish::validation
