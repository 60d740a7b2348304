// summary.json: required fields, figure/reference errors, NaN handling, atomic round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/summary.h"

namespace {

TEST(Summary, RoundTripKeepsFiguresReferencesAndErrors) {
  lbfe::Summary s;
  s.SetScene("poiseuille");
  s.Options()["lbm_tau"] = 0.8;
  s.Derived("nx", 32);
  s.Figure("drag", 4.3);
  s.Reference("drag", 4.292);
  s.Figure("steps", 1200);
  const std::string dir = "summary_test_out";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(s.Write(PETSC_COMM_SELF, dir + "/summary.json"), 0);
  nlohmann::json j;
  ASSERT_EQ(lbfe::Summary::Read(dir + "/summary.json", &j), 0);
  for (const char *key : {"scene", "status", "options", "user_options", "derived", "figures", "references", "errors",
                          "timings_s", "mpi_ranks", "petsc_version", "lbfe_revision", "started"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["scene"], "poiseuille");
  EXPECT_DOUBLE_EQ(j["options"]["lbm_tau"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(j["figures"]["drag"].get<double>(), 4.3);
  EXPECT_NEAR(j["errors"]["drag"].get<double>(), std::fabs(4.3 - 4.292) / 4.292, 1e-15);
  EXPECT_FALSE(j["errors"].contains("steps"));  // no reference, no error
  EXPECT_TRUE(std::string(j["petsc_version"]).find("3.18") != std::string::npos);
  // No temporary file is left behind.
  int files = 0;
  for (auto &e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(Summary, NonFiniteFiguresAreNullAndListed) {
  lbfe::Summary s;
  s.Figure("bad", std::nan(""));
  s.Figure("good", 1.0);
  nlohmann::json j = nlohmann::json::parse(s.Dump());
  EXPECT_TRUE(j["figures"]["bad"].is_null());
  ASSERT_TRUE(j.contains("non_finite"));
  EXPECT_EQ(j["non_finite"][0], "bad");
}

TEST(Summary, RewriteReplacesWholeFile) {
  const std::string path = "summary_test_out2/summary.json";
  std::filesystem::remove_all("summary_test_out2");
  lbfe::Summary a;
  a.Extra("big", std::string(100000, 'x'));
  ASSERT_EQ(a.Write(PETSC_COMM_SELF, path), 0);
  lbfe::Summary b;
  b.SetScene("small");
  ASSERT_EQ(b.Write(PETSC_COMM_SELF, path), 0);
  nlohmann::json j;
  ASSERT_EQ(lbfe::Summary::Read(path, &j), 0);  // parses: no tail of the larger file remains
  EXPECT_EQ(j["scene"], "small");
}

TEST(Summary, ReadReportsMalformedJson) {
  std::filesystem::create_directories("summary_test_out3");
  std::ofstream("summary_test_out3/summary.json") << "{\"scene\": \"x\", ";
  nlohmann::json j;
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  EXPECT_NE(lbfe::Summary::Read("summary_test_out3/summary.json", &j), 0);
  EXPECT_NE(lbfe::Summary::Read("summary_test_out3/none.json", &j), 0);
  PetscPopErrorHandler();
}

}  // namespace
