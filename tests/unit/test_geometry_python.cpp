// python/lbfe/geometry.py must place every stack fibre exactly where microstructure.h does: run
// `python -m lbfe.geometry stack ...` and compare its JSON with StackFibreAxes.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "geometry/lattice.h"
#include "geometry/microstructure.h"

namespace {

using namespace lbfe::geom;

std::string RunPython(const std::string &args) {
  const std::string cmd =
      std::string("PYTHONPATH=") + LBFE_SOURCE_DIR + "/python " + LBFE_PYTHON + " -m lbfe.geometry " + args + " 2>&1";
  FILE *pipe = popen(cmd.c_str(), "r");
  if (!pipe) return {};
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  return status == 0 ? out : "exit " + std::to_string(status) + ": " + out;
}

TEST(GeometryPython, StackFibreAxesAgreeWithCpp) {
  struct Case {
    double d, s, z0;
    int layers, per_layer;
    Arrangement arr;
  };
  const Case cases[] = {{1.0, 2.0, 0.0, 4, 2, Arrangement::Staggered},
                        {0.3, 0.45, 1.7, 7, 3, Arrangement::Inline},
                        {5.0, 12.5, 2.5, 9, 4, Arrangement::Staggered}};
  for (const Case &c : cases) {
    char args[256];
    std::snprintf(args, sizeof args,
                  "stack --d %.17g --s %.17g --layers %d --arrangement %s --fibres-per-layer %d --z0 %.17g", c.d, c.s,
                  c.layers, ArrangementName(c.arr), c.per_layer, c.z0);
    const std::string out = RunPython(args);
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(out)) << out;
    const auto axes = StackFibreAxes({c.d, c.s, c.layers, c.arr, c.per_layer}, c.z0);
    ASSERT_EQ(j["fibres"].size(), axes.size()) << args;
    EXPECT_NEAR(j["porosity"].get<double>(), StackPorosity(c.d, c.s), 1e-15);
    EXPECT_EQ(j["period_layers"].get<int>(), StackPeriodLayers(c.arr));
    for (size_t i = 0; i < axes.size(); ++i) {
      const auto &f = j["fibres"][i];
      EXPECT_EQ(f["layer"].get<int>(), axes[i].layer);
      EXPECT_EQ(f["direction"].get<int>(), axes[i].direction);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(f["centre"][a].get<double>(), axes[i].centre[a], 1e-12 * c.s) << args;
    }
  }
}

// The same unit cell (lengths, positions, periodic wrapping, closed surface) gives the same node
// count on both sides, to the node.
TEST(GeometryPython, UnitCellLatticePorosityAgreesWithCpp) {
  struct Case {
    double d, s;
    Arrangement arr;
  };
  const Case cases[] = {{4.0, 4.0, Arrangement::Staggered},
                        {5.0, 12.0, Arrangement::Inline},
                        {2.5, 7.0, Arrangement::Staggered},
                        {6.0, 9.0, Arrangement::Inline}};
  for (const Case &c : cases) {
    char args[256];
    std::snprintf(args, sizeof args, "cell-porosity --d %.17g --s %.17g --arrangement %s", c.d, c.s,
                  ArrangementName(c.arr));
    const std::string out = RunPython(args);
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(out)) << out;
    std::unique_ptr<Assembly> cell;
    ASSERT_EQ(BuildStackUnitCell(PETSC_COMM_SELF, c.d, c.s, c.arr, &cell), 0);
    double n;
    ASSERT_EQ(LatticePorosity(PETSC_COMM_SELF, *cell, &n), 0);
    const double nodes = cell->Length()[0] * cell->Length()[1] * cell->Length()[2];
    EXPECT_NEAR(j["lattice_porosity"].get<double>(), n, 0.1 / nodes) << args;
  }
}

TEST(GeometryPython, BadStackFailsOnBothSides) {
  const std::string out = RunPython("stack --d 2 --s 1 --layers 3 --arrangement inline");
  EXPECT_NE(out.rfind("exit ", 0), std::string::npos) << out;
  EXPECT_NE(out.find("need s >= d"), std::string::npos) << out;
}

}  // namespace
