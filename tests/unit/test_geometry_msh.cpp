// The committed meshes (meshes/*.msh, made by python/lbfe/meshes.py) load in PETSc 3.18's DMPlex
// with the physical-group contract of meshes/README.md: "Cell Sets" = body tags, "Face Sets" = the
// face tags, and every boundary face of the interpolated mesh in exactly one Face Set.
#include <gtest/gtest.h>
#include <petscdmplex.h>

#include <map>
#include <string>

namespace {

struct Loaded {
  std::map<PetscInt, PetscInt> cells, faces;  // tag -> count
  PetscInt ncells = 0, boundary = 0, faces_in_sets = 0, boundary_in_no_set = 0;
};

Loaded Load(const std::string &file) {
  Loaded out;
  DM dm;
  const std::string path = std::string(LBFE_SOURCE_DIR) + "/meshes/" + file;
  EXPECT_EQ(DMPlexCreateGmshFromFile(PETSC_COMM_SELF, path.c_str(), PETSC_TRUE, &dm), 0) << path;
  PetscInt c0, c1, f0, f1;
  DMPlexGetHeightStratum(dm, 0, &c0, &c1);
  DMPlexGetHeightStratum(dm, 1, &f0, &f1);
  out.ncells = c1 - c0;
  DMLabel cells, faces;
  DMGetLabel(dm, "Cell Sets", &cells);
  DMGetLabel(dm, "Face Sets", &faces);
  EXPECT_TRUE(cells && faces) << file << ": no Cell Sets / Face Sets label";
  if (!cells || !faces) return out;
  for (PetscInt c = c0; c < c1; ++c) {
    PetscInt v;
    DMLabelGetValue(cells, c, &v);
    ++out.cells[v];
  }
  for (PetscInt f = f0; f < f1; ++f) {
    PetscInt support, v;
    DMPlexGetSupportSize(dm, f, &support);
    DMLabelGetValue(faces, f, &v);
    if (v >= 0) {
      ++out.faces[v];
      ++out.faces_in_sets;
    }
    if (support == 1) {
      ++out.boundary;
      out.boundary_in_no_set += v < 0;
    }
  }
  DMDestroy(&dm);
  return out;
}

TEST(GeometryMeshFiles, CantileversHaveBodyLateralClampTip) {
  for (const char *file : {"cantilever_n4.msh", "cantilever_n8.msh"}) {
    const Loaded m = Load(file);
    EXPECT_EQ(m.cells.size(), 1u) << file;
    EXPECT_EQ(m.cells.count(1), 1u) << file;
    EXPECT_EQ(m.cells.count(-1), 0u) << file << ": cells in no Cell Set";
    ASSERT_EQ(m.faces.size(), 3u) << file;
    for (PetscInt tag : {1001, 101, 102}) EXPECT_GT(m.faces.count(tag), 0u) << file << " tag " << tag;
    EXPECT_EQ(m.boundary_in_no_set, 0) << file;
    EXPECT_EQ(m.faces_in_sets, m.boundary) << file << ": an interior face in a Face Set";
  }
}

TEST(GeometryMeshFiles, CubeHasSixFaceSetsOfTags21To26) {
  const Loaded m = Load("cube.msh");
  EXPECT_EQ(m.cells.size(), 1u);
  EXPECT_EQ(m.cells.count(1), 1u);
  ASSERT_EQ(m.faces.size(), 6u);
  for (PetscInt tag = 21; tag <= 26; ++tag) EXPECT_GT(m.faces.count(tag), 0u) << tag;
  EXPECT_EQ(m.boundary_in_no_set, 0);
  EXPECT_EQ(m.faces_in_sets, m.boundary);
}

TEST(GeometryMeshFiles, StackAndSphereNumberTheirBodies) {
  const Loaded stack = Load("stack_staggered_n4.msh");  // 4 layers x 2 fibres
  ASSERT_EQ(stack.cells.size(), 8u);
  for (PetscInt k = 0; k < 8; ++k) {
    EXPECT_GT(stack.cells.count(1 + k), 0u) << k;
    for (PetscInt base : {1001, 2001, 3001}) EXPECT_GT(stack.faces.count(base + k), 0u) << base + k;
  }
  EXPECT_EQ(stack.faces.size(), 24u);
  EXPECT_EQ(stack.boundary_in_no_set, 0);
  EXPECT_EQ(stack.faces_in_sets, stack.boundary);
  const Loaded sphere = Load("sphere_n8.msh");
  EXPECT_EQ(sphere.cells.size(), 1u);
  ASSERT_EQ(sphere.faces.size(), 1u);
  EXPECT_EQ(sphere.faces.begin()->first, 1001);
  EXPECT_EQ(sphere.faces_in_sets, sphere.boundary);
}

}  // namespace
