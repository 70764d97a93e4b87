// plot_svg: a small hand-written SVG plotter for identifications (line and
// marker series, shaded bands, linear and log axes, legends), and the figures
// of each record kind.
#include "sdofid/output/plot.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <optional>
#include <utility>

#include "sdofid/model/oscillator.hpp"
#include "sdofid/output/report.hpp"

namespace sdofid {
namespace {

constexpr double kPi = std::numbers::pi;

// ---- Formatting
// ------------------------------------------------------------------------------

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Coordinates: one decimal is finer than a screen pixel.
std::string px(double v) {
  if (!std::isfinite(v)) v = 0.0;
  std::string s = fmt("%.1f", v);
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  if (s == "-0") s = "0";
  return s;
}

// value +- std, the value rounded to the std's second significant digit.
std::string format_pm(double v, double s) {
  if (!std::isfinite(v)) return "-";
  if (std::isinf(s) && s > 0.0) return fmt("%.6g", v) + " \u00b1 \u221e";  // unbounded
  if (!std::isfinite(s) || s <= 0.0) return fmt("%.6g", v);
  const int e = static_cast<int>(std::floor(std::log10(s)));
  const int decimals = 1 - e;
  if (decimals < 0 || decimals > 12) return fmt("%.6g", v) + " \u00b1 " + fmt("%.2g", s);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.*f \u00b1 %.*f", decimals, v, decimals, s);
  return buf;
}

// "1e+05" -> "1e5", "2.5e-05" -> "2.5e-5".
std::string short_exponent(std::string s) {
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mant = s.substr(0, e), ex = s.substr(e + 1);
  const bool neg = !ex.empty() && ex[0] == '-';
  if (!ex.empty() && (ex[0] == '+' || ex[0] == '-')) ex.erase(0, 1);
  while (ex.size() > 1 && ex[0] == '0') ex.erase(0, 1);
  return mant + "e" + (neg ? "-" : "") + ex;
}

// Lines of at most `width` characters, broken at spaces.
std::vector<std::string> wrap(const std::string& text, std::size_t width) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      lines.push_back(line);
      line = "    " + word;
    } else {
      line += (line.empty() ? "" : " ") + word;
    }
    start = end + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

std::string tick_label(double v, double step) {
  if (v == 0.0) return "0";
  const double a = std::abs(v);
  if (a >= 1e5 || a < 1e-3) return short_exponent(fmt("%.3g", v));
  // Enough decimals for the step (2.5 x 10^k needs one more than its exponent
  // says).
  int decimals = static_cast<int>(-std::floor(std::log10(step) + 1e-9));
  const double mantissa = step / std::pow(10.0, -decimals);
  if (std::abs(mantissa - std::round(mantissa)) > 1e-6) ++decimals;
  decimals = std::clamp(decimals, 0, 8);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string log_tick_label(double v) {
  const double e = std::round(std::log10(v));
  if (std::abs(v - std::pow(10.0, e)) < 1e-9 * v && (e < -2 || e > 4)) return "1e" + fmt("%.0f", e);
  return fmt("%g", v);
}

// ---- Plot model
// ------------------------------------------------------------------------------

struct Style {
  std::string color = "#1f77b4";
  double width = 1.4;
  std::string dash;     // stroke-dasharray, empty: solid
  bool line = true;     // connect the points
  double marker = 0.0;  // marker diameter (0: none)
  double opacity = 1.0;
};

struct Curve {
  std::vector<double> x, y;
  Style style;
  std::string label;  // legend entry; empty: none
};

struct ErrorBar {
  double x, y, dy;
};

struct Shade {
  double x0, x1;
  std::string color, label;
};

struct Rule {  // a horizontal or vertical reference line
  double at;
  std::string color, label, dash = "4 3";
};

struct Panel {
  std::string title, x_label, y_label;
  bool log_y = false;
  bool equal_aspect = false;  // Nyquist
  std::optional<std::pair<double, double>> x_range, y_range;
  std::vector<Curve> curves;
  std::vector<ErrorBar> error_bars;
  std::string error_bar_color = "#d62728";
  std::vector<Shade> shades;
  std::vector<Rule> v_rules, h_rules;
  std::vector<std::string> notes;  // lines of text in the upper left corner
};

struct Range {
  double lo = kNaN, hi = kNaN;
  void add(double v) {
    if (!std::isfinite(v)) return;
    if (!(lo <= v)) lo = v;
    if (!(hi >= v)) hi = v;
  }
  [[nodiscard]] bool ok() const { return std::isfinite(lo) && std::isfinite(hi); }
};

// The decades a log axis can span: its ends 10^a must be normal doubles, so that log10 of them
// (in log_ticks and Mapper) is finite. A subnormal magnitude (1e-319) padded by 5 % of 320
// decades would underflow to 0 and log10(0) = -inf.
const double kMinLog10 = std::log10(std::numeric_limits<double>::min());
const double kMaxLog10 = std::log10(std::numeric_limits<double>::max());

Range padded(Range r, bool log) {
  if (!r.ok()) return {0.0, 1.0};
  if (log) {
    if (!(r.lo > 0.0)) return {0.1, 10.0};  // nothing positive to draw on a log axis
    double a = std::log10(r.lo), b = std::log10(r.hi);
    if (b - a < 1e-9) a -= 0.5, b += 0.5;
    const double p = 0.05 * (b - a);
    return {std::pow(10.0, std::clamp(a - p, kMinLog10, kMaxLog10)),
            std::pow(10.0, std::clamp(b + p, kMinLog10, kMaxLog10))};
  }
  if (r.hi - r.lo <= 1e-12 * std::max(std::abs(r.lo), std::abs(r.hi))) {
    const double d = r.lo == 0.0 ? 1.0 : 0.1 * std::abs(r.lo);
    return {r.lo - d, r.hi + d};
  }
  const double p = 0.05 * (r.hi - r.lo);
  return {r.lo - p, r.hi + p};
}

struct Mapper {
  double x0, x1, y0, y1;   // data range
  double left, top, w, h;  // pixel box
  bool log_y;
  [[nodiscard]] double X(double x) const { return left + (x - x0) / (x1 - x0) * w; }
  [[nodiscard]] double Y(double y) const {
    if (log_y) {
      const double a = std::log10(y0), b = std::log10(y1);
      return top + h - (std::log10(y) - a) / (b - a) * h;
    }
    return top + h - (y - y0) / (y1 - y0) * h;
  }
};

// Ticks of a log axis over [lo, hi], 0 < lo < hi finite (padded keeps them so; the exponents
// are clamped to the double range all the same, so that the casts to int stay defined).
std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> t;
  const auto exponent = [](double v) {
    return std::isnan(v) ? 0.0 : std::clamp(v, kMinLog10 - 1.0, kMaxLog10 + 1.0);
  };
  const int a = static_cast<int>(std::ceil(exponent(std::log10(lo) - 1e-9)));
  const int b = static_cast<int>(std::floor(exponent(std::log10(hi) + 1e-9)));
  if (b - a >= 1) {
    const int step = std::max(1, (b - a + 1) / 7 + 1);
    for (int e = a; e <= b; e += step) t.push_back(std::pow(10.0, e));
    return t;
  }
  for (int e = a - 1; e <= b; ++e) {  // less than two decades: 1, 2, 5 x 10^e
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      if (v >= lo && v <= hi) t.push_back(v);
    }
  }
  if (t.size() < 2) return nice_ticks(lo, hi, 4);
  return t;
}

