// chart: a line chart (PNG) of numeric CSV columns, e.g. a training log's loss per epoch
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "charts/report_charts.h"
#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "poise/base/diagnostics.h"

namespace poise::cli {
namespace {

std::vector<std::string> splitCommas(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && (s[b] == ' ' || s[b] == '\t')) ++b;
  return s.substr(b);
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  ///< NaN where a cell is empty
};

// a header line of column names, then rows of numbers (empty cells allowed); no quoting
Table readCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file (does it exist?)");
  Table t;
  std::string line;
  if (!std::getline(in, line)) throw InputError(path, "the file is empty; expected a header line of column names");
  for (auto& name : splitCommas(line)) t.header.push_back(trimmed(name));
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    if (t.header[c].empty()) throw InputError(path, "line 1: column " + std::to_string(c + 1) + " has no name");
    if (std::count(t.header.begin(), t.header.end(), t.header[c]) > 1) {
      throw InputError(path, "line 1: the column name \"" + t.header[c] + "\" appears twice");
    }
  }
  t.columns.resize(t.header.size());
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    if (trimmed(line).empty()) continue;
    const std::vector<std::string> cells = splitCommas(line);
    if (cells.size() != t.header.size()) {
      throw InputError(path, "line " + std::to_string(number) + ": " + std::to_string(cells.size()) +
                                 " values, the header names " + std::to_string(t.header.size()) + " columns");
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string v = trimmed(cells[c]);
      double x = std::numeric_limits<double>::quiet_NaN();
      if (!v.empty()) {
        std::size_t used = 0;
        try {
          x = std::stod(v, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != v.size() || !std::isfinite(x)) {
          throw InputError(path, "line " + std::to_string(number) + ", column \"" + t.header[c] + "\": \"" + v +
                                     "\" is not a finite number (leave the cell empty for a missing value)");
        }
      }
      t.columns[c].push_back(x);
    }
  }
  if (t.columns.empty() || t.columns.front().empty()) throw InputError(path, "no rows after the header line");
  return t;
}

std::size_t column(const Table& t, const std::string& path, const std::string& option, const std::string& name) {
  const auto it = std::find(t.header.begin(), t.header.end(), name);
  if (it == t.header.end()) {
    std::string names;
    for (const auto& h : t.header) names += (names.empty() ? "" : ", ") + h;
    throw UsageError("--" + option + ": " + path + " has no column \"" + name + "\" (its columns: " + names + ")");
  }
  return static_cast<std::size_t>(it - t.header.begin());
}

}  // namespace

int chart(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl("chart <table.csv> [--x COLUMN] [--y COLUMN,...] --out <chart.png>",
                 "Draws a line chart of numeric CSV columns into a PNG: one line per --y column against the --x\n"
                 "column, e.g. a training log (`train --log`) as `chart models/all.log.csv --x epoch --y loss`.\n"
                 "The CSV has a header line of column names, then one row of numbers per line; an empty cell\n"
                 "is a missing value (no point drawn). The axes span the data unless --y-min/--y-max are given.",
                 {{"x", "COLUMN", "the column along the x axis", "the first"},
                  {"y", "COLUMN,...", "the columns drawn as lines", "every other"},
                  {"title", "TEXT", "the chart's title", "the file name"},
                  {"x-title", "TEXT", "the x axis' title", "the x column"},
                  {"y-title", "TEXT", "the y axis' title", "the y column, or none for several"},
                  {"y-min", "V", "lower end of the y axis", "min(0, data)"},
                  {"y-max", "V", "upper end of the y axis", "the data's maximum + 5 %"},
                  {"width", "PX", "image width in pixels", "1100"},
                  {"height", "PX", "image height in pixels", "600"},
                  {"out", "FILE", "output .png file (written atomically)", ""}},
                 1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  const std::string path = cl.positional()[0];
  const std::string outPath = cl.output("out");
  if (outPath.size() < 4 || outPath.substr(outPath.size() - 4) != ".png") {
    throw UsageError("--out " + outPath + ": expected a .png file name");
  }
  const int width = static_cast<int>(cl.integer("width", 1100, 200, 8000));
  const int height = static_cast<int>(cl.integer("height", 600, 150, 8000));
  const Table t = readCsv(path);
  const std::size_t xc = column(t, path, "x", cl.valueOr("x", t.header.front()));
  std::vector<std::size_t> yc;
  if (const auto ys = cl.value("y")) {
    for (const auto& name : splitCommas(*ys)) yc.push_back(column(t, path, "y", trimmed(name)));
  } else {
    for (std::size_t c = 0; c < t.header.size(); ++c) {
      if (c != xc) yc.push_back(c);
    }
  }
  if (yc.empty()) throw UsageError("--y: " + path + " has no column besides the x column \"" + t.header[xc] + "\"");
  charts::LineChart c;
  const std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  c.title = cl.valueOr("title", base);
  c.xTitle = cl.valueOr("x-title", t.header[xc]);
  c.yTitle = cl.valueOr("y-title", yc.size() == 1 ? t.header[yc.front()] : "");
  double xlo = INFINITY, xhi = -INFINITY, ylo = 0, yhi = -INFINITY;
  for (const std::size_t k : yc) {
    charts::LineChart::Series s;
    s.name = t.header[k];
    for (std::size_t r = 0; r < t.columns[k].size(); ++r) {
      const double x = t.columns[xc][r], y = t.columns[k][r];
      if (std::isnan(x) || std::isnan(y)) continue;
      s.x.push_back(x);
      s.y.push_back(y);
      xlo = std::min(xlo, x), xhi = std::max(xhi, x), ylo = std::min(ylo, y), yhi = std::max(yhi, y);
    }
    c.series.push_back(std::move(s));
  }
  if (!std::isfinite(xlo)) throw InputError(path, "no row has both an x and a y value");
  c.xMin = xlo;
  c.xMax = xhi > xlo ? xhi : xlo + 1;
  c.yMin = cl.value("y-min") ? cl.numbers("y-min", 1, "a number").front() : ylo;
  c.yMax = cl.value("y-max") ? cl.numbers("y-max", 1, "a number").front() : yhi + 0.05 * (yhi - ylo);
  if (!(c.yMax > c.yMin)) {
    if (cl.value("y-min") && cl.value("y-max")) throw UsageError("--y-max must be above --y-min");
    c.yMax = c.yMin + 1;
  }
  charts::renderPng(c, outPath, width, height);
  std::size_t points = 0;
  for (const auto& s : c.series) points += s.x.size();
  err << "chart: " << c.series.size() << " line(s), " << points << " points; wrote " << outPath << "\n";
  return kSuccess;
}

}  // namespace poise::cli
