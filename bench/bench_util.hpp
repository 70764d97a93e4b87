// Small helpers shared by the benchmark programs (bench/accuracy.cpp, bench/speed.cpp):
// number formatting, a markdown table builder, a worker pool over indices, and a minimal SVG
// line-chart writer (no dependencies; the plots are simple enough to write by hand).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace sdofid_bench {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// printf-style formatting of one value into a std::string.
template <typename... Args>
std::string fmt(const char* format, Args... args) {
  const int n = std::snprintf(nullptr, 0, format, args...);
  if (n <= 0) return {};
  std::string out(static_cast<std::size_t>(n) + 1, '\0');
  std::snprintf(out.data(), out.size(), format, args...);
  out.resize(static_cast<std::size_t>(n));
  return out;
}

/// A share k / n in % with its Wilson score 95 % interval, "96.0 % (92.3-98.0)"; "-" for n = 0.
inline std::string wilson_share(std::size_t k, std::size_t n) {
  if (n == 0) return "-";
  constexpr double z = 1.959963984540054;  // the normal distribution's 97.5 % quantile
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn;
  const double d = 1 + z * z / nn;
  const double c = (p + z * z / (2.0 * nn)) / d;
  const double h = z * std::sqrt(p * (1 - p) / nn + z * z / (4.0 * nn * nn)) / d;
  return fmt("%.1f %% (%.1f-%.1f)", 100 * p, 100 * std::max(0.0, c - h), 100 * std::min(1.0, c + h));
}

/// A number for a table: "-" when not finite, else printf with `format`.
inline std::string cell(double v, const char* format = "%.3g") {
  return std::isfinite(v) ? fmt(format, v) : std::string("-");
}

/// A GitHub-flavoured markdown table.
class MarkdownTable {
 public:
  explicit MarkdownTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  [[nodiscard]] bool empty() const { return rows_.empty(); }
  [[nodiscard]] std::string str() const {
    std::string out = line(header_);
    std::vector<std::string> rule(header_.size(), "---");
    out += line(rule);
    for (const auto& r : rows_) out += line(r);
    return out;
  }

 private:
  static std::string line(const std::vector<std::string>& cells) {
    std::string s = "|";
    for (const auto& c : cells) s += " " + c + " |";
    return s + "\n";
  }
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// Runs job(i) for i in [0, count) on `threads` worker threads (dynamic scheduling), calling
/// progress(done, count) from the calling thread about every `progress_period_s` seconds.
inline void parallel_for(std::size_t count, unsigned threads,
                         const std::function<void(std::size_t)>& job,
                         const std::function<void(std::size_t, std::size_t)>& progress,
                         double progress_period_s = 5.0) {
  std::atomic<std::size_t> next{0}, done{0};
  std::vector<std::thread> pool;
  threads = std::max(1u, threads);
  for (unsigned w = 0; w < threads; ++w) {
    pool.emplace_back([&] {
      for (std::size_t i; (i = next.fetch_add(1)) < count;) {
        job(i);
        done.fetch_add(1);
      }
    });
  }
  auto last = std::chrono::steady_clock::now();
  while (done.load() < count) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last).count() >= progress_period_s) {
      last = now;
      if (progress) progress(done.load(), count);
    }
  }
  for (auto& t : pool) t.join();
  if (progress) progress(count, count);
}

// ---------------------------------------------------------------------------------------------
// SVG line charts.

/// One curve of a chart. Points with a non-finite (or, on a log axis, non-positive) coordinate
/// are skipped and break the line.
struct SvgSeries {
  std::string label;
  std::vector<double> x, y;
  std::string color = "#1f77b4";
  bool line = true;     ///< connect the points
  bool markers = true;  ///< draw a dot at every point
  bool dashed = false;
  double marker_radius = 3.0;
  double opacity = 1.0;
};

/// A horizontal reference line (e.g. R = 1).
struct SvgReference {
  double y = 1.0;
  std::string label;
  std::string color = "#888888";
};

/// One panel: axes, curves, legend.
struct SvgChart {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  std::vector<SvgSeries> series;
  std::vector<SvgReference> references;
  /// Axis limits; NaN: from the data.
  double x_min = kNaN, x_max = kNaN, y_min = kNaN, y_max = kNaN;
  /// Explicit x tick positions (empty: automatic).
  std::vector<double> x_ticks;
};

namespace detail {

inline std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

inline std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> t;
  const int a = static_cast<int>(std::floor(std::log10(lo))),
            b = static_cast<int>(std::ceil(std::log10(hi)));
  const bool few = b - a <= 2;
  for (int e = a; e <= b; ++e) {
    for (double m : few ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
      const double v = m * std::pow(10.0, e);
      if (v >= lo * 0.999 && v <= hi * 1.001) t.push_back(v);
    }
  }
  return t;
}