class Svg {
 public:
  std::string out;
  void text(double x, double y, std::string_view s, const std::string& attrs = {}) {
    out += "<text x=\"" + px(x) + "\" y=\"" + px(y) + "\"" + (attrs.empty() ? "" : " " + attrs) +
           ">" + xml_escape(s) + "</text>\n";
  }
  void line(double x1, double y1, double x2, double y2, const std::string& attrs) {
    out += "<line x1=\"" + px(x1) + "\" y1=\"" + px(y1) + "\" x2=\"" + px(x2) + "\" y2=\"" +
           px(y2) + "\" " + attrs + "/>\n";
  }
  void rect(double x, double y, double w, double h, const std::string& attrs) {
    out += "<rect x=\"" + px(x) + "\" y=\"" + px(y) + "\" width=\"" + px(w) + "\" height=\"" +
           px(h) + "\" " + attrs + "/>\n";
  }
};

std::string stroke(const Style& s) {
  std::string a =
      "fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"" + fmt("%g", s.width) + "\"";
  if (!s.dash.empty()) a += " stroke-dasharray=\"" + s.dash + "\"";
  if (s.opacity < 1.0) a += " stroke-opacity=\"" + fmt("%g", s.opacity) + "\"";
  return a + " stroke-linejoin=\"round\"";
}

