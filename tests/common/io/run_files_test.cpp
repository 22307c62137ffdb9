// summary.csv and iteration_K.csv of a run folder.
#include "io/run_files.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace pam::io {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  const fs::path dir = fs::path(PAM_TEST_DATA_DIR) / "io_run_files_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  return cells;
}

math::IterationMetrics row(std::uint32_t k) {
  math::IterationMetrics m;
  m.iteration = k;
  m.J = 0.125 * k;
  m.constraint_ok = k % 2 == 1;
  m.theorem_bound_ok = k != 2;
  m.max_abs_e1 = 0.5;
  m.max_abs_e1_after_settle = 0.0625;
  m.rms_e1 = 0.25;
  m.max_abs_u = 3.75;
  m.rms_u = 1.5;
  m.valve_clipped_samples = 10u * k;
  return m;
}

TEST(SummaryCsv, HeaderIsExactlyTheDocumentedOne) {
  EXPECT_STREQ(kSummaryHeader,
               "iteration,J,constraint_ok,theorem_bound_ok,max_abs_e1,max_abs_e1_after_2s,rms_e1,max_abs_u,"
               "rms_u,valve_clipped_samples");
}

TEST(SummaryCsv, WriteThenReadRoundTrips) {
  const std::string path = temp_path("round_trip_summary.csv");
  const std::vector<math::IterationMetrics> rows = {row(1), row(2), row(3)};
  write_summary_csv(path, rows);
  const std::vector<std::string> lines = read_lines(path);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], kSummaryHeader);
  EXPECT_EQ(lines[1], "1,0.125,1,1,0.5,0.0625,0.25,3.75,1.5,10");
  const std::vector<math::IterationMetrics> back = read_summary_csv(path);
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back[i].iteration, rows[i].iteration);
    EXPECT_DOUBLE_EQ(back[i].J, rows[i].J);
    EXPECT_EQ(back[i].constraint_ok, rows[i].constraint_ok);
    EXPECT_EQ(back[i].theorem_bound_ok, rows[i].theorem_bound_ok);
    EXPECT_DOUBLE_EQ(back[i].max_abs_e1, rows[i].max_abs_e1);
    EXPECT_DOUBLE_EQ(back[i].max_abs_e1_after_settle, rows[i].max_abs_e1_after_settle);
    EXPECT_DOUBLE_EQ(back[i].rms_e1, rows[i].rms_e1);
    EXPECT_DOUBLE_EQ(back[i].max_abs_u, rows[i].max_abs_u);
    EXPECT_DOUBLE_EQ(back[i].rms_u, rows[i].rms_u);
    EXPECT_EQ(back[i].valve_clipped_samples, rows[i].valve_clipped_samples);
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  fs::remove(path);
}

TEST(SummaryCsv, RoundTripKeepsNineSignificantDigits) {
  const std::string path = temp_path("digits_summary.csv");
  math::IterationMetrics m = row(1);
  m.J = 0.123456789;
  write_summary_csv(path, {m});
  EXPECT_NEAR(read_summary_csv(path).at(0).J, 0.123456789, 1e-15);
  fs::remove(path);
}

TEST(SummaryCsv, InfiniteJIsWrittenAndReadBack) {
  const std::string path = temp_path("inf_summary.csv");
  math::IterationMetrics m = row(1);
  m.J = std::numeric_limits<double>::infinity();
  write_summary_csv(path, {m});
  EXPECT_TRUE(std::isinf(read_summary_csv(path).at(0).J));
  fs::remove(path);
}

TEST(SummaryCsv, ReadRejectsABadHeader) {
  const std::string path = temp_path("bad_header_summary.csv");
  write_file(path, "iteration,J\n1,0.1\n");
  EXPECT_THROW(read_summary_csv(path), std::runtime_error);
  fs::remove(path);
}

TEST(SummaryCsv, ReadRejectsARowWithTheWrongColumnCount) {
  const std::string path = temp_path("short_row_summary.csv");
  write_file(path, std::string(kSummaryHeader) + "\n1,0.1,1,1\n");
  EXPECT_THROW(read_summary_csv(path), std::runtime_error);
  fs::remove(path);
}

TEST(SummaryCsv, ReadRejectsABooleanOtherThanZeroOrOne) {
  const std::string path = temp_path("bad_bool_summary.csv");
  write_file(path, std::string(kSummaryHeader) + "\n1,0.1,2,1,0.5,0.1,0.2,1,1,0\n");
  EXPECT_THROW(read_summary_csv(path), std::runtime_error);
  fs::remove(path);
}

TEST(SummaryCsv, ReadRejectsANonNumber) {
  const std::string path = temp_path("nan_text_summary.csv");
  write_file(path, std::string(kSummaryHeader) + "\n1,abc,1,1,0.5,0.1,0.2,1,1,0\n");
  EXPECT_THROW(read_summary_csv(path), std::runtime_error);
  fs::remove(path);
}

TEST(SummaryCsv, ReadOfAMissingFileThrows) {
  EXPECT_THROW(read_summary_csv(temp_path("missing_summary.csv")), std::runtime_error);
}

TEST(SummaryCsv, WriteIntoAMissingFolderThrows) {
  EXPECT_THROW(write_summary_csv(temp_path("no_such_dir") + "/summary.csv", {row(1)}), std::runtime_error);
}

TEST(SummaryTable, MarksAViolatedConstraint) {
  const std::string t = summary_table({row(1), row(2)}, 0.25);
  EXPECT_NE(t.find("NO"), std::string::npos);  // row 2: constraint_ok false
  EXPECT_NE(t.find("yes"), std::string::npos);
  EXPECT_NE(t.find("b_s = 0.25"), std::string::npos);
}

TEST(TraceWriter, WritesTheHeaderThenOneRowPerSample) {
  EXPECT_STREQ(kTraceHeader, "t,x1,x2,x1d,x2d,e1,e2,s,s_phi,u1,u2,u,u_l,u_r");
  const std::string path = temp_path("trace_rows.csv");
  {
    TraceWriter w(path);
    w.write({0.0, 0.75, -0.025, 0.5, 0.0, 0.25, -0.025, 0.475, 0.0, -1.5, -0.125, -1.625, 0.875, 4.125});
    w.write({0.0002, 0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.5, 2.5});
    w.close();
  }
  const std::vector<std::string> lines = read_lines(path);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], kTraceHeader);
  EXPECT_EQ(lines[1], "0.000000,0.75,-0.025,0.5,0,0.25,-0.025,0.475,0,-1.5,-0.125,-1.625,0.875,4.125");
  const std::vector<std::string> cells = split(lines[2]);
  ASSERT_EQ(cells.size(), 14u);
  EXPECT_EQ(cells[0], "0.000200");
  EXPECT_EQ(cells[13], "2.5");
  fs::remove(path);
}

TEST(TraceWriter, ClosingTwiceIsHarmless) {
  const std::string path = temp_path("trace_close_twice.csv");
  TraceWriter w(path);
  w.close();
  EXPECT_NO_THROW(w.close());
  EXPECT_EQ(read_lines(path).size(), 1u);  // the header only
  fs::remove(path);
}

TEST(TraceWriter, UnwritablePathThrows) {
  EXPECT_THROW(TraceWriter(temp_path("no_such_dir") + "/iteration_1.csv"), std::runtime_error);
}

}  // namespace
}  // namespace pam::io
