// FE mesh input: the committed gmsh meshes load with their physical groups; a missing file, a
// truncated file, an unsupported MSH version and a missing physical group fail with a message
// naming the file and what is wrong.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "fem/mesh.h"

namespace {

const std::string kMeshes = std::string(LBFE_SOURCE_DIR) + "/meshes/";

// Runs LoadMesh with PETSc's error printing off; returns the error text ("" on success).
std::string LoadError(const std::string &path, const std::vector<lbfe::fem::PhysicalGroup> &groups) {
  DM dm = nullptr;
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  PetscErrorCode ierr = lbfe::fem::LoadMesh(PETSC_COMM_WORLD, path, groups, lbfe::fem::Partitioner::Metis, &dm);
  PetscPopErrorHandler();
  if (!ierr) {
    DMDestroy(&dm);
    return "";
  }
  const char *text = nullptr;
  char *specific = nullptr;
  PetscErrorMessage(ierr, &text, &specific);
  return specific ? specific : "unknown";
}

std::string WriteHead(const std::string &src, size_t bytes, const std::string &name) {
  std::ifstream in(src, std::ios::binary);
  std::string data(bytes, '\0');
  in.read(data.data(), (std::streamsize)bytes);
  const std::string out = testing::TempDir() + name;
  std::ofstream(out, std::ios::binary).write(data.data(), in.gcount());
  return out;
}

TEST(FemMesh, CommittedCubeLoadsWithItsSixFaceGroups) {
  DM dm;
  std::vector<lbfe::fem::PhysicalGroup> groups = {{3, 1, "body_0"}};
  for (PetscInt k = 0; k < 6; ++k) groups.push_back({2, 21 + k, "face"});
  ASSERT_EQ(lbfe::fem::LoadMesh(PETSC_COMM_WORLD, kMeshes + "cube.msh", groups, lbfe::fem::Partitioner::Metis, &dm), 0);
  PetscInt cells, faces, cstart, cend;
  ASSERT_EQ(lbfe::fem::CountTagged(dm, 3, 1, &cells), 0);
  DMPlexGetHeightStratum(dm, 0, &cstart, &cend);
  EXPECT_EQ(cells, cend - cstart) << "every tet is in body_0";
  EXPECT_GT(cells, 1000);
  for (PetscInt k = 0; k < 6; ++k) {
    ASSERT_EQ(lbfe::fem::CountTagged(dm, 2, 21 + k, &faces), 0);
    EXPECT_GT(faces, 10) << "face tag " << 21 + k;
  }
  DMDestroy(&dm);
}

TEST(FemMesh, MissingFileNamesTheFile) {
  const std::string msg = LoadError("/nonexistent/fibre.msh", {});
  EXPECT_NE(msg.find("/nonexistent/fibre.msh"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing or unreadable"), std::string::npos) << msg;
}

TEST(FemMesh, TruncatedFileIsReportedAsTruncated) {
  const std::string path = WriteHead(kMeshes + "cube.msh", 20000, "truncated.msh");
  const std::string msg = LoadError(path, {});
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST(FemMesh, FileCutInsideTheHeaderHasNoSections) {
  const std::string path = WriteHead(kMeshes + "cube.msh", 300, "header_only.msh");
  const std::string msg = LoadError(path, {});
  EXPECT_NE(msg.find("no $Nodes or no $Elements"), std::string::npos) << msg;
}

TEST(FemMesh, UnsupportedVersionAndNonMeshFilesAreRejected) {
  const std::string v3 = testing::TempDir() + "v3.msh";
  std::ofstream(v3) << "$MeshFormat\n3.0 0 8\n$EndMeshFormat\n";
  EXPECT_NE(LoadError(v3, {}).find("version '3.0'"), std::string::npos);
  const std::string txt = testing::TempDir() + "notes.msh";
  std::ofstream(txt) << "hello\n";
  EXPECT_NE(LoadError(txt, {}).find("not a gmsh MSH file"), std::string::npos);
}

TEST(FemMesh, MissingPhysicalGroupIsNamedWithTheTagsPresent) {
  const std::string msg = LoadError(kMeshes + "cube.msh", {{3, 1, "body_0"}, {2, 101, "clamp"}, {2, 102, "tip"}});
  EXPECT_NE(msg.find("cube.msh"), std::string::npos) << msg;
  EXPECT_NE(msg.find("clamp (2-D tag 101)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tip (2-D tag 102)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("21, 22, 23, 24, 25, 26"), std::string::npos) << msg;
}

}  // namespace