// Path data of a curve: polyline segments (broken at non-finite points),
// decimated.
std::string path_data(const Curve& c, const Mapper& m, bool markers) {
  const std::size_t n = std::min(c.x.size(), c.y.size());
  std::vector<std::size_t> idx;
  // Decimate curves over an increasing x only (not the Nyquist plot's Re-Im path).
  if (!markers && std::is_sorted(c.x.begin(), c.x.begin() + static_cast<std::ptrdiff_t>(n))) {
    idx = minmax_decimate(std::span<const double>(c.x.data(), n),
                          std::span<const double>(c.y.data(), n),
                          static_cast<std::size_t>(std::max(1.0, m.w)));
  } else {
    idx.resize(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
  }
  std::string d;
  bool pen = false;
  for (std::size_t i : idx) {
    const double x = c.x[i], y = c.y[i];
    if (!std::isfinite(x) || !std::isfinite(y) || (m.log_y && !(y > 0.0))) {
      pen = false;
      continue;
    }
    const std::string p = px(m.X(x)) + " " + px(m.Y(y));
    if (markers) {
      d += "M" + p + "h0";  // a round-capped zero-length segment is a dot
    } else {
      d += (pen ? "L" : "M") + p;
      pen = true;
    }
  }
  return d;
}

// Draws a panel into the box (x, y, w, h) of the figure; `id` makes its clip
// path unique.
void draw_panel(Svg& svg, const Panel& p, double bx, double by, double bw, double bh,
                const std::string& id) {
  const double left = bx + 72, top = by + 26, w = bw - 72 - 16, h = bh - 26 - 46;
  Range xr, yr;
  for (const Curve& c : p.curves) {
    const std::size_t n = std::min(c.x.size(), c.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(c.x[i]) || !std::isfinite(c.y[i])) continue;
      if (p.log_y && !(c.y[i] > 0.0)) continue;
      if (p.x_range && (c.x[i] < p.x_range->first || c.x[i] > p.x_range->second)) continue;
      xr.add(c.x[i]);
      yr.add(c.y[i]);
    }
  }
  for (const ErrorBar& e : p.error_bars) {
    xr.add(e.x);
    if (!p.log_y || e.y - e.dy > 0) yr.add(e.y - e.dy);
    yr.add(e.y + e.dy);
  }
  for (const Rule& r : p.h_rules) {
    if (!p.log_y || r.at > 0) yr.add(r.at);
  }
  Range X = padded(xr, false), Y = padded(yr, p.log_y);
  if (p.x_range) X = {p.x_range->first, p.x_range->second};
  if (p.y_range) Y = {p.y_range->first, p.y_range->second};
  if (p.equal_aspect) {  // one data unit is as long on both axes
    const double sx = (X.hi - X.lo) / w, sy = (Y.hi - Y.lo) / h, s = std::max(sx, sy);
    const double cx = 0.5 * (X.lo + X.hi), cy = 0.5 * (Y.lo + Y.hi);
    X = {cx - 0.5 * s * w, cx + 0.5 * s * w};
    Y = {cy - 0.5 * s * h, cy + 0.5 * s * h};
  }
  const Mapper m{X.lo, X.hi, Y.lo, Y.hi, left, top, w, h, p.log_y};

  svg.out += "<g class=\"panel\" id=\"" + id + "\">\n";
  svg.out += "<clipPath id=\"" + id + "-clip\"><rect x=\"" + px(left) + "\" y=\"" + px(top) +
             "\" width=\"" + px(w) + "\" height=\"" + px(h) + "\"/></clipPath>\n";
  svg.text(left, by + 17, p.title, "class=\"panel-title\" font-size=\"13\" font-weight=\"bold\"");
  svg.rect(left, top, w, h, "fill=\"#fcfcfc\" stroke=\"none\"");

  // Grid, ticks and tick labels.
  const std::vector<double> xt = nice_ticks(X.lo, X.hi, std::max(3, static_cast<int>(w / 90)));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  for (double t : xt) {
    const double x = m.X(t);
    svg.line(x, top, x, top + h, "stroke=\"#e4e4e4\"");
    svg.line(x, top + h, x, top + h + 4, "stroke=\"#444\"");
    svg.text(x, top + h + 16, tick_label(t, xstep), "text-anchor=\"middle\" font-size=\"11\"");
  }
  const std::vector<double> yt =
      p.log_y ? log_ticks(Y.lo, Y.hi)
              : nice_ticks(Y.lo, Y.hi, std::max(3, static_cast<int>(h / 38)));
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double t : yt) {
    const double y = m.Y(t);
    svg.line(left, y, left + w, y, "stroke=\"#e4e4e4\"");
    svg.line(left - 4, y, left, y, "stroke=\"#444\"");
    svg.text(left - 6, y + 4, p.log_y ? log_tick_label(t) : tick_label(t, ystep),
             "text-anchor=\"end\" font-size=\"11\"");
  }

  // Data, clipped to the plot area.
  svg.out += "<g clip-path=\"url(#" + id + "-clip)\">\n";
  for (const Shade& s : p.shades) {
    const double a = m.X(std::max(s.x0, X.lo)), b = m.X(std::min(s.x1, X.hi));
    if (b > a) svg.rect(a, top, b - a, h, "fill=\"" + s.color + "\" fill-opacity=\"0.35\"");
  }
  for (const Rule& r : p.h_rules) {
    if (p.log_y && !(r.at > 0)) continue;
    svg.line(left, m.Y(r.at), left + w, m.Y(r.at),
             "stroke=\"" + r.color + "\" stroke-width=\"1\" stroke-dasharray=\"" + r.dash + "\"");
  }
  for (const Rule& r : p.v_rules) {
    svg.line(m.X(r.at), top, m.X(r.at), top + h,
             "stroke=\"" + r.color + "\" stroke-width=\"1\" stroke-dasharray=\"" + r.dash + "\"");
  }
  for (const Curve& c : p.curves) {
    if (c.style.line) {
      const std::string d = path_data(c, m, false);
      if (!d.empty()) svg.out += "<path d=\"" + d + "\" " + stroke(c.style) + "/>\n";
    }
    if (c.style.marker > 0.0) {
      const std::string d = path_data(c, m, true);
      Style s = c.style;
      s.width = c.style.marker;
      s.dash.clear();
      if (!d.empty())
        svg.out += "<path d=\"" + d + "\" " + stroke(s) + " stroke-linecap=\"round\"/>\n";
    }
  }
  if (!p.error_bars.empty()) {
    std::string d;
    for (const ErrorBar& e : p.error_bars) {
      if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.dy)) continue;
      const double lo = p.log_y ? std::max(e.y - e.dy, Y.lo) : e.y - e.dy;
      const double x = m.X(e.x), a = m.Y(lo), b = m.Y(e.y + e.dy);
      d += "M" + px(x) + " " + px(a) + "V" + px(b) + "M" + px(x - 4) + " " + px(a) + "h8M" +
           px(x - 4) + " " + px(b) + "h8";
    }
    if (!d.empty())
      svg.out += "<path d=\"" + d + "\" fill=\"none\" stroke=\"" + p.error_bar_color +
                 "\" stroke-width=\"1.2\"/>\n";
  }
  svg.out += "</g>\n";
  svg.rect(left, top, w, h, "fill=\"none\" stroke=\"#444\"");

  // Axis labels.
  svg.text(left + 0.5 * w, top + h + 36, p.x_label, "class=\"x-label\" text-anchor=\"middle\"");
  const double ly = top + 0.5 * h, lx = bx + 16;
  svg.out += "<text class=\"y-label\" x=\"" + px(lx) + "\" y=\"" + px(ly) +
             "\" text-anchor=\"middle\" transform=\"rotate(-90 " + px(lx) + " " + px(ly) + ")\">" +
             xml_escape(p.y_label) + "</text>\n";

  // The legend, with the notes as lines without a symbol, in the corner that
  // hides least.
  std::vector<std::pair<Style, std::string>> entries;
  for (const Curve& c : p.curves)
    if (!c.label.empty()) entries.emplace_back(c.style, c.label);
  for (const Shade& s : p.shades) {
    if (s.label.empty()) continue;
    Style st;
    st.color = s.color;
    st.width = 9;
    st.opacity = 0.5;
    entries.emplace_back(st, s.label);
  }
  for (const auto* rules : {&p.v_rules, &p.h_rules}) {
    for (const Rule& r : *rules) {
      if (r.label.empty()) continue;
      Style st;
      st.color = r.color;
      st.width = 1;
      st.dash = r.dash;
      entries.emplace_back(st, r.label);
    }
  }
  for (const std::string& n : p.notes) {
    Style st;
    st.color = "none";
    entries.emplace_back(st, n);
  }
  if (!entries.empty()) {
    std::size_t longest = 0;
    for (const auto& e : entries) longest = std::max(longest, e.second.size());
    const double lw = 34 + 6.4 * static_cast<double>(longest),
                 lh = 16.0 * static_cast<double>(entries.size()) + 6;
    // The corner that hides the fewest data points (upper left only without
    // notes).
    struct Corner {
      double x, y;
    };
    std::vector<Corner> corners{{left + w - lw - 6, top + 6},
                                {left + w - lw - 6, top + h - lh - 6},
                                {left + 6, top + h - lh - 6},
                                {left + 6, top + 6}};
    std::vector<std::size_t> hidden(corners.size(), 0);
    for (const Curve& c : p.curves) {
      const std::size_t n = std::min(c.x.size(), c.y.size());
      const std::size_t stride = std::max<std::size_t>(1, n / 2000);
      for (std::size_t i = 0; i < n; i += stride) {
        if (!std::isfinite(c.x[i]) || !std::isfinite(c.y[i]) || (p.log_y && !(c.y[i] > 0)))
          continue;
        const double X = m.X(c.x[i]), Y = m.Y(c.y[i]);
        for (std::size_t k = 0; k < corners.size(); ++k)
          if (X >= corners[k].x && X <= corners[k].x + lw && Y >= corners[k].y &&
              Y <= corners[k].y + lh)
            ++hidden[k];
      }
    }
    const std::size_t best =
        static_cast<std::size_t>(std::min_element(hidden.begin(), hidden.end()) - hidden.begin());
    const double lx0 = corners[best].x, ly0 = corners[best].y;
    svg.out += "<g class=\"legend\">\n";
    svg.rect(lx0, ly0, lw, lh, "fill=\"white\" fill-opacity=\"0.85\" stroke=\"#bbb\"");
    double yy = ly0 + 14;
    for (const auto& [st, label] : entries) {
      if (st.color == "none") {
        svg.text(lx0 + 8, yy, label, "class=\"note\" font-size=\"11.5\"");
        yy += 16;
        continue;
      }
      if (st.line || st.marker <= 0.0) {
        svg.line(lx0 + 6, yy - 4, lx0 + 26, yy - 4, stroke(st));
      }
      if (st.marker > 0.0) {
        svg.out += "<circle cx=\"" + px(lx0 + 16) + "\" cy=\"" + px(yy - 4) + "\" r=\"" +
                   fmt("%g", 0.5 * st.marker + 0.5) + "\" fill=\"" + st.color + "\"/>\n";
      }
      svg.text(lx0 + 30, yy, label, "font-size=\"11.5\"");
      yy += 16;
    }
    svg.out += "</g>\n";
  }
  svg.out += "</g>\n";
}

