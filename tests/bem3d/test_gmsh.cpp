// Gmsh MSH 4.1 ASCII surfaces: a valid octahedron, and each kind of bad input refused with the
// file, the line or the group.
#include "efish/bem3d/gmsh.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "efish/bem3d/solver.h"
#include "efish/core/error.h"

namespace efish::bem3d {
namespace {

// An octahedron of radius 1 (6 nodes, 8 triangles) on surface entity 1, physical group 5 "ball".
std::string Octahedron(const std::string& triangles, const std::string& physical = "1 5",
                       int count = 8) {
  return "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"
         "$PhysicalNames\n1\n2 5 \"ball\"\n$EndPhysicalNames\n"
         "$Entities\n0 0 1 0\n1 -1 -1 -1 1 1 1 " +
         physical +
         " 0\n$EndEntities\n"
         "$Nodes\n1 6 1 6\n2 1 0 6\n1\n2\n3\n4\n5\n6\n"
         "1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n$EndNodes\n"
         "$Elements\n1 " +
         std::to_string(count) + " 1 " + std::to_string(count) + "\n2 1 2 " +
         std::to_string(count) + "\n" + triangles + "$EndElements\n";
}
// Outward-facing triangles (normals out of the octahedron).
const std::string kFaces =
    "1 1 3 5\n2 3 2 5\n3 2 4 5\n4 4 1 5\n5 3 1 6\n6 2 3 6\n7 4 2 6\n8 1 4 6\n";

const std::map<std::string, GroupSpec> kBall = {
    {"ball", GroupSpec{BoundaryKind::kMixed, ElementBc{Bc::kDirichlet, 1.0, 0}, 1.0, false}}};

std::string ErrorOf(const std::string& text, const std::map<std::string, GroupSpec>& g = kBall) {
  try {
    ParseGmsh(text, "body.msh", g);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A count the file cannot hold is refused naming its line, before anything is allocated (the
// fuzz target found 99999999999 nodes ending in std::length_error, -1 in a vector of 2^64).
TEST(Gmsh, CountsBeyondTheFileAreRefused) {
  std::string text = Octahedron(kFaces);
  const std::string block = "2 1 0 6\n";
  const std::size_t at = text.find(block);
  ASSERT_NE(at, std::string::npos);
  for (const char* n : {"99999999999", "-1"}) {
    std::string bad = text;
    bad.replace(at, block.size(), std::string("2 1 0 ") + n + "\n");
    const std::string e = ErrorOf(bad);
    EXPECT_EQ(e.rfind(std::string("body.msh:14: the number of nodes in the block is ") + n +
                          ": expected 0 to the ",
                      0),
              0u)
        << e;
  }
}

TEST(Gmsh, ReadsAClosedSurfaceAndTurnsItToFaceTheWater) {
  const Mesh mesh = ParseGmsh(Octahedron(kFaces), "body.msh", kBall);
  ASSERT_EQ(mesh.size(), 8);
  ASSERT_EQ(mesh.boundaries.size(), 1u);
  EXPECT_EQ(mesh.boundaries[0].name, "ball");
  // Its triangles were outward; a body's must face into it, out of the water.
  for (int t = 0; t < mesh.size(); ++t) {
    const Facet f = mesh.FacetOf(t);
    EXPECT_LT(f.normal.dot(f.centroid), 0.0);
  }
  // An electrode to infinity: the current of a body of about the sphere's size.
  SolveOptions o;
  o.infinity = Infinity::kGrounded;
  const double I = -ElectrodeCurrents(mesh, SolveDense(mesh, o), 1.0)[0];
  EXPECT_GT(I, 4 * kPi * 0.5);  // between the inscribed and the circumscribed spheres'
  EXPECT_LT(I, 4 * kPi * 1.0);
}

TEST(Gmsh, RefusesBadInputWithTheReason) {
  auto has = [](const std::string& what, const std::string& part) {
    EXPECT_NE(what.find(part), std::string::npos) << what;
  };
  // An open surface: one triangle missing.
  has(ErrorOf(Octahedron(kFaces.substr(0, kFaces.rfind("8 ")), "1 5", 7)), "open");
  // One triangle the other way round.
  std::string flipped = kFaces;
  flipped.replace(flipped.find("1 1 3 5"), 7, "1 3 1 5");
  has(ErrorOf(Octahedron(flipped)), "same direction");
  // A group without a spec, a spec without a group.
  has(ErrorOf(Octahedron(kFaces), {{"tank", {}}}),
      "no physical surface group named 'tank' in the file (its surface groups: 'ball')");
  std::map<std::string, GroupSpec> both = kBall;
  both["tank"] = GroupSpec{};
  has(ErrorOf(Octahedron(kFaces), both), "no physical surface group named 'tank'");
  // A surface with no physical group.
  has(ErrorOf(Octahedron(kFaces, "0")), "belongs to no physical group");
  // A bad number names its line (the fifth node's coordinates are on line 25).
  std::string text = Octahedron(kFaces);
  text.replace(text.find("0 0 1\n"), 5, "0 0 x");
  has(ErrorOf(text), "body.msh:25: expected a node coordinate");
  // Not MSH 4.1 ASCII, not a file.
  std::string v2 = Octahedron(kFaces);
  v2.replace(v2.find("4.1 0 8"), 7, "2.2 0 8");
  has(ErrorOf(v2), "MSH version 2.2 is not read");
  has(ErrorOf("hello\n"), "body.msh:1: expected a section");
  try {
    ReadGmsh(std::filesystem::temp_directory_path(), kBall);
    ADD_FAILURE() << "a folder was read";
  } catch (const InputError& e) {
    has(e.what(), "not a regular file");
  }
  try {
    ReadGmsh(std::filesystem::temp_directory_path() / "efish_no_such.msh", kBall);
    ADD_FAILURE() << "a missing file was read";
  } catch (const InputError& e) {
    has(e.what(), "efish_no_such.msh: no such file");
  }
}

}  // namespace
}  // namespace efish::bem3d
