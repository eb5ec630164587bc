// The discretisation error of the production 2-D mesh (docs/bem.md): the electrode currents
// and the object-induced relative changes dI/I = I(object) / I(no object) - 1 of e1..e3 on the
// default scenario's scene (2 m x 1.5 m tank, an insulating column of 5 cm radius) at the
// default element sizes, against their Richardson-extrapolated values from the sizes halved and
// quartered. Object signals are a few per cent, so the error of dI/I at the defaults must stay
// below a tenth of the signal.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "efish/electric/meshing.h"
#include "efish/validation/verdict.h"

namespace efish::validation {

/// One quantity over the levels, with its Richardson estimate from the three finest.
struct Extrapolated {
  std::vector<double> values;     ///< at each level, coarse to fine
  double order = 0.0;             ///< observed, from the three finest levels (NaN: not monotone)
  double limit = 0.0;             ///< the extrapolated value
  double error_at_default = 0.0;  ///< |value at the default sizes - limit|
};

struct ProductionPose {
  std::string name;
  std::vector<int> elements;            ///< with the object, at each level
  std::array<Extrapolated, 3> current;  ///< I1..I3 with the object [A]
  std::array<Extrapolated, 3> change;   ///< dI/I of I1..I3
};

struct ProductionMeshStudy {
  ElectricMeshing defaults;    ///< the scenario's default element sizes
  std::vector<double> scales;  ///< element sizes / the defaults, coarse to fine (1 is the default)
  std::vector<ProductionPose> poses;
};

/// Scales {2, 1, 1/2, 1/4} of `defaults` (quick: {1, 1/2, 1/4}); dense solves.
ProductionMeshStudy RunProductionMeshStudy(bool quick = false,
                                           const ElectricMeshing& defaults = {});

/// Per pose, for each of e1..e3 with an object signal |dI/I| of at least 0.5 %: the error of
/// dI/I at the defaults below a tenth of the signal, with an observed order in [0.5, 4] (a
/// Richardson estimate that can be trusted).
std::vector<Verdict> Verdicts(const ProductionMeshStudy& study);

nlohmann::json ToJson(const ProductionMeshStudy& study);
std::string ToMarkdown(const ProductionMeshStudy& study);

}  // namespace efish::validation