// ---- Figures
// ---------------------------------------------------------------------------------

const Estimate* find_estimate(const Identification& id, std::string_view method) {
  for (const Estimate& e : id.estimates)
    if (e.method == method) return &e;
  return nullptr;
}

double number(const Estimate* e, std::string_view name) {
  if (!e) return kNaN;
  for (const auto& [k, v] : e->numbers)
    if (k == name) return v;
  return kNaN;
}

const std::vector<double>* series(const Estimate* e, std::string_view name) {
  if (!e) return nullptr;
  for (const Series& s : e->series)
    if (s.name == name) return &s.values;
  return nullptr;
}

constexpr const char* kData = "#1f77b4";
constexpr const char* kFit = "#ff7f0e";
constexpr const char* kEnvelope = "#2ca02c";
constexpr const char* kResidual = "#7f7f7f";
constexpr const char* kBand = "#9ecae1";
constexpr const char* kRule = "#d62728";
constexpr const char* kPeak = "#9467bd";

Style data_style(bool markers = false) {
  Style s;
  s.color = kData;
  s.width = 1.2;
  if (markers) s.marker = 4.5;
  return s;
}
Style fit_style() {
  Style s;
  s.color = kFit;
  s.width = 1.8;
  return s;
}

std::string response_label(const Identification& id) {
  return id.channel.empty() ? std::string("response") : "response (" + id.channel + ")";
}

// Data minus the fitted time series (id.curves, same length), with the residual rms as rules.
Panel residual_panel(const Identification& id, const std::string& fitted,
                     const std::string& quantity) {
  const Curves& c = id.curves;
  Panel r;
  r.title = "Residual: data \u2212 " + fitted;
  r.x_label = "time [s]";
  r.y_label = "residual (" + quantity + ")";
  std::vector<double> res(c.x.size());
  for (std::size_t i = 0; i < res.size(); ++i) res[i] = c.data[i] - c.fit[i];
  Style s;
  s.color = kResidual;
  s.width = 1;
  r.curves.push_back({c.x, std::move(res), s, ""});
  if (std::isfinite(id.fit.residual_rms)) {
    r.h_rules.push_back(
        {id.fit.residual_rms, kRule, "\u00b1 residual rms " + fmt("%.3g", id.fit.residual_rms)});
    r.h_rules.push_back({-id.fit.residual_rms, kRule, ""});
  }
  return r;
}

