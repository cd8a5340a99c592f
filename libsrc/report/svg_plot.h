#pragma once
// Self-contained SVG line/scatter plots for reports (no external tools): axes with "nice" ticks,
// linear or log10 y axis, several series with legend. Used by `compare`, `mpc` and `reduce` reports.
#include <limits>
#include <string>
#include <vector>

namespace snaprom::report {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::string color;     // CSS colour; empty = from the palette
  bool markers = false;  // draw a marker at every point
  bool line = true;      // connect the points
  bool dashed = false;
  double marker_radius = 2.5;  // pixels (scatter plots: markers = true, line = false)
  bool in_legend = true;       // false: drawn but not listed (reference curves, many-point maps)
  bool right_axis = false;     // plotted against the right y axis (PlotOptions::y2label), linear
};

struct PlotOptions {
  std::string title, xlabel, ylabel;
  int width = 640, height = 400;  // pixels
  bool log_y = false;             // log10 y axis (non-positive values are skipped)
  bool log_x = false;             // log10 x axis (non-positive values are skipped), e.g. Bode plots
  bool equal_aspect = false;      // same data units per pixel on both axes (pole maps); linear axes only
  bool legend = true;
  // Right y axis for the series with right_axis = true (e.g. the scheduling parameter V(t) under a
  // time history); drawn only when such a series exists.
  std::string y2label;
  // Axis limits; NaN = automatic.
  double xmin = std::numeric_limits<double>::quiet_NaN(), xmax = std::numeric_limits<double>::quiet_NaN();
  double ymin = std::numeric_limits<double>::quiet_NaN(), ymax = std::numeric_limits<double>::quiet_NaN();
};

// Returns the SVG document (UTF-8 text starting with "<svg").
std::string linePlot(const std::vector<Series>& series, const PlotOptions& options);

// Default palette colour i (colour-blind friendly, cycles).
std::string paletteColor(std::size_t i);

// Colour of t in [0, 1] on a perceptually ordered dark-blue → green → yellow scale (viridis-like),
// for series coloured by a parameter value.
std::string sequentialColor(double t);

// "Nice" tick positions covering [lo, hi] with about `target` ticks.
std::vector<double> niceTicks(double lo, double hi, int target = 6);

}  // namespace snaprom::report
