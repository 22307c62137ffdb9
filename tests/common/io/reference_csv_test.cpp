// A user trajectory from CSV.
#include "io/reference_csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace pam::io {
namespace {

namespace fs = std::filesystem;

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(PAM_TEST_DATA_DIR) / "io_reference_csv_test";
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream out(path, std::ios::trunc);
  out << text;
  return path;
}

std::string csv_error_of(const std::string& path) {
  try {
    load_reference_csv(path);
  } catch (const CsvError& e) {
    return e.what();
  }
  return "";
}

TEST(ReferenceCsv, TwoColumnsDeriveVelocityAndAcceleration) {
  // x = t^2 at t = 0..4: v = [1, 2, 4, 6, 7], a = [1, 1.5, 2, 1.5, 1]
  const std::string path = write_temp("two_columns.csv", "time,angle\n0,0\n1,1\n2,4\n3,9\n4,16\n");
  const auto r = load_reference_csv(path);
  EXPECT_DOUBLE_EQ(r->start_time(), 0.0);
  EXPECT_DOUBLE_EQ(r->end_time(), 4.0);
  EXPECT_NEAR(r->at(1.5).x1d, 2.5, 1e-12);   // linear between 1 and 4
  EXPECT_NEAR(r->at(2.0).x2d, 4.0, 1e-12);   // (9 - 1) / 2
  EXPECT_NEAR(r->at(2.0).x1dd, 2.0, 1e-12);  // (6 - 2) / 2
  fs::remove(path);
}

TEST(ReferenceCsv, ThreeColumnsTakeTheGivenVelocity) {
  // v given as 10 * t; a = diff(v): (20 - 0)/2 = 10 at t = 1
  const std::string path = write_temp("three_columns.csv", "t,x,v\n0,0,0\n1,1,10\n2,4,20\n");
  const auto r = load_reference_csv(path);
  EXPECT_NEAR(r->at(0.5).x2d, 5.0, 1e-12);
  EXPECT_NEAR(r->at(1.0).x1dd, 10.0, 1e-12);
  fs::remove(path);
}

TEST(ReferenceCsv, FourColumnsTakeEverythingAsGiven) {
  const std::string path = write_temp("four_columns.csv", "t,x,v,a\n0,1,2,3\n1,2,4,-3\n");
  const auto r = load_reference_csv(path);
  const math::ReferenceSample s = r->at(0.5);
  EXPECT_NEAR(s.x1d, 1.5, 1e-12);
  EXPECT_NEAR(s.x2d, 3.0, 1e-12);
  EXPECT_NEAR(s.x1dd, 0.0, 1e-12);
  fs::remove(path);
}

TEST(ReferenceCsv, SkipsCommentsBlankLinesAndCarriageReturns) {
  const std::string path = write_temp("comments.csv", "# a trajectory\r\ntime,angle\r\n\r\n0,0\r\n# mid\r\n2,1\r\n");
  const auto r = load_reference_csv(path);
  EXPECT_NEAR(r->at(1.0).x1d, 0.5, 1e-12);
  fs::remove(path);
}

TEST(ReferenceCsv, ABadNumberNamesTheLine) {
  const std::string path = write_temp("bad_number.csv", "time,angle\n0,0\n1,abc\n2,1\n");
  const std::string m = csv_error_of(path);
  EXPECT_NE(m.find(path + ":3"), std::string::npos) << m;
  EXPECT_NE(m.find("abc"), std::string::npos) << m;
  fs::remove(path);
}

TEST(ReferenceCsv, AMissingFileIsACsvError) {
  const std::string m = csv_error_of((fs::path(PAM_TEST_DATA_DIR) / "no_such_trajectory.csv").string());
  EXPECT_NE(m.find("no_such_trajectory.csv"), std::string::npos) << m;
}

TEST(ReferenceCsv, OneOrFiveColumnsAreRejected) {
  const std::string one = write_temp("one_column.csv", "time\n0\n1\n");
  EXPECT_NE(csv_error_of(one).find("2 to 4 columns"), std::string::npos);
  const std::string five = write_temp("five_columns.csv", "a,b,c,d,e\n0,0,0,0,0\n1,1,1,1,1\n");
  EXPECT_NE(csv_error_of(five).find("2 to 4 columns"), std::string::npos);
  fs::remove(one);
  fs::remove(five);
}

TEST(ReferenceCsv, ARaggedRowNamesTheLine) {
  const std::string path = write_temp("ragged.csv", "time,angle\n0,0\n1,1,5\n");
  const std::string m = csv_error_of(path);
  EXPECT_NE(m.find(":3"), std::string::npos) << m;
  fs::remove(path);
}

TEST(ReferenceCsv, NonIncreasingTimesAreACsvError) {
  const std::string path = write_temp("non_increasing.csv", "time,angle\n0,0\n1,1\n1,2\n");
  const std::string m = csv_error_of(path);
  EXPECT_NE(m.find("strictly increasing"), std::string::npos) << m;
  fs::remove(path);
}

TEST(ReferenceCsv, AHeaderOnlyFileHasNoDataRows) {
  const std::string path = write_temp("header_only.csv", "time,angle\n");
  EXPECT_NE(csv_error_of(path).find("no data rows"), std::string::npos);
  fs::remove(path);
}

}  // namespace
}  // namespace pam::io
