// OptionsBlock: defaults, values, range errors, unknown choices, and the unused-option check.
#include <gtest/gtest.h>

#include "core/options.h"

namespace {

struct Silence {
  Silence() { PetscPushErrorHandler(PetscReturnErrorHandler, nullptr); }
  ~Silence() { PetscPopErrorHandler(); }
};

TEST(Options, RecordsDefaultsAndGivenValues) {
  PetscOptionsSetValue(nullptr, "-t_given", "7");
  nlohmann::json rec;
  lbfe::OptionsBlock o(PETSC_COMM_SELF, "test", &rec);
  PetscInt given = 1, dflt = 3;
  PetscReal r = 0.25;
  ASSERT_EQ(o.Begin(), 0);
  ASSERT_EQ(o.Int("-t_given", "h", &given), 0);
  ASSERT_EQ(o.Int("-t_default", "h", &dflt), 0);
  ASSERT_EQ(o.Real("-t_real", "h", &r), 0);
  ASSERT_EQ(o.End(), 0);
  EXPECT_EQ(given, 7);
  EXPECT_EQ(dflt, 3);
  EXPECT_EQ(rec["t_given"], 7);
  EXPECT_EQ(rec["t_default"], 3);
  EXPECT_DOUBLE_EQ(rec["t_real"].get<double>(), 0.25);
  EXPECT_TRUE(o.WasSet("-t_given"));
  EXPECT_FALSE(o.WasSet("-t_default"));
  PetscOptionsClearValue(nullptr, "-t_given");
}

TEST(Options, OutOfRangeRealFails) {
  PetscOptionsSetValue(nullptr, "-t_tau", "0.4");
  lbfe::OptionsBlock o(PETSC_COMM_SELF, "test", nullptr);
  PetscReal tau = 1.0;
  Silence s;
  ASSERT_EQ(o.Begin(), 0);
  EXPECT_EQ(o.Real("-t_tau", "relaxation time", &tau, 0.5, PETSC_MAX_REAL, true), PETSC_ERR_ARG_OUTOFRANGE);
  o.End();
  PetscOptionsClearValue(nullptr, "-t_tau");
}

TEST(Options, UnknownChoiceFails) {
  PetscOptionsSetValue(nullptr, "-t_collision", "mrt");
  lbfe::OptionsBlock o(PETSC_COMM_SELF, "test", nullptr);
  PetscInt idx = 0;
  Silence s;
  ASSERT_EQ(o.Begin(), 0);
  EXPECT_EQ(o.Choice("-t_collision", "collision", {"bgk", "trt"}, &idx), PETSC_ERR_ARG_OUTOFRANGE);
  o.End();
  PetscOptionsClearValue(nullptr, "-t_collision");
}

TEST(Options, ChoiceSelects) {
  PetscOptionsSetValue(nullptr, "-t_collision2", "trt");
  nlohmann::json rec;
  lbfe::OptionsBlock o(PETSC_COMM_SELF, "test", &rec);
  PetscInt idx = 0;
  ASSERT_EQ(o.Begin(), 0);
  ASSERT_EQ(o.Choice("-t_collision2", "collision", {"bgk", "trt"}, &idx), 0);
  o.End();
  EXPECT_EQ(idx, 1);
  EXPECT_EQ(rec["t_collision2"], "trt");
  PetscOptionsClearValue(nullptr, "-t_collision2");
}

TEST(Options, MistypedOptionIsReported) {
  lbfe::OptionsBlock o(PETSC_COMM_SELF, "test", nullptr);
  PetscInt n = 8;
  ASSERT_EQ(o.Begin(), 0);
  ASSERT_EQ(o.Int("-t_n", "nodes", &n), 0);
  o.End();
  EXPECT_EQ(lbfe::CheckAllOptionsUsed(PETSC_COMM_SELF), 0);
  PetscOptionsSetValue(nullptr, "-t_nn", "16");  // a typo of -t_n
  {
    Silence s;
    EXPECT_EQ(lbfe::CheckAllOptionsUsed(PETSC_COMM_SELF), PETSC_ERR_ARG_WRONG);
  }
  PetscOptionsClearValue(nullptr, "-t_nn");
  EXPECT_EQ(lbfe::CheckAllOptionsUsed(PETSC_COMM_SELF), 0);
}

TEST(Options, LazyViewerOptionsPassTheEarlyCheckButNotTheFinalOne) {
  PetscOptionsSetValue(nullptr, "-t_ksp_converged_reason", nullptr);
  EXPECT_EQ(lbfe::CheckAllOptionsUsed(PETSC_COMM_SELF, false), 0);
  {
    Silence s;
    EXPECT_EQ(lbfe::CheckAllOptionsUsed(PETSC_COMM_SELF, true), PETSC_ERR_ARG_WRONG);
  }
  PetscOptionsClearValue(nullptr, "-t_ksp_converged_reason");
}

}  // namespace
