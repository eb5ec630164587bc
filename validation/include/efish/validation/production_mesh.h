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

/// The default sizes with a coarser robot skin (electric.robot_skin_element_size_m), against the
/// same extrapolated values: what the skin's size costs in accuracy (reported, not judged).
struct SkinVariant {
  double skin_m = 0.0;
  std::vector<int> elements;                   ///< per pose, with the object
  std::vector<std::array<double, 3>> current;  ///< per pose: |I - limit| / |limit| of I1..I3
  std::vector<std::array<double, 3>> change;   ///< per pose: |dI/I - limit| of e1..e3
};

struct ProductionMeshStudy {
  electric::ElectricMeshing defaults;  ///< the scenario's default element sizes
  std::vector<double> scales;  ///< element sizes / the defaults, coarse to fine (1 is the default)
  std::vector<ProductionPose> poses;
  std::vector<SkinVariant> skins;  ///< skin 1.5, 2 and 3 times robot_element_m (not in quick)
};

/// Scales {2, 1, 1/2, 1/4} of `defaults` (quick: {1, 1/2, 1/4}, no skin variants); dense solves.
ProductionMeshStudy RunProductionMeshStudy(bool quick = false,
                                           const electric::ElectricMeshing& defaults = {});

/// Per pose, for each of e1..e3 with an object signal |dI/I| of at least 0.5 %: the error of
/// dI/I at the defaults below a tenth of the signal, with an observed order in [0.5, 4] (a
/// Richardson estimate that can be trusted).
std::vector<Verdict> Verdicts(const ProductionMeshStudy& study);

nlohmann::json ToJson(const ProductionMeshStudy& study);
std::string ToMarkdown(const ProductionMeshStudy& study);

}  // namespace efish::validation
