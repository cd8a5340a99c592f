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

std::string sequentialColor(double t) {
  // Viridis at 0, 0.25, 0.5, 0.75, 1, linearly interpolated.
  static const double k[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  const double f = t * 4;
  const int i = std::min(3, static_cast<int>(f));
  const double w = f - i;
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x",
                static_cast<int>(std::lround(k[i][0] + w * (k[i + 1][0] - k[i][0]))),
                static_cast<int>(std::lround(k[i][1] + w * (k[i + 1][1] - k[i][1]))),
                static_cast<int>(std::lround(k[i][2] + w * (k[i + 1][2] - k[i][2]))));
  return b;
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
  const bool right = std::any_of(series.begin(), series.end(), [](const Series& x) { return x.right_axis; });
  const double raxis = right ? 60 : 0;
  const double ml = 70, mr = (o.legend ? 150 : 20) + raxis, mt = o.title.empty() ? 15 : 35, mb = 50;
  const double pw = o.width - ml - mr, ph = o.height - mt - mb;
  auto ty = [&](double y) { return o.log_y ? std::log10(y) : y; };
  auto tx = [&](double x) { return o.log_x ? std::log10(x) : x; };
  auto valid = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && !(o.log_y && y <= 0) && !(o.log_x && x <= 0);
  };
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY, r0 = INFINITY, r1 = -INFINITY;
  for (const auto& s : series)
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (s.right_axis) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (o.log_x && s.x[i] <= 0)) continue;
        x0 = std::min(x0, tx(s.x[i]));
        x1 = std::max(x1, tx(s.x[i]));
        r0 = std::min(r0, s.y[i]);
        r1 = std::max(r1, s.y[i]);
        continue;
      }
      if (!valid(s.x[i], s.y[i])) continue;
      x0 = std::min(x0, tx(s.x[i]));
      x1 = std::max(x1, tx(s.x[i]));
      y0 = std::min(y0, ty(s.y[i]));
      y1 = std::max(y1, ty(s.y[i]));
    }
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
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
  if (right) {
    if (!(r1 - r0 > 1e-12 * std::max(std::abs(r0), std::abs(r1))))
      r1 = r0 + std::max(1.0, std::abs(r0) * 0.1);
    const double pad = 0.05 * (r1 - r0);
    r0 -= pad;
    r1 += pad;
  }
  auto px = [&](double x) { return ml + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return mt + ph - (y - y0) / (y1 - y0) * ph; };
  auto pr = [&](double y) { return mt + ph - (y - r0) / (r1 - r0) * ph; };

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
  if (right) {
    for (double v : niceTicks(r0, r1, 5)) {
      if (v < r0 - 1e-12 || v > r1 + 1e-12) continue;
      s << "<line x1=\"" << num(ml + pw) << "\" y1=\"" << num(pr(v)) << "\" x2=\"" << num(ml + pw + 4)
        << "\" y2=\"" << num(pr(v)) << "\" stroke=\"#333\"/>\n";
      s << "<text x=\"" << num(ml + pw + 6) << "\" y=\"" << num(pr(v) + 4) << "\" text-anchor=\"start\">"
        << fmt(v) << "</text>\n";
    }
    if (!o.y2label.empty())
      s << "<text transform=\"translate(" << num(ml + pw + raxis - 8) << "," << num(mt + ph / 2)
        << ") rotate(-90)\" text-anchor=\"middle\">" << esc(o.y2label) << "</text>\n";
  }
  // Series, clipped to the plot area.
  s << "<defs><clipPath id=\"plotarea\"><rect x=\"" << num(ml) << "\" y=\"" << num(mt) << "\" width=\""
    << num(pw) << "\" height=\"" << num(ph) << "\"/></clipPath></defs>\n<g clip-path=\"url(#plotarea)\">\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& se = series[k];
    const std::string c = se.color.empty() ? paletteColor(k) : se.color;
    auto ok = [&](std::size_t i) {
      return se.right_axis ? std::isfinite(se.x[i]) && std::isfinite(se.y[i]) && !(o.log_x && se.x[i] <= 0)
                           : valid(se.x[i], se.y[i]);
    };
    auto yy = [&](std::size_t i) { return se.right_axis ? pr(se.y[i]) : py(ty(se.y[i])); };
    std::ostringstream path;
    bool pen = false;
    for (std::size_t i = 0; i < std::min(se.x.size(), se.y.size()); ++i) {
      if (!ok(i)) {
        pen = false;
        continue;
      }
      path << (pen ? " L" : " M") << num(px(tx(se.x[i]))) << "," << num(yy(i));
      pen = true;
    }
    if (se.line && !path.str().empty())
      s << "<path d=\"" << path.str() << "\" fill=\"none\" stroke=\"" << c << "\" stroke-width=\"1.6\""
        << (se.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
    if (se.markers)
      for (std::size_t i = 0; i < std::min(se.x.size(), se.y.size()); ++i)
        if (ok(i))
          s << "<circle cx=\"" << num(px(tx(se.x[i]))) << "\" cy=\"" << num(yy(i)) << "\" r=\""
            << num(se.marker_radius) << "\" fill=\"" << c << "\"/>\n";
  }
  s << "</g>\n";
  if (o.legend) {
    double ly = mt + 10;
    const double lx = ml + pw + raxis;
    for (std::size_t k = 0; k < series.size(); ++k) {
      if (!series[k].in_legend) continue;
      const std::string c = series[k].color.empty() ? paletteColor(k) : series[k].color;
      if (series[k].line || !series[k].markers)
        s << "<line x1=\"" << num(lx + 10) << "\" y1=\"" << num(ly) << "\" x2=\"" << num(lx + 34)
          << "\" y2=\"" << num(ly) << "\" stroke=\"" << c << "\" stroke-width=\"2\""
          << (series[k].dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
      else  // scatter series: a marker in the legend
        s << "<circle cx=\"" << num(lx + 22) << "\" cy=\"" << num(ly) << "\" r=\""
          << num(std::max(3.0, series[k].marker_radius)) << "\" fill=\"" << c << "\"/>\n";
      s << "<text x=\"" << num(lx + 40) << "\" y=\"" << num(ly + 4) << "\">" << esc(series[k].label)
        << "</text>\n";
      ly += 18;
    }
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace snaprom::report
