#pragma once
/// \file svg-inl.hpp
/// \brief Definitions of <ase/io/svg.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/io/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "ase/core/error.hpp"
#include "ase/io/file.hpp"

namespace ase::io::svg {

namespace detail {

inline const char* palette(size_t i) {
  static const char* c[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                            "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};
  return c[i % 10];
}

/// Text for XML: markup escaped, characters XML forbids replaced (io/file.hpp xml_text).
inline std::string esc(const std::string& s) { return xml_text(s); }

inline std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

inline std::string tick_label(double v, double step) {
  char b[32];
  if (v == 0.0) return "0";
  const double a = std::abs(v);
  if (a >= 1e5 || a < 1e-3) {
    std::snprintf(b, sizeof b, "%.3g", v);
  } else {
    const int decimals = std::max(0, int(std::ceil(-std::log10(step) - 1e-9)));
    std::snprintf(b, sizeof b, "%.*f", std::min(decimals, 6), v);
  }
  return b;
}

inline double nice_step(double range, int target) {
  const double raw = range / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
}

struct Scale {
  double lo = 0, hi = 1;  // in data space (log10 of data on log axes)
  bool log = false;
  double p0 = 0, p1 = 1;  // pixel range
  double map(double v) const {
    const double t = ((log ? std::log10(v) : v) - lo) / (hi - lo);
    return p0 + t * (p1 - p0);
  }
  bool usable(double v) const { return std::isfinite(v) && (!log || v > 0); }
};

inline void limits(const Plot& p, bool is_x, Scale& s) {
  const Axis& a = is_x ? p.x : p.y;
  s.log = a.log;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& se : p.series) {
    const std::vector<double>& v = is_x ? se.x : se.y;
    const std::vector<double>& o = is_x ? se.y : se.x;
    for (size_t i = 0; i < v.size() && i < o.size(); ++i) {
      if (!std::isfinite(v[i]) || !std::isfinite(o[i]) || (a.log && v[i] <= 0)) continue;
      lo = std::min(lo, v[i]);
      hi = std::max(hi, v[i]);
    }
  }
  for (const RefLine& r : p.ref_lines)
    if (r.horizontal != is_x && std::isfinite(r.value) && (!a.log || r.value > 0)) {
      lo = std::min(lo, r.value);
      hi = std::max(hi, r.value);
    }
  if (std::isfinite(a.min)) lo = a.min;
  if (std::isfinite(a.max)) hi = a.max;
  if (!(lo <= hi)) { lo = a.log ? 0.1 : 0.0; hi = a.log ? 10.0 : 1.0; }
  if (a.log) {
    lo = std::floor(std::log10(lo) + 1e-9);
    hi = std::ceil(std::log10(hi) - 1e-9);
    if (hi <= lo) hi = lo + 1;
  } else {
    if (hi == lo) { const double d = lo == 0 ? 1.0 : 0.1 * std::abs(lo); lo -= d; hi += d; }
    const double pad = 0.04 * (hi - lo);
    if (!std::isfinite(a.min)) lo -= pad;
    if (!std::isfinite(a.max)) hi += pad;
  }
  s.lo = lo;
  s.hi = hi;
}

inline std::vector<double> ticks(const Scale& s, int target, double& step) {
  std::vector<double> t;
  if (s.log) {
    step = 1;
    for (double e = s.lo; e <= s.hi + 1e-9; e += 1) t.push_back(std::pow(10.0, e));
    return t;
  }
  step = nice_step(s.hi - s.lo, target);
  for (double v = std::ceil(s.lo / step - 1e-9) * step; v <= s.hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

inline std::string log_label(double v) {
  const int e = int(std::lround(std::log10(v)));
  if (e >= -2 && e <= 3) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }
  return "1e" + std::to_string(e);
}

inline void panel(std::ostringstream& os, const Plot& p, double y0) {
  const double W = p.width, H = p.height;
  const double left = 78, right = 24, top = p.title.empty() ? 18 : 40, bottom = 56;
  Scale sx, sy;
  limits(p, true, sx);
  limits(p, false, sy);
  double px0 = left, px1 = W - right, py0 = y0 + H - bottom, py1 = y0 + top;
  if (p.equal_aspect && !sx.log && !sy.log) {
    // widen the shorter range so one data unit has the same length on both axes
    const double ux = (sx.hi - sx.lo) / (px1 - px0), uy = (sy.hi - sy.lo) / (py0 - py1);
    if (ux > uy) { const double c = 0.5 * (sy.lo + sy.hi), h = 0.5 * ux * (py0 - py1); sy.lo = c - h; sy.hi = c + h; }
    else { const double c = 0.5 * (sx.lo + sx.hi), h = 0.5 * uy * (px1 - px0); sx.lo = c - h; sx.hi = c + h; }
  }
  sx.p0 = px0; sx.p1 = px1; sy.p0 = py0; sy.p1 = py1;
  const std::string clip = "clip" + std::to_string(int(y0));
  os << "<clipPath id=\"" << clip << "\"><rect x=\"" << num(px0) << "\" y=\"" << num(py1) << "\" width=\""
     << num(px1 - px0) << "\" height=\"" << num(py0 - py1) << "\"/></clipPath>\n";
  os << "<rect x=\"" << num(px0) << "\" y=\"" << num(py1) << "\" width=\"" << num(px1 - px0) << "\" height=\""
     << num(py0 - py1) << "\" fill=\"white\" stroke=\"#333\" stroke-width=\"1\"/>\n";
  if (!p.title.empty())
    os << "<text x=\"" << num(0.5 * (px0 + px1)) << "\" y=\"" << num(y0 + 26)
       << "\" text-anchor=\"middle\" font-size=\"17\" font-weight=\"bold\">" << esc(p.title) << "</text>\n";
  double step = 1;
  // x ticks and grid
  for (double t : ticks(sx, 8, step)) {
    const double X = sx.map(t);
    if (X < px0 - 0.5 || X > px1 + 0.5) continue;
    os << "<line x1=\"" << num(X) << "\" y1=\"" << num(py0) << "\" x2=\"" << num(X) << "\" y2=\"" << num(py1)
       << "\" stroke=\"#e3e3e3\" stroke-width=\"1\"/>\n";
    os << "<line x1=\"" << num(X) << "\" y1=\"" << num(py0) << "\" x2=\"" << num(X) << "\" y2=\"" << num(py0 + 5)
       << "\" stroke=\"#333\"/>\n";
    os << "<text x=\"" << num(X) << "\" y=\"" << num(py0 + 20) << "\" text-anchor=\"middle\" font-size=\"13\">"
       << esc(sx.log ? log_label(t) : tick_label(t, step)) << "</text>\n";
  }
  for (double t : ticks(sy, 6, step)) {
    const double Y = sy.map(t);
    if (Y > py0 + 0.5 || Y < py1 - 0.5) continue;
    os << "<line x1=\"" << num(px0) << "\" y1=\"" << num(Y) << "\" x2=\"" << num(px1) << "\" y2=\"" << num(Y)
       << "\" stroke=\"#e3e3e3\" stroke-width=\"1\"/>\n";
    os << "<line x1=\"" << num(px0 - 5) << "\" y1=\"" << num(Y) << "\" x2=\"" << num(px0) << "\" y2=\"" << num(Y)
       << "\" stroke=\"#333\"/>\n";
    os << "<text x=\"" << num(px0 - 8) << "\" y=\"" << num(Y + 4.5) << "\" text-anchor=\"end\" font-size=\"13\">"
       << esc(sy.log ? log_label(t) : tick_label(t, step)) << "</text>\n";
  }
  os << "<text x=\"" << num(0.5 * (px0 + px1)) << "\" y=\"" << num(py0 + 44)
     << "\" text-anchor=\"middle\" font-size=\"15\">" << esc(p.x.label) << "</text>\n";
  os << "<text transform=\"translate(" << num(20) << "," << num(0.5 * (py0 + py1))
     << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"15\">" << esc(p.y.label) << "</text>\n";
  os << "<g clip-path=\"url(#" << clip << ")\">\n";
  for (const RefLine& r : p.ref_lines) {
    if (!(r.horizontal ? sy : sx).usable(r.value)) continue;
    if (r.horizontal) {
      const double Y = sy.map(r.value);
      os << "<line x1=\"" << num(px0) << "\" y1=\"" << num(Y) << "\" x2=\"" << num(px1) << "\" y2=\"" << num(Y)
         << "\" stroke=\"#000\" stroke-width=\"1.2\" stroke-dasharray=\"2,3\"/>\n";
      if (!r.label.empty())
        os << "<text x=\"" << num(px0 + 6) << "\" y=\"" << num(Y - 5) << "\" font-size=\"12\">" << esc(r.label)
           << "</text>\n";
    } else {
      const double X = sx.map(r.value);
      os << "<line x1=\"" << num(X) << "\" y1=\"" << num(py0) << "\" x2=\"" << num(X) << "\" y2=\"" << num(py1)
         << "\" stroke=\"#000\" stroke-width=\"1.2\" stroke-dasharray=\"2,3\"/>\n";
      if (!r.label.empty())
        os << "<text x=\"" << num(X + 5) << "\" y=\"" << num(py0 - 7) << "\" font-size=\"12\">" << esc(r.label)
           << "</text>\n";
    }
  }
  for (size_t si = 0; si < p.series.size(); ++si) {
    const Series& s = p.series[si];
    const std::string col = s.color.empty() ? palette(si) : s.color;
    std::string path;
    bool pen = false;
    const size_t n = std::min(s.x.size(), s.y.size());
    for (size_t i = 0; i < n; ++i) {
      if (!sx.usable(s.x[i]) || !sy.usable(s.y[i])) { pen = false; continue; }
      path += (pen ? " L" : " M") + num(sx.map(s.x[i])) + " " + num(sy.map(s.y[i]));
      pen = true;
    }
    if (s.line && !path.empty())
      os << "<path d=\"" << path << "\" fill=\"none\" stroke=\"" << col << "\" stroke-width=\"2\""
         << (s.dashed ? " stroke-dasharray=\"7,4\"" : "") << " stroke-linejoin=\"round\"/>\n";
    if (s.markers)
      for (size_t i = 0; i < n; ++i)
        if (sx.usable(s.x[i]) && sy.usable(s.y[i]))
          os << "<circle cx=\"" << num(sx.map(s.x[i])) << "\" cy=\"" << num(sy.map(s.y[i]))
             << "\" r=\"3.2\" fill=\"white\" stroke=\"" << col << "\" stroke-width=\"1.6\"/>\n";
  }
  os << "</g>\n";
  // legend, top right inside the frame
  std::vector<size_t> named;
  for (size_t si = 0; si < p.series.size(); ++si)
    if (!p.series[si].name.empty()) named.push_back(si);
  if (!named.empty()) {
    size_t longest = 0;
    for (size_t si : named) longest = std::max(longest, p.series[si].name.size());
    const double lw = 46 + 7.2 * double(longest), lh = 8 + 19 * double(named.size());
    Plot::Corner corner = p.legend;
    const auto box = [&](Plot::Corner c, double& bx, double& by) {
      const bool right = c == Plot::Corner::top_right || c == Plot::Corner::bottom_right;
      const bool topc = c == Plot::Corner::top_right || c == Plot::Corner::top_left;
      bx = right ? px1 - lw - 8 : px0 + 8;
      by = topc ? py1 + 8 : py0 - lh - 8;
    };
    if (corner == Plot::Corner::automatic) {
      size_t best = std::numeric_limits<size_t>::max();
      for (Plot::Corner c : {Plot::Corner::top_right, Plot::Corner::top_left, Plot::Corner::bottom_right,
                             Plot::Corner::bottom_left}) {
        double bx = 0, by = 0;
        box(c, bx, by);
        size_t hits = 0;
        for (const Series& se : p.series)
          for (size_t i = 0; i < se.x.size() && i < se.y.size(); ++i) {
            if (!sx.usable(se.x[i]) || !sy.usable(se.y[i])) continue;
            const double X = sx.map(se.x[i]), Y = sy.map(se.y[i]);
            hits += (X >= bx - 4 && X <= bx + lw + 4 && Y >= by - 4 && Y <= by + lh + 4) ? 1 : 0;
          }
        if (hits < best) { best = hits; corner = c; }
      }
    }
    double lx = 0, ly = 0;
    box(corner, lx, ly);
    os << "<rect x=\"" << num(lx) << "\" y=\"" << num(ly) << "\" width=\"" << num(lw) << "\" height=\"" << num(lh)
       << "\" fill=\"white\" fill-opacity=\"0.9\" stroke=\"#999\"/>\n";
    for (size_t k = 0; k < named.size(); ++k) {
      const Series& s = p.series[named[k]];
      const std::string col = s.color.empty() ? palette(named[k]) : s.color;
      const double Y = ly + 14 + 19 * double(k);
      if (s.line)
        os << "<line x1=\"" << num(lx + 8) << "\" y1=\"" << num(Y) << "\" x2=\"" << num(lx + 34) << "\" y2=\""
           << num(Y) << "\" stroke=\"" << col << "\" stroke-width=\"2\""
           << (s.dashed ? " stroke-dasharray=\"7,4\"" : "") << "/>\n";
      if (s.markers)
        os << "<circle cx=\"" << num(lx + 21) << "\" cy=\"" << num(Y) << "\" r=\"3.2\" fill=\"white\" stroke=\""
           << col << "\" stroke-width=\"1.6\"/>\n";
      os << "<text x=\"" << num(lx + 40) << "\" y=\"" << num(Y + 4.5) << "\" font-size=\"13\">" << esc(s.name)
         << "</text>\n";
    }
  }
}

}  // namespace detail


ASE_INLINE std::string render_stack(const std::vector<Plot>& plots) {
  double W = 0, H = 0;
  for (const Plot& p : plots) {
    ASE_THROW_UNLESS(p.width >= 200 && p.height >= 150,
                     "ase::io::svg::render: plot size must be at least 200 x 150; found " << p.width << " x "
                                                                                          << p.height);
    for (const Series& s : p.series)
      ASE_THROW_UNLESS(s.x.size() == s.y.size(), "ase::io::svg::render: series '"
                                                     << s.name << "' has " << s.x.size() << " x values and "
                                                     << s.y.size() << " y values");
    W = std::max(W, p.width);
    H += p.height;
  }
  std::ostringstream os;
  os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\""
     << detail::num(W) << "\" height=\"" << detail::num(H) << "\" viewBox=\"0 0 " << detail::num(W) << " "
     << detail::num(H) << "\" font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\">\n";
  os << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  double y = 0;
  for (const Plot& p : plots) {
    detail::panel(os, p, y);
    y += p.height;
  }
  os << "</svg>\n";
  return os.str();
}

ASE_INLINE std::string render(const Plot& p) { return render_stack({p}); }

ASE_INLINE void write(const std::string& path, const std::vector<Plot>& plots) {
  check_path("ase::io::svg::write", path);
  const std::string doc = render_stack(plots);  // invalid plots throw before the file is touched
  write_file("ase::io::svg::write", path, doc);  // whole or not at all
}

}  // namespace ase::io::svg
