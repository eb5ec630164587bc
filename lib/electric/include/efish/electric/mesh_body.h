// Bodies from Gmsh surface files in the 3-D model (docs/bem3d.md): the file's one physical group
// read as a closed surface, scaled and placed in the tank, with the boundary kind of its
// material; and the convex hull of its plan view for the 2-D checks (contacts, overlap).
#pragma once

#include "efish/bem3d/mesh.h"
#include "efish/model/scene.h"

namespace efish::electric {

/// The placed surface: insulating (Neumann), floating (perfect conductor) or transmission.
/// Throws InputError naming the file (and its line, group or edge) for a bad surface.
bem3d::Mesh ReadMeshBody(const model::MeshBody& body, model::Material material,
                         double conductivity_ratio, const std::string& name);

/// The convex hull of the surface's vertices seen from above (counter-clockwise).
model::Shape PlanHull(const bem3d::Mesh& mesh);

}  // namespace efish::electric
