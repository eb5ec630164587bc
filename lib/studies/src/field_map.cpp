#include "efish/studies/field_map.h"

namespace efish::studies {

CsvTable FieldOnGrid(const electric::ElectricModel& model, const GridAxis& ax, const GridAxis& ay,
                     double z_m) {
  std::vector<Vec3> points(static_cast<std::size_t>(ax.n) * ay.n);
  for (int k = 0; k < ax.n * ay.n; ++k) {
    const int i = k % ax.n, j = k / ax.n;
    points[k] = Vec3(ax.lo + ax.span * i / (ax.n - 1), ay.lo + ay.span * j / (ay.n - 1), z_m);
  }
  const std::vector<electric::FieldValue> f = model.Field(points);
  CsvTable t({"x_m", "y_m", "phi_V", "Ex_V_m", "Ey_V_m"});
  for (std::size_t k = 0; k < points.size(); ++k)
    t.AddRow({points[k].x(), points[k].y(), f[k].phi_V, f[k].e_V_m.x(), f[k].e_V_m.y()});
  return t;
}

}  // namespace efish::studies
