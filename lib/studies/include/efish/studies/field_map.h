// The potential and the field of an electric solve on a regular grid of the swimming plane.
#pragma once

#include "efish/core/io.h"
#include "efish/electric/electric_model.h"

namespace efish::studies {

/// n points from lo to lo + span (n >= 2).
struct GridAxis {
  double lo = 0.0, span = 1.0;
  int n = 2;
};

/// x_m, y_m, phi_V, Ex_V_m, Ey_V_m on the grid (x fastest) at height z_m, for the model's last
/// solve.
CsvTable FieldOnGrid(const electric::ElectricModel& model, const GridAxis& x, const GridAxis& y,
                     double z_m = 0.0);

}  // namespace efish::studies
