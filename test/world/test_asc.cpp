// The strict ESRI ASCII parser: accepted forms and refused malformations.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "auvsil/runtime/errors.hpp"
#include "auvsil/world/world.hpp"

using auvsil::runtime::ConfigError;
using auvsil::world::AscGrid;
using auvsil::world::parse_asc;
using auvsil::world::write_asc;

namespace {

const char* kGood =
    "ncols 3\n"
    "nrows 2\n"
    "xllcorner 100\n"
    "yllcorner -50\n"
    "cellsize 10\n"
    "NODATA_value -9999\n"
    "1 2 3\n"
    "4 -9999 6.5\n";

AscGrid parse(const std::string& text) {
  std::istringstream in(text);
  return parse_asc(in, "t.asc");
}

// Expects refusal with "t.asc:<line>:" and the reason fragment.
void expect_refused(const std::string& text, int line, const std::string& reason) {
  try {
    parse(text);
    FAIL() << "accepted:\n" << text;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("t.asc:" + std::to_string(line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find(reason), std::string::npos) << msg;
  }
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos);
  return s.replace(p, from.size(), to);
}

}  // namespace

TEST(Asc, ParsesHeaderAndRowsNorthFirst) {
  const AscGrid g = parse(kGood);
  EXPECT_EQ(g.ncols, 3);
  EXPECT_EQ(g.nrows, 2);
  EXPECT_DOUBLE_EQ(g.xll_east_m, 100.0);
  EXPECT_DOUBLE_EQ(g.yll_north_m, -50.0);
  EXPECT_DOUBLE_EQ(g.cell_m, 10.0);
  EXPECT_DOUBLE_EQ(g.value(0, 2), 3.0);  // first row is the northernmost
  EXPECT_DOUBLE_EQ(g.value(1, 2), 6.5);
  EXPECT_TRUE(std::isnan(g.value(1, 1)));  // NODATA
  EXPECT_DOUBLE_EQ(g.south_center_north_m(), -45.0);
  EXPECT_DOUBLE_EQ(g.west_center_east_m(), 105.0);
}

TEST(Asc, AcceptsCenterFormCaseAndCrlf) {
  const AscGrid g = parse(
      "NCOLS 2\r\nNROWS 2\r\nXLLCENTER 5\r\nYLLCENTER 5\r\nCELLSIZE 10\r\n1 2\r\n3 4\r\n\r\n");
  EXPECT_TRUE(g.ll_is_center);
  EXPECT_DOUBLE_EQ(g.south_center_north_m(), 5.0);
  EXPECT_DOUBLE_EQ(g.value(1, 0), 3.0);
}

TEST(Asc, WriteThenParseRoundTrips) {
  const AscGrid g = parse(kGood);
  std::ostringstream out;
  write_asc(out, g);
  const AscGrid h = parse(out.str());
  ASSERT_EQ(h.data.size(), g.data.size());
  for (size_t i = 0; i < g.data.size(); ++i) {
    if (std::isnan(g.data[i]))
      EXPECT_TRUE(std::isnan(h.data[i]));
    else
      EXPECT_DOUBLE_EQ(h.data[i], g.data[i]);
  }
}

TEST(Asc, RefusesWrongCounts) {
  expect_refused(replace(kGood, "1 2 3\n", "1 2\n"), 7, "has 2 values, ncols = 3");
  expect_refused(replace(kGood, "1 2 3\n", "1 2 3 4\n"), 7, "has 4 values");
  expect_refused(std::string(kGood) + "7 8 9\n", 9, "more than nrows");
  expect_refused(replace(kGood, "4 -9999 6.5\n", ""), 7, "only 1 data rows, nrows = 2");
  expect_refused(replace(kGood, "ncols 3", "ncols 1"), 1, "ncols must be >= 2");
  expect_refused(replace(kGood, "ncols 3", "ncols 2.5"), 1, "not an integer");
}

TEST(Asc, RefusesBadNumbers) {
  expect_refused(replace(kGood, "6.5", "6.5x"), 8, "'6.5x' is not a finite number");
  expect_refused(replace(kGood, "6.5", "nan"), 8, "not a finite number");
  expect_refused(replace(kGood, "6.5", "NaN"), 8, "not a finite number");
  expect_refused(replace(kGood, "6.5", "inf"), 8, "not a finite number");
  expect_refused(replace(kGood, "6.5", "1e400"), 8, "not a finite number");
  expect_refused(replace(kGood, "6.5", "1e6"), 8, "absurd elevation");
  expect_refused(replace(kGood, "xllcorner 100", "xllcorner abc"), 3, "not a finite number");
  expect_refused(replace(kGood, "yllcorner -50", "yllcorner nan"), 4, "not a finite number");
}

TEST(Asc, RefusesBadCellSize) {
  expect_refused(replace(kGood, "cellsize 10", "cellsize 0"), 5, "cellsize must be > 0");
  expect_refused(replace(kGood, "cellsize 10", "cellsize -10"), 5, "cellsize must be > 0");
  expect_refused(replace(kGood, "cellsize 10", "cellsize 1e9"), 5, "cellsize");
  expect_refused(replace(kGood, "cellsize 10", "cellsize nan"), 5, "not a finite number");
}

TEST(Asc, RefusesAbsurdSizesWithoutAllocating) {
  expect_refused(replace(replace(kGood, "ncols 3", "ncols 90000"), "nrows 2", "nrows 90000"), 7,
                 "exceeds the limit");
  expect_refused(replace(kGood, "ncols 3", "ncols 1000000000"), 1, "exceeds the limit");
}

TEST(Asc, RefusesBadHeaders) {
  expect_refused(replace(kGood, "cellsize 10\n", ""), 6, "lacks cellsize");
  expect_refused(replace(kGood, "nrows 2\n", "nrows 2\nnrows 2\n"), 3, "duplicate header key");
  expect_refused(replace(kGood, "cellsize 10\n", "cellsize 10\ndx 10\n"), 6,
                 "unknown header key 'dx'");
  expect_refused(replace(kGood, "cellsize 10\n", "cellsize 10 20\n"), 5, "must be 'key value'");
  expect_refused("ncols 2\nnrows 2\n", 3, "unexpected end of file");
  expect_refused(replace(kGood, "yllcorner", "yllcenter"), 7, "mixes");
}

TEST(Asc, MissingFileNamesThePath) {
  try {
    auvsil::world::load_asc("/nonexistent/bottom.asc");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/bottom.asc"), std::string::npos);
  }
}