std::vector<Panel> free_decay_panels(const Identification& id, const PlotExtras& ex,
                                     std::vector<std::pair<int, int>>& layout) {
  std::vector<Panel> panels;
  const Curves& c = id.curves;
  const bool window = std::isfinite(id.window_start_s) && std::isfinite(id.window_end_s);
  if (!ex.record_time_s.empty() && ex.record_time_s.size() == ex.record_values.size()) {
    Panel p;
    p.title = "Record and analysed window";
    p.x_label = "time [s]";
    p.y_label = response_label(id);
    Style s = data_style();
    s.color = "#555";
    s.width = 1;
    p.curves.push_back({ex.record_time_s, ex.record_values, s, "record"});
    if (window)
      p.shades.push_back({id.window_start_s, id.window_end_s, kBand,
                          "analysed window " + fmt("%.4g", id.window_start_s) + " .. " +
                              fmt("%.4g", id.window_end_s) + " s"});
    panels.push_back(std::move(p));
    layout.push_back({1, 1});
  }
  if (!c.x.empty()) {
    Panel p;
    p.title = "Analysed window: data, fitted response and envelope";
    p.x_label = "time [s]";
    p.y_label = response_label(id);
    // Data as dots while they can be told apart, so that the fit drawn through
    // them shows.
    Style ds = data_style(c.x.size() <= 1500);
    if (ds.marker > 0.0) {
      ds.line = false;
      ds.marker = 3.5;
    }
    p.curves.push_back({c.x, c.data, ds, "data"});
    if (c.fit.size() == c.x.size()) {
      Style fs = fit_style();
      fs.width = 1.3;
      p.curves.push_back({c.x, c.fit, fs, "fit (" + id.recommended.method + ")"});
    }
    // The half-cycle peaks the log decrement used.
    const auto* pt = series(find_estimate(id, "log_decrement"), "peak_time_s");
    const auto* px = series(find_estimate(id, "log_decrement"), "peak_record_value");
    if (pt && px && !pt->empty() && pt->size() == px->size()) {
      Style ps;
      ps.color = kPeak;
      ps.line = false;
      ps.marker = 5;
      // Thousands of peaks would be a solid band of markers (and a large file): every k-th.
      const std::size_t k = (pt->size() + 599) / 600;
      Curve pc{{},
               {},
               ps,
               k > 1 ? "half-cycle peaks (every " + std::to_string(k) + "th)"
                     : std::string("half-cycle peaks (log decrement)")};
      for (std::size_t i = 0; i < pt->size(); i += k) {
        pc.x.push_back((*pt)[i]);
        pc.y.push_back((*px)[i]);
      }
      p.curves.push_back(std::move(pc));
    }
    // Envelope offset + drift t +- A exp(-zeta w_n t) of the fitted mode
    // (THEORY.md section 2): x(t) = d0 EC + (v0 + zeta w_n d0) ES has amplitude
    // A = sqrt(d0^2 + ((v0 + zeta w_n d0) / w_d)^2).
    const Estimate* tf = find_estimate(id, "time_fit");
    const double d0 = number(tf, "initial_displacement"), v0 = number(tf, "initial_velocity");
    const double off = number(tf, "offset"), drift = number(tf, "drift_per_s");
    if (tf && std::isfinite(d0) && std::isfinite(v0) && tf->damping_ratio < 1.0) {
      const double wn = 2 * kPi * tf->natural_frequency_hz, z = tf->damping_ratio;
      const double wd = wn * std::sqrt(1 - z * z);
      const double a = std::hypot(d0, (v0 + z * wn * d0) / wd);
      Curve up{{}, {}, {}, "envelope \u00b1A e^(\u2212\u03b6\u03c9\u2099t)"}, down;
      up.style.color = down.style.color = kEnvelope;
      up.style.dash = down.style.dash = "6 4";
      up.style.width = down.style.width = 1.3;
      // The envelope is smooth: 400 points suffice.
      const double t0 = c.x.front(), t1 = c.x.back();
      for (int k = 0; k <= 400; ++k) {
        const double t = t0 + (t1 - t0) * k / 400.0, tau = t - t0;
        const double base =
            (std::isfinite(off) ? off : 0.0) + (std::isfinite(drift) ? drift * tau : 0.0);
        const double e = a * std::exp(-z * wn * tau);
        up.x.push_back(t);
        up.y.push_back(base + e);
        down.x.push_back(t);
        down.y.push_back(base - e);
      }
      p.curves.push_back(std::move(up));
      p.curves.push_back(std::move(down));
    }
    panels.push_back(std::move(p));
    layout.push_back({1, 1});
    if (c.fit.size() == c.x.size()) {
      panels.push_back(
          residual_panel(id, "fit", id.channel.empty() ? std::string("response") : id.channel));
      layout.push_back({1, 1});
    }
  }

  // ln(peak) against cycle (THEORY.md section 3): the peaks follow from the
  // per-cycle series, ln x_0 = ln sqrt(x_0 x_1) + delta_0 / 2 and ln x_{k+1} =
  // ln x_k - delta_k.
  const Estimate* ld = find_estimate(id, "log_decrement");
  const Estimate* lr = find_estimate(id, "log_decrement_regression");
  const auto* amp = series(ld, "cycle_amplitude");
  const auto* dlt = series(ld, "cycle_delta");
  int bottom = 0;
  if (amp && dlt && !amp->empty() && amp->size() == dlt->size() && (*amp)[0] > 0.0) {
    Panel p;
    p.title = "Logarithmic decrement: ln(peak) against cycle";
    p.x_label = "cycle k";
    p.y_label = "ln(peak height)";
    std::vector<double> k, lnx;
    double l = std::log((*amp)[0]) + 0.5 * (*dlt)[0];
    for (std::size_t i = 0; i <= dlt->size(); ++i) {
      k.push_back(static_cast<double>(i));
      lnx.push_back(l);
      if (i < dlt->size()) l -= (*dlt)[i];
    }
    Style ms = data_style(true);
    ms.line = false;
    ms.marker = 7;
    p.curves.push_back({k, lnx, ms, "peaks"});
    // The least-squares line ln x_k = c - delta k (the regression estimator's).
    const double n = static_cast<double>(k.size());
    double kb = 0, yb = 0;
    for (std::size_t i = 0; i < k.size(); ++i) kb += k[i], yb += lnx[i];
    kb /= n;
    yb /= n;
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < k.size(); ++i)
      sxx += (k[i] - kb) * (k[i] - kb), sxy += (k[i] - kb) * (lnx[i] - yb);
    if (sxx > 0) {
      const double slope = sxy / sxx, c0 = yb - slope * kb;
      const double delta_std = number(lr, "delta_std");
      p.curves.push_back({{k.front(), k.back()},
                          {c0 + slope * k.front(), c0 + slope * k.back()},
                          fit_style(),
                          "line, \u03b4 = " + format_pm(-slope, delta_std)});
    }
    if (lr && std::isfinite(lr->damping_ratio))
      p.notes.push_back("\u03b6 = " + format_pm(lr->damping_ratio, lr->damping_ratio_std) +
                        " (regression)");
    panels.push_back(std::move(p));
    ++bottom;
  }
  // zeta against amplitude: per cycle, and per amplitude class with its
  // standard error.
  const auto* tamp = series(lr, "table_amplitude");
  const auto* tz = series(lr, "table_damping_ratio");
  const auto* tzs = series(lr, "table_damping_ratio_std");
  const auto* cz = series(ld, "cycle_damping_ratio");
  if ((tamp && tz && !tamp->empty()) || (amp && cz && !amp->empty())) {
    Panel p;
    p.title = "Damping ratio against amplitude";
    p.x_label = "amplitude (" + (id.channel.empty() ? std::string("response") : id.channel) + ")";
    p.y_label = "damping ratio \u03b6";
    if (amp && cz && amp->size() == cz->size()) {
      Style s;
      s.color = "#aaa";
      s.line = false;
      s.marker = 4;
      p.curves.push_back({*amp, *cz, s, "per cycle"});
    }
    if (tamp && tz && tamp->size() == tz->size()) {
      Style s = data_style(true);
      s.marker = 7;
      s.color = kRule;
      p.curves.push_back({*tamp, *tz, s, "per amplitude class \u00b1 std"});
      if (tzs && tzs->size() == tz->size())
        for (std::size_t i = 0; i < tz->size(); ++i)
          p.error_bars.push_back({(*tamp)[i], (*tz)[i], (*tzs)[i]});
    }
    if (std::isfinite(id.recommended.damping_ratio))
      p.h_rules.push_back({id.recommended.damping_ratio, kFit, "\u03b6 " + id.recommended.method});
    // Keep the classes readable when single cycles scatter wildly.
    Range r;
    for (const Curve& cv : p.curves)
      if (cv.label != "per cycle")
        for (double v : cv.y) r.add(v);
    for (const ErrorBar& e : p.error_bars) r.add(e.y - e.dy), r.add(e.y + e.dy);
    r.add(id.recommended.damping_ratio);
    if (r.ok()) {
      const Range pr = padded(r, false);
      const double span = pr.hi - pr.lo;
      p.y_range = std::pair{pr.lo - 0.5 * span, pr.hi + 0.5 * span};
    }
    panels.push_back(std::move(p));
    ++bottom;
  }
  if (bottom > 0) layout.push_back({bottom, bottom});
  return panels;
}

