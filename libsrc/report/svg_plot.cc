#include "report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace snaprom::report {

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string fmt(double v) {
  char b[32];
  if (v != 0 && (std::abs(v) >= 1e5 || std::abs(v) < 1e-3))
    std::snprintf(b, sizeof b, "%.3g", v);
  else
    std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

}  // namespace

std::string paletteColor(std::size_t i) {
  static const char* p[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00",
                            "#56B4E9", "#000000", "#F0E442", "#999999"};
  return p[i % (sizeof p / sizeof p[0])];
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
    t.push_back(lo);
    return t;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  const double step = (r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10) * mag;
  // A range below the resolution of lo (e.g. damping ratios all 1 − 1e-16) would never advance v.
  if (!(lo + step > lo) || !(hi - step < hi)) {
    t.push_back(lo);
    return t;
  }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

std::string linePlot(const std::vector<Series>& series, const PlotOptions& o) {
  const double ml = 70, mr = o.legend ? 150 : 20, mt = o.title.empty() ? 15 : 35, mb = 50;
  const double pw = o.width - ml - mr, ph = o.height - mt - mb;
  auto ty = [&](double y) { return o.log_y ? std::log10(y) : y; };
  auto tx = [&](double x) { return o.log_x ? std::log10(x) : x; };
  auto valid = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && !(o.log_y && y <= 0) && !(o.log_x && x <= 0);
  };
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : series)
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!valid(s.x[i], s.y[i])) continue;
      x0 = std::min(x0, tx(s.x[i]));
      x1 = std::max(x1, tx(s.x[i]));
      y0 = std::min(y0, ty(s.y[i]));
      y1 = std::max(y1, ty(s.y[i]));
    }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (!std::isnan(o.xmin)) x0 = tx(o.xmin);
  if (!std::isnan(o.xmax)) x1 = tx(o.xmax);
  if (!std::isnan(o.ymin)) y0 = ty(o.ymin);
  if (!std::isnan(o.ymax)) y1 = ty(o.ymax);
  // Ranges within round-off of their values (all points equal up to 1e-12) count as degenerate.
  auto degenerate = [](double lo, double hi) {
    return !(hi - lo > 1e-12 * std::max(std::abs(lo), std::abs(hi)));
  };
  if (degenerate(x0, x1)) x1 = x0 + 1, x0 -= 1;
  if (degenerate(y0, y1))
    y1 = y0 + (o.log_y ? 1 : std::max(1.0, std::abs(y0) * 0.1)), y0 -= (o.log_y ? 0 : 0);
  if (o.log_y) {
    y0 = std::floor(y0);
    y1 = std::ceil(y1);
  } else {
    const double pad = 0.05 * (y1 - y0);
    if (std::isnan(o.ymin)) y0 -= pad;
    if (std::isnan(o.ymax)) y1 += pad;
  }
  if (o.log_x) {
    x0 = std::floor(x0 + 1e-9);
    x1 = std::ceil(x1 - 1e-9);
    if (x1 <= x0) x1 = x0 + 1;
  }
  if (o.equal_aspect && !o.log_x && !o.log_y) {
    // Widen the range of the axis with fewer units per pixel so both scales agree.
    const double sx = (x1 - x0) / pw, sy = (y1 - y0) / ph;
    if (sx > sy) {
      const double c = 0.5 * (y0 + y1);
      y0 = c - 0.5 * sx * ph;
      y1 = c + 0.5 * sx * ph;
    } else {
      const double c = 0.5 * (x0 + x1);
      x0 = c - 0.5 * sy * pw;
      x1 = c + 0.5 * sy * pw;
    }
  }
  auto px = [&](double x) { return ml + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return mt + ph - (y - y0) / (y1 - y0) * ph; };

  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << o.width << "\" height=\"" << o.height
    << "\" viewBox=\"0 0 " << o.width << " " << o.height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!o.title.empty())
    s << "<text x=\"" << num(ml + pw / 2)
      << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\">" << esc(o.title)
      << "</text>\n";
  // Grid and ticks.
  // Ticks: whole decades (about 8 at most) on a log axis, "nice" values on a linear one.
  auto ticks = [](bool log, double lo, double hi) {
    if (!log) return niceTicks(lo, hi);
    std::vector<double> t;
    const int step = std::max(1, static_cast<int>(std::ceil((hi - lo) / 8)));
    for (double e = lo; e <= hi + 1e-9; e += step) t.push_back(e);
    return t;
  };
  for (double xt : ticks(o.log_x, x0, x1)) {
    if (xt < x0 - 1e-12 || xt > x1 + 1e-12) continue;
    s << "<line x1=\"" << num(px(xt)) << "\" y1=\"" << num(mt) << "\" x2=\"" << num(px(xt)) << "\" y2=\""
      << num(mt + ph) << "\" stroke=\"#e0e0e0\"/>\n";
    s << "<text x=\"" << num(px(xt)) << "\" y=\"" << num(mt + ph + 16) << "\" text-anchor=\"middle\">"
      << (o.log_x ? fmt(std::pow(10.0, xt)) : fmt(xt)) << "</text>\n";
  }
  for (double v : ticks(o.log_y, y0, y1)) {
    if (v < y0 - 1e-12 || v > y1 + 1e-12) continue;
    s << "<line x1=\"" << num(ml) << "\" y1=\"" << num(py(v)) << "\" x2=\"" << num(ml + pw) << "\" y2=\""
      << num(py(v)) << "\" stroke=\"#e0e0e0\"/>\n";
    s << "<text x=\"" << num(ml - 6) << "\" y=\"" << num(py(v) + 4) << "\" text-anchor=\"end\">"
      << (o.log_y ? fmt(std::pow(10.0, v)) : fmt(v)) << "</text>\n";
  }
  s << "<rect x=\"" << num(ml) << "\" y=\"" << num(mt) << "\" width=\"" << num(pw) << "\" height=\""
    << num(ph) << "\" fill=\"none\" stroke=\"#333\"/>\n";
  if (!o.xlabel.empty())
    s << "<text x=\"" << num(ml + pw / 2) << "\" y=\"" << num(o.height - 12) << "\" text-anchor=\"middle\">"
      << esc(o.xlabel) << "</text>\n";
  if (!o.ylabel.empty())
    s << "<text transform=\"translate(16," << num(mt + ph / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
      << esc(o.ylabel) << "</text>\n";
  // Series, clipped to the plot area.
  s << "<defs><clipPath id=\"plotarea\"><rect x=\"" << num(ml) << "\" y=\"" << num(mt) << "\" width=\""
    << num(pw) << "\" height=\"" << num(ph) << "\"/></clipPath></defs>\n<g clip-path=\"url(#plotarea)\">\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& se = series[k];
    const std::string c = se.color.empty() ? paletteColor(k) : se.color;
    std::ostringstream path;
    bool pen = false;
    for (std::size_t i = 0; i < std::min(se.x.size(), se.y.size()); ++i) {
      if (!valid(se.x[i], se.y[i])) {
        pen = false;
        continue;
      }
      path << (pen ? " L" : " M") << num(px(tx(se.x[i]))) << "," << num(py(ty(se.y[i])));
      pen = true;
    }
    if (se.line && !path.str().empty())
      s << "<path d=\"" << path.str() << "\" fill=\"none\" stroke=\"" << c << "\" stroke-width=\"1.6\""
        << (se.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
    if (se.markers)
      for (std::size_t i = 0; i < std::min(se.x.size(), se.y.size()); ++i)
        if (valid(se.x[i], se.y[i]))
          s << "<circle cx=\"" << num(px(tx(se.x[i]))) << "\" cy=\"" << num(py(ty(se.y[i]))) << "\" r=\""
            << num(se.marker_radius) << "\" fill=\"" << c << "\"/>\n";
  }
  s << "</g>\n";
  if (o.legend) {
    double ly = mt + 10;
    for (std::size_t k = 0; k < series.size(); ++k) {
      const std::string c = series[k].color.empty() ? paletteColor(k) : series[k].color;
      if (series[k].line || !series[k].markers)
        s << "<line x1=\"" << num(ml + pw + 10) << "\" y1=\"" << num(ly) << "\" x2=\"" << num(ml + pw + 34)
          << "\" y2=\"" << num(ly) << "\" stroke=\"" << c << "\" stroke-width=\"2\""
          << (series[k].dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
      else  // scatter series: a marker in the legend
        s << "<circle cx=\"" << num(ml + pw + 22) << "\" cy=\"" << num(ly) << "\" r=\""
          << num(std::max(3.0, series[k].marker_radius)) << "\" fill=\"" << c << "\"/>\n";
      s << "<text x=\"" << num(ml + pw + 40) << "\" y=\"" << num(ly + 4) << "\">" << esc(series[k].label)
        << "</text>\n";
      ly += 18;
    }
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace snaprom::report
