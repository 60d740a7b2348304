// FE mesh input: the committed gmsh meshes load with their physical groups; a missing file, a
// truncated file, an unsupported MSH version, a missing physical group, a malformed node or
// element line, and what else PETSc's reader raises on rank 0 alone or crashes on (a repeated node
// tag, a block of an undefined entity, an element type it does not read, sections out of its
// order), in ASCII and binary files, fail with a message naming the file, the place and what is
// wrong.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>

#include "fem/mesh.h"
#include "fem/msh_file.h"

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

TEST(FemMesh, FileCutBeforeItsSectionsIsRefused) {
  // 300 bytes end inside $Entities: a truncated file.
  std::string msg = LoadError(WriteHead(kMeshes + "cube.msh", 300, "header_only.msh"), {});
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  const std::string none = testing::TempDir() + "no_sections.msh";
  std::ofstream(none) << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  msg = LoadError(none, {});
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

// cube.msh with line `index` (0-based) of its text replaced by f(old line).
template <class F>
std::string EditCube(const std::string &name, F edit) {
  std::ifstream in(kMeshes + "cube.msh");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  edit(&lines);
  const std::string out = testing::TempDir() + name;
  std::ofstream o(out);
  for (const auto &l : lines) o << l << "\n";
  return out;
}

// Index of the first line of the first element block of gmsh type `type` (after its header).
size_t FirstElementOfType(const std::vector<std::string> &lines, int type) {
  size_t i = std::find(lines.begin(), lines.end(), "$Elements") - lines.begin() + 2;
  for (;;) {
    std::istringstream h(lines[i]);
    int dim, entity, t, n;
    h >> dim >> entity >> t >> n;
    if (t == type) return i + 1;
    i += 1 + n;
  }
}

TEST(FemMesh, ElementNamingAMissingNodeIsRefusedWithItsLine) {
  // PETSc's reader does not check node tags: this file crashed it (SEGV, summary.json "running").
  size_t at = 0;
  const std::string path = EditCube("badnode.msh", [&](std::vector<std::string> *l) {
    at = FirstElementOfType(*l, 4);
    std::istringstream s((*l)[at]);
    std::string tag, a, b, c, d;
    s >> tag >> a >> b >> c >> d;
    (*l)[at] = tag + " " + a + " 999999 " + c + " " + d;
  });
  const std::string msg = LoadError(path, {});
  EXPECT_NE(msg.find("line " + std::to_string(at + 1) + ": element"), std::string::npos) << msg;
  EXPECT_NE(msg.find("names node 999999, which the $Nodes section does not define"), std::string::npos) << msg;
}

TEST(FemMesh, MalformedCoordinatesAndElementSizesAreRefused) {
  // PETSc raised "Conversion error" on rank 0 alone: rank 1 waited for ever.
  const std::string coords = EditCube("badcoord.msh", [](std::vector<std::string> *l) {
    const size_t i = std::find(l->begin(), l->end(), "$Nodes") - l->begin();
    std::istringstream h((*l)[i + 2]);
    int dim, entity, param, n;
    h >> dim >> entity >> param >> n;
    (*l)[i + 3 + n] = "0.1 abc 0.3";
  });
  std::string msg = LoadError(coords, {});
  EXPECT_NE(msg.find("node coordinates are not three finite numbers ('0.1 abc 0.3')"), std::string::npos) << msg;
  const std::string short_tet = EditCube("shorttet.msh", [](std::vector<std::string> *l) {
    std::string &e = (*l)[FirstElementOfType(*l, 4)];
    std::istringstream s(e);
    std::string tag, a, b, c;
    s >> tag >> a >> b >> c;
    e = tag + " " + a + " " + b + " " + c;  // the fourth node dropped
  });
  msg = LoadError(short_tet, {});
  EXPECT_NE(msg.find("of gmsh type 4 has 3 nodes, not 4"), std::string::npos) << msg;
}

TEST(FemMesh, Msh22IsCheckedLikewise) {
  const std::string ok = testing::TempDir() + "tet22.msh", bad = testing::TempDir() + "tet22_bad.msh";
  const std::string head = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
  std::ofstream(ok) << head << "$EndNodes\n$Elements\n1\n1 4 2 1 1 1 2 3 4\n$EndElements\n";
  std::ofstream(bad) << head << "$EndNodes\n$Elements\n2\n1 4 2 1 1 1 2 3 4\n$EndElements\n";
  lbfe::fem::MshCounts counts;
  EXPECT_EQ(lbfe::fem::CheckMshFile(ok, &counts), "");
  EXPECT_EQ(counts.nodes, 4);
  EXPECT_EQ(counts.elements, 1);
  EXPECT_NE(lbfe::fem::CheckMshFile(bad, &counts).find("declares 2 elements, it holds 1"), std::string::npos);
}

// A one-tetrahedron binary MSH file, as gmsh writes one (version "2.2" or "4.1", 8-byte sizes), in
// physical volume 1; its element names node `second` second (2 is right).
std::string BinaryTet(const std::string &name, const std::string &version, std::int64_t second) {
  const std::string path = testing::TempDir() + name;
  std::ofstream o(path, std::ios::binary);
  auto put = [&](auto v) { o.write(reinterpret_cast<const char *>(&v), sizeof v); };
  const double x[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::int64_t nodes[4] = {1, second, 3, 4};
  o << "$MeshFormat\n" << version << " 1 8\n";
  put(std::int32_t(1));
  o << "\n$EndMeshFormat\n";
  if (version == "2.2") {
    o << "$Nodes\n4\n";
    for (int k = 0; k < 4; ++k) {
      put(std::int32_t(k + 1));
      for (double c : x[k]) put(c);
    }
    o << "\n$EndNodes\n$Elements\n1\n";
    for (std::int32_t v : {4, 1, 2, 1, 1, 1}) put(v);  // type, count, tags; id, physical, elementary
    for (std::int64_t n : nodes) put(std::int32_t(n));
  } else {
    o << "$Entities\n";
    for (std::uint64_t n : {0, 0, 0, 1}) put(n);
    put(std::int32_t(1));
    for (double b : {0, 0, 0, 1, 1, 1}) put(b);
    put(std::uint64_t(1));  // one physical tag, 1
    put(std::int32_t(1));
    put(std::uint64_t(0));  // no bounding surfaces
    o << "\n$EndEntities\n$Nodes\n";
    for (std::uint64_t n : {1, 4, 1, 4}) put(n);
    for (std::int32_t v : {3, 1, 0}) put(v);
    put(std::uint64_t(4));
    for (std::uint64_t t : {1, 2, 3, 4}) put(t);
    for (const auto &p : x)
      for (double c : p) put(c);
    o << "\n$EndNodes\n$Elements\n";
    for (std::uint64_t n : {1, 1, 1, 1}) put(n);
    for (std::int32_t v : {3, 1, 4}) put(v);
    put(std::uint64_t(1));
    put(std::uint64_t(1));
    for (std::int64_t n : nodes) put(std::uint64_t(n));
  }
  o << "\n$EndElements\n";
  return path;
}

TEST(FemMesh, BinaryFilesAreCheckedWhole) {
  for (const std::string version : {"2.2", "4.1"}) {
    // What the check passes, PETSc reads.
    const std::string ok = BinaryTet("tet_bin.msh", version, 2);
    EXPECT_EQ(LoadError(ok, {{3, 1, "body"}}), "") << version;
    lbfe::fem::MshCounts counts;
    EXPECT_EQ(lbfe::fem::CheckMshFile(ok, &counts), "") << version;
    EXPECT_EQ(counts.nodes, 4);
    EXPECT_EQ(counts.elements, 1);
    // A node tag the file lacks: PETSc indexes its node map with it.
    std::string msg = LoadError(BinaryTet("tet_bin_bad.msh", version, 99), {});
    EXPECT_NE(msg.find("(binary) at byte "), std::string::npos) << msg;
    EXPECT_NE(msg.find("element 1 names node 99, which the $Nodes section does not define"), std::string::npos) << msg;
    std::ifstream in(ok, std::ios::binary);
    const std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (size_t cut : {whole.size() / 2, whole.size() - 14}) {  // inside the nodes; $EndElements cut
      msg = LoadError(WriteHead(ok, cut, "tet_bin_cut.msh"), {});
      EXPECT_NE(msg.find("is truncated"), std::string::npos) << version << " at " << cut << ": " << msg;
    }
  }
}

TEST(FemMesh, WhatPetscsReaderChokesOnIsRefused) {
  const std::vector<std::pair<std::string, std::function<void(std::vector<std::string> *)>>> cases = {
      {"node tag 1 is defined twice in $Nodes",
       [](std::vector<std::string> *l) {
         const size_t i = std::find(l->begin(), l->end(), "0 2 0 1") - l->begin();
         (*l)[i + 1] = "1";
       }},
      {"a block of entity 7 of dimension 3, which the $Entities section does not define",
       [](std::vector<std::string> *l) { (*l)[FirstElementOfType(*l, 4) - 1].replace(0, 3, "3 7"); }},
      {"gmsh element type 20 is not one lbfe reads",
       [](std::vector<std::string> *l) { (*l)[FirstElementOfType(*l, 4) - 1].replace(4, 1, "20"); }},
      {"parametric coordinates",
       [](std::vector<std::string> *l) {
         const size_t i = std::find(l->begin(), l->end(), "$Nodes") - l->begin();
         (*l)[i + 2] = "0 1 1 1";
       }},
      {"expected $Entities here: PETSc reads",  // PETSc 3.18 reads no Neper $MeshVersion either
       [](std::vector<std::string> *l) {
         const size_t i = std::find(l->begin(), l->end(), "$EndMeshFormat") - l->begin();
         l->insert(l->begin() + (long)i + 1, {"$MeshVersion", "2.2.0", "$EndMeshVersion"});
       }},
      {"expected $Entities here: PETSc reads",
       [](std::vector<std::string> *l) {
         const size_t i = std::find(l->begin(), l->end(), "$Entities") - l->begin();
         l->insert(l->begin() + (long)i, {"$Other", "$EndOther"});
       }},
  };
  for (const auto &[message, edit] : cases) {
    const std::string msg = LoadError(EditCube("edited.msh", edit), {});
    EXPECT_NE(msg.find(message), std::string::npos) << msg;
  }
  const std::string sparse = testing::TempDir() + "sparse22.msh";
  std::ofstream(sparse) << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n"
                           "2000000000 0 0 1\n$EndNodes\n$Elements\n1\n1 4 2 1 1 1 2 3 2000000000\n$EndElements\n";
  EXPECT_NE(LoadError(sparse, {}).find("node tags span 2000000000 numbers"), std::string::npos);
  const std::string periodic = testing::TempDir() + "periodic22.msh";
  std::ofstream(periodic)
      << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 "
         "1\n$EndNodes\n$Elements\n1\n1 4 2 1 1 1 2 3 4\n$EndElements\n$Periodic\n0\n$EndPeriodic\n";
  EXPECT_NE(LoadError(periodic, {}).find("has a $Periodic section"), std::string::npos);
  // No element in a physical group (2.2: physical tag 0).
  const std::string untagged = testing::TempDir() + "untagged22.msh";
  std::ofstream(untagged) << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 "
                             "1\n$EndNodes\n$Elements\n1\n1 4 2 0 0 1 2 3 4\n$EndElements\n";
  EXPECT_NE(LoadError(untagged, {}).find("no element is in a physical group"), std::string::npos);
}

TEST(FemMesh, CommittedMeshesPassTheFileChecksQuickly) {
  for (const char *name :
       {"cube.msh", "cantilever_n4.msh", "cantilever_n8.msh", "sphere_n8.msh", "stack_staggered_n4.msh"}) {
    lbfe::fem::MshCounts counts;
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(lbfe::fem::CheckMshFile(kMeshes + name, &counts), "") << name;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GT(counts.nodes, 0) << name;
    EXPECT_GT(counts.elements, counts.nodes) << name;
    std::printf("%s: %.0f nodes, %.0f elements, checked in %.3f s\n", name, counts.nodes, counts.elements, s);
  }
}

}  // namespace