inline std::vector<double> lin_ticks(double lo, double hi) {
  const double raw = (hi - lo) / 6.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(v);
  return t;
}

inline std::string tick_label(double v) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (a >= 1e4 || a < 1e-3) {
    const int e = static_cast<int>(std::floor(std::log10(a) + 1e-9));
    const double m = v / std::pow(10.0, e);
    return std::abs(m - 1.0) < 1e-9 ? fmt("1e%d", e) : fmt("%ge%d", m, e);
  }
  return fmt("%g", v);
}

}  // namespace detail

/// Renders the panels side by side, `panel_width` x `panel_height` pixels each (the legend takes
/// `legend_width` of it, right of the axes).
inline std::string render_svg(const std::vector<SvgChart>& panels, double panel_width = 580,
                              double panel_height = 380, double legend_width = 190) {
  using detail::esc;
  const double W = panel_width * static_cast<double>(panels.size()), H = panel_height;
  std::string s =
      fmt("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 "
          "%.0f %.0f\" "
          "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%%\" height=\"100%%\" "
          "fill=\"white\"/>\n",
          W, H, W, H);
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const SvgChart& c = panels[p];
    const double ox = panel_width * static_cast<double>(p);
    const double left = ox + 62, right = ox + panel_width - legend_width, top = 34, bottom = H - 48;
    // Data range.
    double x0 = c.x_min, x1 = c.x_max, y0 = c.y_min, y1 = c.y_max;
    double dx0 = INFINITY, dx1 = -INFINITY, dy0 = INFINITY, dy1 = -INFINITY;
    auto ok_x = [&](double v) { return std::isfinite(v) && (!c.log_x || v > 0); };
    auto ok_y = [&](double v) { return std::isfinite(v) && (!c.log_y || v > 0); };
    for (const auto& se : c.series) {
      for (std::size_t i = 0; i < se.x.size() && i < se.y.size(); ++i) {
        if (!ok_x(se.x[i]) || !ok_y(se.y[i])) continue;
        dx0 = std::min(dx0, se.x[i]);
        dx1 = std::max(dx1, se.x[i]);
        dy0 = std::min(dy0, se.y[i]);
        dy1 = std::max(dy1, se.y[i]);
      }
    }
    for (const auto& r : c.references) {
      dy0 = std::min(dy0, r.y);
      dy1 = std::max(dy1, r.y);
    }
    if (!std::isfinite(dx0)) dx0 = 1, dx1 = 10;
    if (!std::isfinite(dy0)) dy0 = 1, dy1 = 10;
    if (!std::isfinite(x0)) x0 = dx0;
    if (!std::isfinite(x1)) x1 = dx1;
    if (!std::isfinite(y0)) y0 = dy0;
    if (!std::isfinite(y1)) y1 = dy1;
    if (c.log_y) {
      y0 = std::pow(10.0, std::floor(std::log10(y0) * 4) / 4);
      y1 = std::pow(10.0, std::ceil(std::log10(y1) * 4) / 4);
    } else {
      const double pad = 0.05 * (y1 - y0 > 0 ? y1 - y0 : 1.0);
      y0 -= pad;
      y1 += pad;
    }
    if (c.log_x) {
      if (!(x1 > x0)) x0 /= 2, x1 *= 2;
    } else if (!(x1 > x0)) {
      x0 -= 1, x1 += 1;
    }
    if (!(y1 > y0)) y0 = c.log_y ? y0 / 2 : y0 - 1, y1 = c.log_y ? y1 * 2 : y1 + 1;
    auto tx = [&](double v) {
      const double u = c.log_x
                           ? (std::log10(v) - std::log10(x0)) / (std::log10(x1) - std::log10(x0))
                           : (v - x0) / (x1 - x0);
      return left + u * (right - left);
    };
    auto ty = [&](double v) {
      const double u = c.log_y
                           ? (std::log10(v) - std::log10(y0)) / (std::log10(y1) - std::log10(y0))
                           : (v - y0) / (y1 - y0);
      return bottom - u * (bottom - top);
    };
    s += fmt("<text x=\"%.1f\" y=\"20\" font-size=\"14\" font-weight=\"bold\">", left) +
         esc(c.title) + "</text>\n";
    s +=
        fmt("<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
            "stroke=\"#333\"/>\n",
            left, top, right - left, bottom - top);
    // Ticks and grid.
    const auto xt = !c.x_ticks.empty()
                        ? c.x_ticks
                        : (c.log_x ? detail::log_ticks(x0, x1) : detail::lin_ticks(x0, x1));
    for (double v : xt) {
      if (v < x0 * (c.log_x ? 0.999 : 1) - (c.log_x ? 0 : 1e-12) ||
          v > x1 * (c.log_x ? 1.001 : 1) + (c.log_x ? 0 : 1e-12))
        continue;
      const double X = tx(v);
      s += fmt("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", X, top,
               X, bottom);
      s += fmt("<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">", X, bottom + 16) +
           detail::tick_label(v) + "</text>\n";
    }
    const auto yt = c.log_y ? detail::log_ticks(y0, y1) : detail::lin_ticks(y0, y1);
    for (double v : yt) {
      const double Y = ty(v);
      s += fmt("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", left, Y,
               right, Y);
      s += fmt("<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">", left - 5, Y + 4) +
           detail::tick_label(v) + "</text>\n";
    }
    s += fmt("<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">", 0.5 * (left + right), H - 12) +
         esc(c.x_label) + "</text>\n";
    s += fmt("<text transform=\"translate(%.1f,%.1f) rotate(-90)\" text-anchor=\"middle\">",
             ox + 16, 0.5 * (top + bottom)) +
         esc(c.y_label) + "</text>\n";
    for (std::size_t k = 0; k < c.references.size(); ++k) {
      const SvgReference& r = c.references[k];
      if (!(r.y >= y0 && r.y <= y1)) continue;
      const double Y = ty(r.y);
      s +=
          fmt("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
              "stroke-dasharray=\"2,3\"/>\n",
              left, Y, right, Y, r.color.c_str());
      // Labels at the right end, alternately above and below their line.
      s += fmt("<text x=\"%.1f\" y=\"%.1f\" fill=\"%s\" font-size=\"10\" text-anchor=\"end\">",
               right - 4, k % 2 ? Y - 3 : Y + 11, r.color.c_str()) +
           esc(r.label) + "</text>\n";
    }
    // Curves.
    double ly = top + 6;
    for (const auto& se : c.series) {
      std::string path;
      bool pen = false;
      for (std::size_t i = 0; i < se.x.size() && i < se.y.size(); ++i) {
        if (!ok_x(se.x[i]) || !ok_y(se.y[i]) || se.y[i] < y0 || se.y[i] > y1) {
          pen = false;
          continue;
        }
        path += fmt("%s%.1f,%.1f ", pen ? "L" : "M", tx(se.x[i]), ty(se.y[i]));
        pen = true;
        if (se.markers)
          s += fmt(
              "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"%s\" fill-opacity=\"%.2f\"/>\n",
              tx(se.x[i]), ty(se.y[i]), se.marker_radius, se.color.c_str(), se.opacity);
      }
      if (se.line && !path.empty())
        s +=
            fmt("<path d=\"%s\" fill=\"none\" stroke=\"%s\" stroke-width=\"1.8\" "
                "stroke-opacity=\"%.2f\"%s/>\n",
                path.c_str(), se.color.c_str(), se.opacity,
                se.dashed ? " stroke-dasharray=\"6,3\"" : "");
      if (!se.label.empty()) {
        s +=
            fmt("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
                "stroke-width=\"2\"%s/>\n",
                right + 10, ly, right + 28, ly, se.color.c_str(),
                se.dashed ? " stroke-dasharray=\"6,3\"" : "");
        s += fmt("<text x=\"%.1f\" y=\"%.1f\" font-size=\"11\">", right + 32, ly + 4) +
             esc(se.label) + "</text>\n";
        ly += 16;
      }
    }
  }
  return s + "</svg>\n";
}

/// A categorical palette.
inline const std::string& palette(std::size_t i) {
  static const std::vector<std::string> colors{"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                               "#9467bd", "#8c564b", "#e377c2", "#17becf",
                                               "#7f7f7f", "#bcbd22"};
  return colors[i % colors.size()];
}

/// A bench's `--name VALUE` options (bench_routes --reps 100 --threads 2 ...); an argument
/// without a value and unknown names are ignored, as the bench mains always did.
class BenchArgs {
 public:
  BenchArgs(int argc, char** argv) {
    for (int i = 1; i + 1 < argc; i += 2) values_[argv[i]] = argv[i + 1];
  }
  [[nodiscard]] std::size_t count(const std::string& name, std::size_t fallback) const {
    const auto it = values_.find(name);
    return it == values_.end() ? fallback : std::strtoul(it->second.c_str(), nullptr, 10);
  }
  [[nodiscard]] std::string text(const std::string& name, const std::string& fallback = "") const {
    const auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
  }

 private:
  std::map<std::string, std::string> values_;
};

inline bool write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  return static_cast<bool>(f);
}

}  // namespace sdofid_bench
