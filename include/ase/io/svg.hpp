#pragma once
/// \file svg.hpp
/// \brief A small self-contained SVG line-plot writer for the diagrams the `ase`
/// program draws: V-g and V-f diagrams, RFA data against the fit per term,
/// Nyquist plots of opened loops, output PSDs.
///
/// Axes with "nice" ticks (1, 2, 5 x 10^n) or decades on log axes, axis labels,
/// a title, a legend, any number of series (lines, markers or both), reference
/// lines. Non-finite points break a line; on log axes non-positive values do.
/// Several plots can be stacked vertically in one picture (render_stack).

#include <limits>
#include <string>
#include <vector>

#include "ase/core/config.hpp"

namespace ase::io::svg {

/// \brief One data series.
struct Series {
  std::string name;            ///< legend entry (empty: not in the legend)
  std::vector<double> x, y;    ///< same length
  std::string color;           ///< CSS color; empty picks from the palette
  bool line = true;            ///< join the points
  bool markers = false;        ///< draw a circle at each point
  bool dashed = false;         ///< dashed line
};

/// \brief The series of a Nyquist plot of a SISO loop T(iω) sampled at ω > 0: the curve
/// (solid), its mirror image for ω < 0 (dashed) and the critical point +1 of the
/// positive-feedback convention u = g y of chapter 6 (black marker).
/// \param re, im Re T and Im T at the samples (vector-like: size(), operator())
/// \param positive, negative legend entries of the curve and of its mirror
template <class Re, class Im>
std::vector<Series> nyquist_series(const Re& re, const Im& im, const std::string& positive = "omega > 0",
                                   const std::string& negative = "omega < 0") {
  Series pos, neg, crit;
  pos.name = positive;
  neg.name = negative;
  neg.dashed = true;
  for (decltype(re.size()) k = 0; k < re.size(); ++k) {
    pos.x.push_back(double(re(k)));
    pos.y.push_back(double(im(k)));
    neg.x.push_back(double(re(k)));
    neg.y.push_back(-double(im(k)));
  }
  crit.name = "critical point +1 (positive feedback)";
  crit.x = {1.0};
  crit.y = {0.0};
  crit.line = false;
  crit.markers = true;
  crit.color = "#000000";
  return {pos, neg, crit};
}

/// \brief An axis: label, scale and optional fixed limits.
struct Axis {
  std::string label;
  bool log = false;                                        ///< logarithmic (decades)
  double min = std::numeric_limits<double>::quiet_NaN();  ///< NaN: from the data
  double max = std::numeric_limits<double>::quiet_NaN();  ///< NaN: from the data
};

/// \brief A horizontal or vertical reference line (e.g. g = 0, the critical point).
struct RefLine {
  bool horizontal = true;
  double value = 0.0;
  std::string label;
};

/// \brief One plot panel.
struct Plot {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  std::vector<RefLine> ref_lines;
  double width = 720;   ///< pixels
  double height = 440;  ///< pixels
  bool equal_aspect = false;  ///< same scale on both axes (Nyquist plots)
  /// Legend corner inside the frame.
  /// `automatic` picks the corner that covers the fewest data points.
  enum class Corner { automatic, top_right, top_left, bottom_right, bottom_left } legend = Corner::automatic;
};

/// \brief Renders plots stacked vertically into one SVG document.
ASE_INLINE std::string render_stack(const std::vector<Plot>& plots);

/// \brief Renders one plot as an SVG document.
ASE_INLINE std::string render(const Plot& p);

/// \brief Writes the SVG of `plots` (stacked) to `path`.
/// \throws ase::invalid_input for an invalid plot, ase::io::write_error (with the
/// operating system's reason) when the file cannot be written.
ASE_INLINE void write(const std::string& path, const std::vector<Plot>& plots);

}  // namespace ase::io::svg

#if !ASE_COMPILED
#include "ase/io/svg-inl.hpp"
#endif
