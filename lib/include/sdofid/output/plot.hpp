// Plots of an identification as a self-contained SVG document: what a reviewer needs to
// trust the numbers (the data, the fitted model, the residual, the estimators' own series).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sdofid/pipeline/identify.hpp"

namespace sdofid {

/// Layout of a plot. Defaults give a figure about 1100 px wide that reads well on screen.
struct PlotOptions {
  /// Width of the whole figure in SVG user units (px).
  int width_px = 1100;
  /// Height of one panel row, including its title and axis labels.
  int row_height_px = 290;
  /// Prefix of the element ids (clip paths) of the figure: figures inlined in one HTML
  /// page need different prefixes.
  std::string id_prefix = "sdofid";
};

/// Data that a plot can use but Identification does not carry. All optional: a panel whose
/// data is missing is left out.
struct PlotExtras {
  /// Free decay: the whole response channel (raw, not band-passed) to show the analysed
  /// window in context.
  std::vector<double> record_time_s;
  std::vector<double> record_values;
  /// FRF or sweep: the measured FRF over the whole (excited) band, real and imaginary part
  /// (magnitude in `frf_real` and empty `frf_imag` when the table has no phase).
  std::vector<double> frf_frequency_hz;
  std::vector<double> frf_real;
  std::vector<double> frf_imag;
  /// Coherence gamma^2 in [0, 1] at frf_frequency_hz (empty: none in the data).
  std::vector<double> coherence;
};

/// The SVG figure of an identification made with IdentifyOptions::keep_curves = true:
/// - free decay: the record with the analysed window shaded, the window with the fitted
///   response and its envelope offset + drift t +- A exp(-zeta w_n t) (THEORY.md section 2,
///   from the time fit's initial displacement and velocity), the residual, ln(peak) against
///   cycle with the log-decrement line ln x_k = c - delta k (section 3), and zeta against
///   amplitude;
/// - FRF (and sweeps identified in the frequency domain): |H| on a log scale and the phase
///   against frequency, data and fit, the half-power band (section 5), the coherence when
///   present, and the Nyquist plot (Re H against Im H);
/// - sweep (time-domain fit): the output and the model driven by the measured input, the
///   residual, and the FRF panels above when `extras` holds the measured FRF, with the model
///   g H(f / f_n; zeta) of the time fit (section 4) drawn through it.
/// The title names the record; f_n and zeta with their standard errors, the method and R^2
/// stand on the figure. Without curves the figure holds only the numbers.
[[nodiscard]] std::string plot_svg(const Identification& id, const PlotExtras& extras = {},
                                   const PlotOptions& options = {});

/// Indices of the samples to draw of a curve y(x) (x increasing) for a plot `columns` pixel
/// columns wide over [x.front(), x.back()]: per column the first, the minimum, the maximum
/// and the last sample, in index order, so that the drawn polyline covers the same pixels
/// as the full curve (every peak and trough stays); non-finite samples are kept (they break
/// the line). A curve with at most 4 * columns samples is kept whole. Long records are drawn
/// this way, so that the SVG of a 2-million-sample record stays small.
[[nodiscard]] std::vector<std::size_t> minmax_decimate(std::span<const double> x,
                                                       std::span<const double> y,
                                                       std::size_t columns);

/// About `target` round tick positions (1, 2, 5 x 10^k steps) covering [lo, hi].
[[nodiscard]] std::vector<double> nice_ticks(double lo, double hi, int target = 6);

/// `text` with &, <, >, " and ' escaped for XML text and attribute values.
[[nodiscard]] std::string xml_escape(std::string_view text);

}  // namespace sdofid
