// Surface meshes from Gmsh's MSH 4.1 ASCII format (docs/bem3d.md), so that users can bring CAD
// bodies: the 3-node triangles of the surface entities, grouped by their physical groups, each
// group one boundary with the kind and condition the caller gives it. Read from the format's
// description; the Gmsh library itself is not used.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "efish/bem3d/mesh.h"

namespace efish::bem3d {

/// What a physical group becomes.
struct GroupSpec {
  BoundaryKind kind = BoundaryKind::kMixed;
  ElementBc bc;                     ///< for kMixed: one condition for the whole group
  double conductivity_ratio = 1.0;  ///< kTransmission
  bool outer = false;               ///< the tank (water inside)
};

/// Reads the file; every physical surface group must have a spec and every spec a group. Each
/// group must be a closed, consistently oriented surface; one that faces away from the water is
/// turned round. Throws InputError naming the file and the line, the group or the edge.
Mesh ReadGmsh(const std::filesystem::path& path, const std::map<std::string, GroupSpec>& groups);

/// The same from text (`source` names it in messages).
Mesh ParseGmsh(const std::string& text, const std::string& source,
               const std::map<std::string, GroupSpec>& groups);

}  // namespace efish::bem3d