double unwrap_step(double prev, double cur) {
  while (cur - prev > 180.0) cur -= 360.0;
  while (cur - prev < -180.0) cur += 360.0;
  return cur;
}

std::vector<double> phase_deg(const std::vector<double>& re, const std::vector<double>& im) {
  std::vector<double> out(re.size());
  for (std::size_t i = 0; i < re.size(); ++i) {
    const double p = std::atan2(im[i], re[i]) * 180.0 / kPi;
    out[i] = i == 0 ? p : unwrap_step(out[i - 1], p);
  }
  return out;
}

struct FrfView {
  std::vector<double> f, re, im;  // im empty: magnitude only (in re)
  [[nodiscard]] bool complex() const { return !im.empty() && im.size() == re.size(); }
  [[nodiscard]] std::vector<double> magnitude() const {
    std::vector<double> m(re.size());
    for (std::size_t i = 0; i < re.size(); ++i)
      m[i] = complex() ? std::hypot(re[i], im[i]) : std::abs(re[i]);
    return m;
  }
};

// The lines of `v` with frequency in [lo, hi].
FrfView restrict_to(const FrfView& v, double lo, double hi) {
  FrfView out;
  for (std::size_t i = 0; i < v.f.size() && i < v.re.size(); ++i) {
    if (v.f[i] < lo || v.f[i] > hi) continue;
    out.f.push_back(v.f[i]);
    out.re.push_back(v.re[i]);
    if (v.complex()) out.im.push_back(v.im[i]);
  }
  return out;
}

std::vector<Panel> frf_panels(const Identification& id, const FrfView& all_data, const FrfView& fit,
                              const std::vector<double>& all_coh_f,
                              const std::vector<double>& all_coh,
                              std::vector<std::pair<int, int>>& layout) {
  std::vector<Panel> panels;
  if (all_data.f.empty()) return panels;
  const std::string fit_label = "fit (" + id.recommended.method + ")";
  // When the fit covers a small part of the FRF, show its band and as much
  // again on each side: that is where data and model are compared (noise far
  // off resonance would hide it).
  FrfView data = all_data;
  std::vector<double> coh_f = all_coh_f, coh = all_coh;
  std::string around;
  if (!fit.f.empty() && all_data.f.size() > 1) {
    const double flo = fit.f.front(), fhi = fit.f.back(), w = fhi - flo;
    const double dlo = all_data.f.front(), dhi = all_data.f.back();
    if (w > 0 && w < 0.5 * (dhi - dlo)) {
      const double lo = std::max(dlo, flo - w), hi = std::min(dhi, fhi + w);
      data = restrict_to(all_data, lo, hi);
      coh_f.clear();
      coh.clear();
      for (std::size_t i = 0; i < all_coh_f.size() && i < all_coh.size(); ++i) {
        if (all_coh_f[i] >= lo && all_coh_f[i] <= hi)
          coh_f.push_back(all_coh_f[i]), coh.push_back(all_coh[i]);
      }
      around =
          ", near the fitted band (data: " + fmt("%.5g", dlo) + " .. " + fmt("%.5g", dhi) + " Hz)";
    }
  }
  const bool markers = data.f.size() <= 600;
  {
    Panel p;
    p.title = "Magnitude |H|" + around;
    p.x_label = "frequency [Hz]";
    p.y_label = "|H|" + (id.model.empty() ? std::string() : " (" + id.model + ")");
    p.log_y = true;
    Style ds = data_style(markers);
    p.curves.push_back({data.f, data.magnitude(), ds, "data"});
    if (!fit.f.empty()) p.curves.push_back({fit.f, fit.magnitude(), fit_style(), fit_label});
    const Estimate* hp = find_estimate(id, "half_power");
    const double lo = number(hp, "lower_hz"), hi = number(hp, "upper_hz"),
                 pk = number(hp, "peak_magnitude");
    if (std::isfinite(lo) && std::isfinite(hi))
      p.shades.push_back(
          {lo, hi, kBand, "half-power band " + fmt("%.5g", lo) + " .. " + fmt("%.5g", hi) + " Hz"});
    if (std::isfinite(pk) && pk > 0)
      p.h_rules.push_back({pk / std::sqrt(2.0), kEnvelope, "peak / \u221a2"});
    if (std::isfinite(id.recommended.natural_frequency_hz))
      p.v_rules.push_back({id.recommended.natural_frequency_hz, kRule, "f_n"});
    panels.push_back(std::move(p));
  }
  if (data.complex()) {
    Panel p;
    p.title = "Phase of H";
    p.x_label = "frequency [Hz]";
    p.y_label = "phase [deg]";
    std::vector<double> dp = phase_deg(data.re, data.im);
    const double fn = id.recommended.natural_frequency_hz;
    auto near = [&](const std::vector<double>& f) {
      std::size_t b = 0;
      for (std::size_t i = 0; i < f.size(); ++i)
        if (std::abs(f[i] - fn) < std::abs(f[b] - fn)) b = i;
      return b;
    };
    // The data's branch: the phase at the line nearest f_n in (-180, 180].
    if (!dp.empty()) {
      const double at = dp[near(data.f)];
      const double shift = unwrap_step(0.0, at) - at;
      for (double& v : dp) v += shift;
    }
    p.curves.push_back({data.f, dp, data_style(markers), "data"});
    if (fit.complex()) {
      std::vector<double> fp = phase_deg(fit.re, fit.im);
      // The fit on the data's branch at the line nearest f_n.
      if (!fp.empty() && !dp.empty()) {
        const double shift = unwrap_step(dp[near(data.f)], fp[near(fit.f)]) - fp[near(fit.f)];
        for (double& v : fp) v += shift;
      }
      p.curves.push_back({fit.f, fp, fit_style(), fit_label});
    }
    if (std::isfinite(id.recommended.natural_frequency_hz))
      p.v_rules.push_back({id.recommended.natural_frequency_hz, kRule, "f_n"});
    panels.push_back(std::move(p));
  }
  layout.push_back({static_cast<int>(panels.size()), static_cast<int>(panels.size())});
  int second = 0;
  if (data.complex()) {
    Panel p;
    p.title = "Nyquist plot";
    p.x_label = "Re H";
    p.y_label = "Im H";
    p.equal_aspect = true;
    p.curves.push_back({data.re, data.im, data_style(markers), "data"});
    if (fit.complex()) p.curves.push_back({fit.re, fit.im, fit_style(), fit_label});
    panels.push_back(std::move(p));
    ++second;
  }
  if (!coh.empty() && coh.size() == coh_f.size()) {
    Panel p;
    p.title = "Coherence";
    p.x_label = "frequency [Hz]";
    p.y_label = "coherence \u03b3\u00b2";
    p.y_range = std::pair{0.0, 1.05};
    Style s = data_style(coh.size() <= 600);
    s.color = "#9467bd";
    p.curves.push_back({coh_f, coh, s, "\u03b3\u00b2"});
    const Estimate* hp = find_estimate(id, "half_power");
    const double lo = number(hp, "lower_hz"), hi = number(hp, "upper_hz");
    if (std::isfinite(lo) && std::isfinite(hi))
      p.shades.push_back({lo, hi, kBand, "half-power band"});
    panels.push_back(std::move(p));
    ++second;
  }
  if (second > 0) layout.push_back({second, second});
  return panels;
}

