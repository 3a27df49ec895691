// Strict ESRI ASCII grid reader and writer (docs/design.md "Terrain").
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <istream>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>

#include "auvsil/runtime/errors.hpp"
#include "auvsil/world/world.hpp"

namespace auvsil::world {
namespace {

using runtime::ConfigError;

[[noreturn]] void fail(const std::string& source, int64_t line, const std::string& reason) {
  throw ConfigError(source + ":" + std::to_string(line) + ": " + reason);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Splits on blanks (spaces, tabs, \r).
void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
}

// A finite number that takes the whole token.
bool parse_number(std::string_view tok, double& out) {
  const char* b = tok.data();
  const char* e = tok.data() + tok.size();
  if (b != e && *b == '+') {  // from_chars refuses a leading '+'
    ++b;
    if (b != e && *b == '-') return false;  // "+-5" is not a number
  }
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e && std::isfinite(out);
}

bool parse_int(std::string_view tok, int64_t& out) {
  double d = 0.0;
  if (!parse_number(tok, d)) return false;
  if (d != std::floor(d) || std::fabs(d) > 1e15) return false;
  out = static_cast<int64_t>(d);
  return true;
}

}  // namespace

AscGrid parse_asc(std::istream& in, const std::string& source, const AscLimits& limits) {
  AscGrid g;
  std::string line;
  std::vector<std::string_view> tok;
  int64_t lineno = 0;
  bool have_ncols = false, have_nrows = false, have_x = false, have_y = false, have_cell = false;
  bool x_center = false, y_center = false;
  // Header: "key value" lines until the first line that starts with a number.
  bool header_done = false;
  while (!header_done) {
    if (!std::getline(in, line)) {
      if (in.bad()) fail(source, lineno, "read error");
      fail(source, lineno + 1, "unexpected end of file in the header (no data rows)");
    }
    ++lineno;
    split(line, tok);
    if (tok.empty()) continue;
    double probe = 0.0;
    std::string first(tok[0]);
    if (parse_number(tok[0], probe) || first[0] == '-' || first[0] == '.' ||
        std::isdigit(static_cast<unsigned char>(first[0])) || lower(first) == "nan" ||
        lower(first) == "inf") {
      header_done = true;
      break;
    }
    if (tok.size() != 2)
      fail(source, lineno, "header line must be 'key value', got '" + line + "'");
    const std::string key = lower(first);
    auto dup = [&](bool& have) {
      if (have) fail(source, lineno, "duplicate header key '" + first + "'");
      have = true;
    };
    int64_t iv = 0;
    double dv = 0.0;
    if (key == "ncols" || key == "nrows") {
      if (!parse_int(tok[1], iv))
        fail(source, lineno, key + " is not an integer: '" + std::string(tok[1]) + "'");
      if (iv < 2) fail(source, lineno, key + " must be >= 2, got " + std::to_string(iv));
      if (iv > limits.max_dim)
        fail(source, lineno,
             key + " " + std::to_string(iv) + " exceeds the limit " +
                 std::to_string(limits.max_dim));
      if (key == "ncols") {
        dup(have_ncols);
        g.ncols = static_cast<int>(iv);
      } else {
        dup(have_nrows);
        g.nrows = static_cast<int>(iv);
      }
    } else if (key == "xllcorner" || key == "xllcenter" || key == "yllcorner" ||
               key == "yllcenter") {
      if (!parse_number(tok[1], dv))
        fail(source, lineno, key + " is not a finite number: '" + std::string(tok[1]) + "'");
      if (std::fabs(dv) > limits.max_abs_coordinate_m)
        fail(source, lineno, key + " is absurdly large");
      const bool center = key.substr(3) == "center";
      if (key[0] == 'x') {
        dup(have_x);
        g.xll_east_m = dv;
        x_center = center;
      } else {
        dup(have_y);
        g.yll_north_m = dv;
        y_center = center;
      }
    } else if (key == "cellsize") {
      dup(have_cell);
      if (!parse_number(tok[1], dv))
        fail(source, lineno, "cellsize is not a finite number: '" + std::string(tok[1]) + "'");
      if (dv <= 0.0) fail(source, lineno, "cellsize must be > 0, got " + std::string(tok[1]));
      if (dv < limits.min_cell_m || dv > limits.max_cell_m) {
        std::ostringstream m;
        m << "cellsize " << dv << " outside [" << limits.min_cell_m << ", " << limits.max_cell_m
          << "] m";
        fail(source, lineno, m.str());
      }
      g.cell_m = dv;
    } else if (key == "nodata_value") {
      if (g.nodata) fail(source, lineno, "duplicate header key '" + first + "'");
      if (!parse_number(tok[1], dv)) fail(source, lineno, "NODATA_value is not a finite number");
      g.nodata = dv;
    } else {
      fail(source, lineno,
           "unknown header key '" + first +
               "' (allowed: ncols, nrows, xllcorner, yllcorner, xllcenter, yllcenter, cellsize, "
               "NODATA_value)");
    }
  }
  if (!have_ncols) fail(source, lineno, "header lacks ncols");
  if (!have_nrows) fail(source, lineno, "header lacks nrows");
  if (!have_x) fail(source, lineno, "header lacks xllcorner/xllcenter");
  if (!have_y) fail(source, lineno, "header lacks yllcorner/yllcenter");
  if (!have_cell) fail(source, lineno, "header lacks cellsize");
  if (x_center != y_center) fail(source, lineno, "mixes xll/yll corner and center");
  g.ll_is_center = x_center;
  const int64_t cells = static_cast<int64_t>(g.ncols) * g.nrows;
  if (cells > limits.max_cells)
    fail(source, lineno,
         "grid of " + std::to_string(cells) + " cells exceeds the limit " +
             std::to_string(limits.max_cells));
  const double extent = std::max(g.ncols, g.nrows) * g.cell_m;
  if (extent > limits.max_abs_coordinate_m) fail(source, lineno, "grid extent is absurdly large");
  // Memory grows with the rows actually read, not with what the header claims.
  g.data.reserve(static_cast<size_t>(std::min<int64_t>(cells, int64_t{1} << 20)));
  // Data: exactly nrows lines of exactly ncols values; the current line is the first.
  int row = 0;
  bool have_line = true;
  while (true) {
    if (!have_line) {
      if (!std::getline(in, line)) break;
      ++lineno;
      split(line, tok);
    }
    have_line = false;
    if (tok.empty()) continue;
    if (row >= g.nrows)
      fail(source, lineno, "more than nrows = " + std::to_string(g.nrows) + " data rows");
    if (static_cast<int>(tok.size()) != g.ncols)
      fail(source, lineno,
           "data row " + std::to_string(row + 1) + " has " + std::to_string(tok.size()) +
               " values, ncols = " + std::to_string(g.ncols));
    for (int c = 0; c < g.ncols; ++c) {
      double v = 0.0;
      if (!parse_number(tok[c], v))
        fail(source, lineno,
             "value " + std::to_string(c + 1) + " '" + std::string(tok[c]) +
                 "' is not a finite number");
      if (g.nodata && v == *g.nodata) {
        v = std::numeric_limits<double>::quiet_NaN();
      } else if (std::fabs(v) > limits.max_abs_elevation_m) {
        std::ostringstream m;
        m << "value " << tok[c] << " is an absurd elevation (|v| > " << limits.max_abs_elevation_m
          << " m)";
        fail(source, lineno, m.str());
      }
      g.data.push_back(v);
    }
    ++row;
  }
  if (in.bad()) fail(source, lineno, "read error");
  if (row < g.nrows)
    fail(source, lineno,
         "only " + std::to_string(row) + " data rows, nrows = " + std::to_string(g.nrows));
  return g;
}

AscGrid load_asc(const std::string& path, const AscLimits& limits) {
  runtime::require_readable_file(path, "grid file");
  std::ifstream f(path);
  if (!f) throw runtime::ConfigError(path + ": cannot open the grid file");
  return parse_asc(f, path, limits);
}

void write_asc(std::ostream& out, const AscGrid& g) {
  out << "ncols " << g.ncols << "\nnrows " << g.nrows << "\n";
  out << std::setprecision(10);
  const char* suffix = g.ll_is_center ? "center " : "corner ";
  out << "xll" << suffix << g.xll_east_m << "\nyll" << suffix << g.yll_north_m << "\ncellsize "
      << g.cell_m << "\nNODATA_value -9999\n";
  out << std::setprecision(7);
  for (int r = 0; r < g.nrows; ++r) {
    for (int c = 0; c < g.ncols; ++c) {
      const double v = g.value(r, c);
      if (c) out << ' ';
      if (std::isnan(v))
        out << "-9999";
      else
        out << v;
    }
    out << '\n';
  }
}

}  // namespace auvsil::world
