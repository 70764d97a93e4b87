// Tests of the SVG plots: well-formed XML with the panels, labels, legends and numbers a
// reviewer needs, and curves decimated so that long records stay small.
#include "sdofid/output/plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "sdofid/pipeline/identify.hpp"
#include "sdofid/model/simulate.hpp"
#include "xml_check.hpp"

namespace sdofid::test {
namespace {

bool has(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

// Every <path d=...> must hold only finite coordinates (no "nan", "inf").
void expect_clean_paths(const XmlDocument& doc) {
  for (const auto& e : doc.elements) {
    if (e.name != "path") continue;
    const auto it = e.attributes.find("d");
    ASSERT_NE(it, e.attributes.end());
    EXPECT_FALSE(it->second.empty());
    EXPECT_EQ(it->second.find("nan"), std::string::npos) << it->second.substr(0, 80);
    EXPECT_EQ(it->second.find("inf"), std::string::npos) << it->second.substr(0, 80);
  }
}

// "v \u00b1 s" with s to two significant digits and v to the same decimal place, as on the figure.
std::string pm_text(double v, double s) {
  const int decimals = 1 - static_cast<int>(std::floor(std::log10(s)));
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.*f \u00b1 %.*f", decimals, v, decimals, s);
  return buf;
}

TEST(XmlCheck, RejectsWhatIsNotWellFormed) {
  EXPECT_TRUE(parse_xml("<?xml version=\"1.0\"?>\n<a x=\"1\"><b/>t &amp; u</a>\n").ok);
  EXPECT_FALSE(parse_xml("<a><b></a></b>").ok);
  EXPECT_FALSE(parse_xml("<a><b></a>").ok);
  EXPECT_FALSE(parse_xml("<a x=1/>").ok);
  EXPECT_FALSE(parse_xml("<a>x < y</a>").ok);
  EXPECT_FALSE(parse_xml("<a>R & D</a>").ok);
  EXPECT_FALSE(parse_xml("<a/><b/>").ok);
  EXPECT_FALSE(parse_xml("<a x=\"1\" x=\"2\"/>").ok);
}

TEST(Plot, XmlEscape) {
  EXPECT_EQ(xml_escape("a<b & \"c\" > 'd'"), "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
  EXPECT_EQ(xml_escape(std::string("x\x01y")), "x y");
}

TEST(Plot, NiceTicksAreRoundAndCoverTheRange) {
  for (const auto& [lo, hi] :
       {std::pair{0.0, 1.0}, {-0.93, 1.04}, {608.6, 759.5}, {1e-5, 3e-5}, {-12.0, -3.0}}) {
    const auto t = nice_ticks(lo, hi, 6);
    ASSERT_GE(t.size(), 3u) << lo << " " << hi;
    ASSERT_LE(t.size(), 13u);
    const double step = t[1] - t[0];
    const double m = step / std::pow(10.0, std::floor(std::log10(step)));
    EXPECT_TRUE(std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 2.5) < 1e-9 ||
                std::abs(m - 5) < 1e-9)
        << step;
    EXPECT_GE(t.front(), lo - 1e-12);
    EXPECT_LT(t.front() - step, lo);  // no round value below the first one is left out
    EXPECT_LE(t.back(), hi + 1e-12);
    EXPECT_GT(t.back() + step, hi);
  }
}

TEST(Plot, MinMaxDecimationKeepsEveryExtremeOfAColumn) {
  const std::size_t n = 2'000'000, columns = 1000;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<double>(i) * 1e-4;
    y[i] = std::sin(0.37 * static_cast<double>(i)) * std::exp(-x[i] / 100.0);
  }
  y[1'234'567] = 5.0;  // a single-sample spike must survive
  y[777'777] = -5.0;
  const auto idx = minmax_decimate(x, y, columns);
  EXPECT_LE(idx.size(), 4 * columns + 4);
  EXPECT_GE(idx.size(), 2 * columns);
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  EXPECT_NE(std::find(idx.begin(), idx.end(), 1'234'567u), idx.end());
  EXPECT_NE(std::find(idx.begin(), idx.end(), 777'777u), idx.end());
  EXPECT_EQ(idx.front(), 0u);
  EXPECT_EQ(idx.back(), n - 1);
  // Per column, the kept samples reach the column's true minimum and maximum.
  const double scale = static_cast<double>(columns) / (x.back() - x.front());
  std::vector<double> true_lo(columns, 1e300), true_hi(columns, -1e300), kept_lo(columns, 1e300),
      kept_hi(columns, -1e300);
  auto col = [&](std::size_t i) {
    return std::min<std::size_t>(columns - 1, static_cast<std::size_t>((x[i] - x[0]) * scale));
  };
  for (std::size_t i = 0; i < n; ++i) {
    true_lo[col(i)] = std::min(true_lo[col(i)], y[i]);
    true_hi[col(i)] = std::max(true_hi[col(i)], y[i]);
  }
  for (std::size_t i : idx) {
    kept_lo[col(i)] = std::min(kept_lo[col(i)], y[i]);
    kept_hi[col(i)] = std::max(kept_hi[col(i)], y[i]);
  }
  for (std::size_t c = 0; c < columns; ++c) {
    EXPECT_EQ(kept_lo[c], true_lo[c]) << c;
    EXPECT_EQ(kept_hi[c], true_hi[c]) << c;
  }
  // Short curves are kept whole.
  const std::vector<double> sx{0, 1, 2}, sy{1, 3, 2};
  EXPECT_EQ(minmax_decimate(sx, sy, 1000).size(), 3u);
}

Identification decay_identification(const TimeRecord& rec) {
  IdentifyOptions o;
  o.keep_curves = true;
  auto id = identify_free_decay(rec, 0, o);
  EXPECT_TRUE(id.has_value()) << (id ? "" : id.error().to_string());
  return id ? *id : Identification{};
}

TEST(Plot, FreeDecayFigureHasEveryPanelAndTheNumbers) {
  DecaySimulation sim;
  sim.natural_frequency_hz = 12.5;
  sim.damping_ratio = 0.02;
  sim.sample_rate_hz = 500;
  sim.samples = 2500;
  sim.noise_std = 0.005;
  sim.offset = 0.1;
  sim.pretrigger_samples = 100;
  const TimeRecord rec = simulate_free_decay(sim);
  Identification id = decay_identification(rec);
  id.source = "sim<&>decay.csv";  // must be escaped
  PlotExtras ex;
  ex.record_time_s = rec.time_s;
  ex.record_values = rec.channels[0].values;
  const std::string svg = plot_svg(id, ex);
  const XmlDocument doc = parse_xml(svg);
  ASSERT_TRUE(doc.ok) << doc.error;
  ASSERT_FALSE(doc.elements.empty());
  EXPECT_EQ(doc.elements[0].name, "svg");
  EXPECT_EQ(doc.elements[0].attributes.at("xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_EQ(doc.count("title"), 1u);
  EXPECT_TRUE(has(doc.all_text("title"), "sim<&>decay.csv"));
  expect_clean_paths(doc);

  const std::string text = doc.all_text("text");
  for (const char* s :
       {"Record and analysed window", "Analysed window: data, fitted response and envelope",
        "Residual", "ln(peak) against cycle", "Damping ratio against amplitude", "time [s]",
        "cycle k", "ln(peak height)", "damping ratio \u03b6", "envelope", "analysed window",
        "fit (time_fit)", "per amplitude class", "residual rms", "half-cycle peaks"}) {
    EXPECT_TRUE(has(text, s)) << s;
  }
  // f_n and zeta with their standard errors, as identified.
  const Estimate& r = id.recommended;
  ASSERT_TRUE(std::isfinite(r.natural_frequency_hz_std));
  const std::string fn =
      "f_n = " + pm_text(r.natural_frequency_hz, r.natural_frequency_hz_std) + " Hz";
  const std::string zeta = "\u03b6 = " + pm_text(r.damping_ratio, r.damping_ratio_std);
  EXPECT_TRUE(has(text, fn)) << fn << "\n" << text.substr(0, 400);
  EXPECT_TRUE(has(text, zeta)) << zeta << "\n" << text.substr(0, 400);
  EXPECT_NEAR(r.natural_frequency_hz, 12.5, 0.01);
  // Panels: 5, each with its clip path; curves drawn as paths.
  EXPECT_EQ(doc.count("clipPath"), 5u);
  EXPECT_GE(doc.count("path"), 10u);
  std::size_t legends = 0;
  for (const auto& e : doc.elements)
    if (e.name == "g" && e.attributes.count("class") && e.attributes.at("class") == "legend")
      ++legends;
  EXPECT_EQ(legends, 5u);
}

TEST(Plot, LongRecordStaysSmall) {
  // A 2-million-sample window (data and fit) and record: the SVG stays well below a megabyte.
  const std::size_t n = 2'000'000;
  Identification id;
  id.kind = "free_decay";
  id.channel = "accel_g";
  id.recommended.method = "time_fit";
  id.recommended.natural_frequency_hz = 50.0;
  id.recommended.damping_ratio = 0.01;
  id.window_start_s = 0.0;
  id.window_end_s = static_cast<double>(n - 1) * 1e-5;
  PlotExtras ex;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * 1e-5;
    const double v = std::exp(-0.01 * 2 * M_PI * 50 * t) * std::cos(2 * M_PI * 50 * t);
    id.curves.x.push_back(t);
    id.curves.fit.push_back(v);
    id.curves.data.push_back(v + 0.01 * std::sin(1e4 * t));
  }
  ex.record_time_s = id.curves.x;
  ex.record_values = id.curves.data;
  const std::string svg = plot_svg(id, ex);
  EXPECT_LT(svg.size(), 600'000u);
  const XmlDocument doc = parse_xml(svg);
  ASSERT_TRUE(doc.ok) << doc.error;
  expect_clean_paths(doc);
}

TEST(Plot, FrfFigureHasMagnitudePhaseNyquistCoherenceAndTheHalfPowerBand) {
  FrfSimulation sim;
  sim.natural_frequency_hz = 40.0;
  sim.damping_ratio = 0.03;
  sim.min_frequency_hz = 20;
  sim.max_frequency_hz = 60;
  sim.lines = 400;
  sim.gain = {2.0, 0.0};
  sim.noise_std = 0.002;
  sim.coherence = true;
  const FrfRecord frf = simulate_frf(sim);
  IdentifyOptions o;
  o.keep_curves = true;
  auto id = identify_frf(frf, o);
  ASSERT_TRUE(id.has_value()) << id.error().to_string();
  PlotExtras ex;
  ex.frf_frequency_hz = frf.frequency_hz;
  for (const auto& h : frf.response)
    ex.frf_real.push_back(h.real()), ex.frf_imag.push_back(h.imag());
  ex.coherence = frf.coherence;
  const std::string svg = plot_svg(*id, ex);
  const XmlDocument doc = parse_xml(svg);
  ASSERT_TRUE(doc.ok) << doc.error;
  expect_clean_paths(doc);
  const std::string text = doc.all_text("text");
  for (const char* s :
       {"Magnitude |H|", "Phase of H", "Nyquist plot", "Coherence", "frequency [Hz]", "phase [deg]",
        "Re H", "Im H", "coherence \u03b3\u00b2", "half-power band", "peak / \u221a2",
        "f_n = ", "\u03b6 = ", "fit (frf_fit)", "R\u00b2 = "}) {
    EXPECT_TRUE(has(text, s)) << s;
  }
  EXPECT_EQ(doc.count("clipPath"), 4u);
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 40.0, 0.05);
  // The magnitude axis is logarithmic: its tick labels are powers of ten or 1-2-5 steps.
  EXPECT_TRUE(has(text, "10") || has(text, "1")) << text.substr(0, 300);
}

TEST(Plot, MagnitudeOnlyFrfHasNoPhaseOrNyquist) {
  FrfSimulation sim;
  sim.natural_frequency_hz = 10.0;
  sim.damping_ratio = 0.05;
  sim.min_frequency_hz = 5;
  sim.max_frequency_hz = 15;
  sim.noise_std = 0.01;
  FrfRecord frf = simulate_frf(sim);
  for (auto& h : frf.response) h = std::abs(h);
  frf.has_phase = false;
  IdentifyOptions o;
  o.keep_curves = true;
  auto id = identify_frf(frf, o);
  ASSERT_TRUE(id.has_value()) << id.error().to_string();
  const XmlDocument doc = parse_xml(plot_svg(*id));
  ASSERT_TRUE(doc.ok) << doc.error;
  const std::string text = doc.all_text("text");
  EXPECT_TRUE(has(text, "Magnitude |H|"));
  EXPECT_FALSE(has(text, "Phase of H"));
  EXPECT_FALSE(has(text, "Nyquist"));
  EXPECT_EQ(doc.count("clipPath"), 1u);
}

TEST(Plot, WithoutCurvesTheFigureHoldsTheNumbersAndTheEstimatorsSeries) {
  DecaySimulation sim;
  sim.noise_std = 0.01;
  auto id = identify_free_decay(simulate_free_decay(sim), 0);
  ASSERT_TRUE(id.has_value());
  id->warnings.push_back("a <warning> & more");
  const XmlDocument doc = parse_xml(plot_svg(*id));
  ASSERT_TRUE(doc.ok) << doc.error;
  const std::string text = doc.all_text("text");
  EXPECT_TRUE(has(text, "f_n = "));
  EXPECT_TRUE(has(text, "warning: a <warning> & more"));
  EXPECT_FALSE(has(text, "Analysed window"));        // no curves: no time panels
  EXPECT_TRUE(has(text, "ln(peak) against cycle"));  // the log decrement's own series
  Identification bare;
  bare.kind = "frf";
  const XmlDocument empty = parse_xml(plot_svg(bare));
  ASSERT_TRUE(empty.ok) << empty.error;
  EXPECT_TRUE(has(empty.all_text("text"), "no curves to plot"));
}

TEST(Plot, IdPrefixKeepsInlinedFiguresApart) {
  DecaySimulation sim;
  sim.noise_std = 0.01;
  const Identification id = decay_identification(simulate_free_decay(sim));
  PlotOptions a, b;
  a.id_prefix = "first";
  b.id_prefix = "second";
  const XmlDocument da = parse_xml(plot_svg(id, {}, a)), db = parse_xml(plot_svg(id, {}, b));
  ASSERT_TRUE(da.ok && db.ok);
  for (const auto& e : da.elements) {
    if (e.attributes.count("id")) {
      EXPECT_EQ(e.attributes.at("id").rfind("first-", 0), 0u) << e.attributes.at("id");
    }
  }
  for (const auto& e : db.elements) {
    if (e.attributes.count("id")) {
      EXPECT_EQ(e.attributes.at("id").rfind("second-", 0), 0u);
    }
  }
}

}  // namespace
}  // namespace sdofid::test