std::vector<Panel> sweep_time_panels(const Identification& id,
                                     std::vector<std::pair<int, int>>& layout) {
  std::vector<Panel> panels;
  const Curves& c = id.curves;
  if (c.x.empty()) return panels;
  std::string out = id.channel;
  if (const auto a = out.find(" -> "); a != std::string::npos) out = out.substr(a + 4);
  Panel p;
  p.title = "Output: data and the model driven by the measured input";
  p.x_label = "time [s]";
  p.y_label = "output (" + out + ")";
  p.curves.push_back({c.x, c.data, data_style(), "data"});
  if (c.fit.size() == c.x.size()) {
    Style fs = fit_style();
    fs.width = 1.0;
    fs.opacity = 0.85;
    p.curves.push_back({c.x, c.fit, fs, "model (" + id.recommended.method + ")"});
  }
  panels.push_back(std::move(p));
  layout.push_back({1, 1});
  if (c.fit.size() == c.x.size()) {
    panels.push_back(residual_panel(id, "model", out));
    layout.push_back({1, 1});
  }
  return panels;
}

}  // namespace

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // Control characters other than tab and newline are not allowed in
        // XML 1.0.
        if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t' && ch != '\n') {
          out += ' ';
        } else {
          out += ch;
        }
    }
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return t;
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo <= 0.0) return {lo};
  target = std::max(target, 2);
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (raw <= step * 1.0000001) break;
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + 1e-9 * step; v += step) {
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    if (t.size() > 100) break;
  }
  return t;
}

