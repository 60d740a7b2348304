// The FE unit tests' cube (meshes/cube.msh, one body, face x = 0 tagged 21): a solid on it, with
// that face clamped when asked.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "fem/elasticity.h"
#include "fem/mesh.h"

namespace lbfe::test {

inline void BuildCube(fem::ElasticSolid *solid, const fem::Material &material, bool clamp_x0) {
  DM dm;
  ASSERT_EQ(fem::LoadMesh(PETSC_COMM_WORLD, std::string(LBFE_SOURCE_DIR) + "/meshes/cube.msh",
                          {{3, 1, "body_0"}, {2, 21, "face_x0"}}, fem::Partitioner::Metis, &dm),
            0);
  ASSERT_EQ(solid->Setup(dm, material), 0);
  if (clamp_x0) {
    ASSERT_EQ(solid->AddDirichlet(21, {true, true, true}), 0);
  }
}

}  // namespace lbfe::test