std::vector<std::size_t> minmax_decimate(std::span<const double> x, std::span<const double> y,
                                         std::size_t columns) {
  const std::size_t n = std::min(x.size(), y.size());
  std::vector<std::size_t> idx;
  columns = std::max<std::size_t>(columns, 1);
  if (n <= 4 * columns) {
    idx.resize(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    return idx;
  }
  const double x0 = x[0], x1 = x[n - 1];
  const double scale = x1 > x0 ? static_cast<double>(columns) / (x1 - x0) : 0.0;
  std::size_t i = 0;
  while (i < n) {
    if (!std::isfinite(y[i])) {  // breaks the line: keep it so that the path breaks too
      idx.push_back(i++);
      continue;
    }
    const auto col = static_cast<std::size_t>(
        std::clamp((x[i] - x0) * scale, 0.0, static_cast<double>(columns - 1)));
    std::size_t j = i, lo = i, hi = i;
    while (j < n && static_cast<std::size_t>(std::clamp((x[j] - x0) * scale, 0.0,
                                                        static_cast<double>(columns - 1))) == col) {
      if (!std::isfinite(y[j])) break;
      if (y[j] < y[lo]) lo = j;
      if (y[j] > y[hi]) hi = j;
      ++j;
    }
    const std::size_t last = j > i ? j - 1 : i;
    std::size_t keep[4] = {i, std::min(lo, hi), std::max(lo, hi), last};
    for (std::size_t k : keep)
      if (idx.empty() || idx.back() != k) idx.push_back(k);
    i = j;
  }
  return idx;
}

std::string plot_svg(const Identification& id, const PlotExtras& ex, const PlotOptions& opt) {
  std::vector<Panel> panels;
  std::vector<std::pair<int, int>> rows;  // panels per row (first = count)
  const Curves& c = id.curves;
  const bool time_curves = id.kind == "free_decay" || id.recommended.method == "sweep_time_fit";
  if (id.kind == "free_decay") {
    panels = free_decay_panels(id, ex, rows);
  } else if (!time_curves) {
    // FRF curves: the fitted band of the FRF; the extras' wider FRF when given.
    FrfView data, fit;
    if (!ex.frf_frequency_hz.empty() && ex.frf_real.size() == ex.frf_frequency_hz.size()) {
      data = {ex.frf_frequency_hz, ex.frf_real, ex.frf_imag};
    } else {
      data = {c.x, c.data, c.data_imag};
    }
    if (c.fit.size() == c.x.size() && !c.x.empty()) fit = {c.x, c.fit, c.fit_imag};
    panels = frf_panels(id, data, fit, ex.frf_frequency_hz, ex.coherence, rows);
  } else {
    panels = sweep_time_panels(id, rows);
    if (!ex.frf_frequency_hz.empty() && ex.frf_real.size() == ex.frf_frequency_hz.size()) {
      // The time fit as an FRF: g H(f / f_n; zeta) (THEORY.md section 4,
      // SweepModel).
      FrfView data{ex.frf_frequency_hz, ex.frf_real, ex.frf_imag}, fit;
      const Estimate& r = id.recommended;
      const double g = number(&r, "gain");
      const auto model = parse_frf_model(id.model);
      if (std::isfinite(g) && model && std::isfinite(r.natural_frequency_hz) &&
          std::isfinite(r.damping_ratio)) {
        const double f0 = ex.frf_frequency_hz.front(), f1 = ex.frf_frequency_hz.back();
        for (int k = 0; k <= 800; ++k) {
          const double f = f0 + (f1 - f0) * k / 800.0;
          const std::complex<double> h =
              g * frf_shape(*model, f / r.natural_frequency_hz, r.damping_ratio);
          fit.f.push_back(f);
          fit.re.push_back(h.real());
          fit.im.push_back(h.imag());
        }
      }
      std::vector<Panel> more = frf_panels(id, data, fit, ex.frf_frequency_hz, ex.coherence, rows);
      for (Panel& p : more) panels.push_back(std::move(p));
    }
  }

  // Header: the record, the numbers and the warnings.
  const Estimate& r = id.recommended;
  const double W = std::max(opt.width_px, 400);
  const double RH = std::max(opt.row_height_px, 160);
  // Warnings, wrapped to the figure's width (about 6.3 px per character at 11.5
  // px).
  std::vector<std::string> warn;
  const auto columns =
      static_cast<std::size_t>(std::max(40.0, (std::max(opt.width_px, 400) - 32) / 6.3));
  for (const std::string& w : displayed_warnings(id))
    for (const std::string& l : wrap("warning: " + w, columns)) warn.push_back(l);
  const double header = 70 + 15.0 * static_cast<double>(warn.size());
  const double H = header + RH * static_cast<double>(rows.size()) + 10;
  Svg svg;
  svg.out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg.out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + px(W) + "\" height=\"" + px(H) +
             "\" viewBox=\"0 0 " + px(W) + " " + px(H) +
             "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" "
             "font-size=\"12\">\n";
  const std::string name = id.source.empty() ? std::string("record") : id.source;
  std::string kind = id.kind;
  if (!id.channel.empty()) kind += ", " + id.channel;
  if (!id.model.empty()) kind += ", model " + id.model;
  svg.out += "<title>" + xml_escape("sdof-id: " + name + " (" + kind + ")") + "</title>\n";
  svg.rect(0, 0, W, H, "fill=\"white\"");
  svg.text(16, 24, name + "  (" + kind + ")",
           "class=\"title\" font-size=\"15\" font-weight=\"bold\"");
  std::string numbers = "f_n = " + format_pm(r.natural_frequency_hz, r.natural_frequency_hz_std) +
                        " Hz    \u03b6 = " + format_pm(r.damping_ratio, r.damping_ratio_std);
  numbers += "    (" + r.method + ", \u00b1 one standard error)";
  svg.text(16, 45, numbers, "class=\"numbers\" font-size=\"13.5\" style=\"white-space:pre\"");
  std::string fitline = "fit: " + std::string(id.fit.converged ? "converged" : "NOT converged");
  if (std::isfinite(id.fit.r_squared)) fitline += ", R\u00b2 = " + fmt("%.6f", id.fit.r_squared);
  if (std::isfinite(id.fit.nrmse)) fitline += ", NRMSE = " + fmt("%.3g", id.fit.nrmse);
  if (id.kind == "frf") {
    fitline +=
        ", " + std::to_string(id.samples_used) + " of " + std::to_string(id.samples) + " lines";
  } else if (std::isfinite(id.window_start_s)) {
    fitline += ", window " + fmt("%.6g", id.window_start_s) + " .. " +
               fmt("%.6g", id.window_end_s) + " s (" + std::to_string(id.samples_used) + " of " +
               std::to_string(id.samples) + " samples at " + fmt("%.6g", id.sample_rate_hz) +
               " Hz)";
  }
  if (id.band)
    fitline +=
        ", band " + fmt("%g", id.band->low_hz) + " .. " + fmt("%g", id.band->high_hz) + " Hz";
  svg.text(16, 63, fitline, "class=\"fit\" font-size=\"12\" fill=\"#333\"");
  double wy = 63;
  for (const std::string& w : warn) {
    wy += 15;
    svg.text(16, wy, w,
             "class=\"warning\" font-size=\"11.5\" fill=\"#b35900\" "
             "style=\"white-space:pre\"");
  }
  if (panels.empty()) {
    svg.text(16, header + 20, "no curves to plot (identified without keep_curves)",
             "font-size=\"12\"");
  }

  std::size_t k = 0;
  double y = header;
  for (const auto& row : rows) {
    const int n = row.first;
    for (int j = 0; j < n && k < panels.size(); ++j, ++k) {
      const double w = (W - 10) / n;
      draw_panel(svg, panels[k], 5 + j * w, y, w, RH,
                 opt.id_prefix + "-panel-" + std::to_string(k + 1));
    }
    y += RH;
  }
  svg.out += "</svg>\n";
  return std::move(svg.out);
}

}  // namespace sdofid
