#include "fuzz/invariants.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sdofid/pipeline/qualify.hpp"

namespace sdofid::fuzz {
namespace {

void abort_on_violation(const std::string& what) {
  std::fprintf(stderr, "\n==sdofid-fuzz== INVARIANT VIOLATED: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

ViolationHandler g_handler = &abort_on_violation;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A standard error: NaN (none), +inf (unbounded) or finite and >= 0.
bool is_std(double s) { return std::isnan(s) || s >= 0.0; }

// The time-record bound of (N - 1) / (t_last - t_0) against the stored sample rate: the two
// are computed from the same numbers, so they agree to rounding (a few ulps; 1e-9 relative).
constexpr double kRateTolerance = 1e-9;

// R^2 = 1 - SS_res / SS_tot cannot exceed 1; the tolerance is rounding in the two sums.
constexpr double kRSquaredTolerance = 1e-9;

void check_estimate(const Estimate& e, const std::string& where) {
  require(is_std(e.natural_frequency_hz_std) && is_std(e.damping_ratio_std),
          where + ": a negative standard error");
  if (!e.valid) return;
  // A valid estimate may leave out what its method does not give (a spectral peak: no zeta;
  // NaN, written as null); what it gives is finite, and f_n > 0.
  require(std::isnan(e.natural_frequency_hz) ||
              (std::isfinite(e.natural_frequency_hz) && e.natural_frequency_hz > 0.0),
          where + ": valid, but f_n = " + num(e.natural_frequency_hz));
  require(!std::isinf(e.damping_ratio), where + ": valid, but zeta = " + num(e.damping_ratio));
}

void check_mode(const ModeEstimate& m, const std::string& where) {
  require(std::isnan(m.natural_frequency_hz) || m.natural_frequency_hz > 0.0,
          where + ": f_n = " + num(m.natural_frequency_hz));
  require(!std::isinf(m.natural_frequency_hz) && !std::isinf(m.damping_ratio),
          where + ": an infinite f_n or zeta");
  require(is_std(m.natural_frequency_hz_std) && is_std(m.damping_ratio_std),
          where + ": a negative standard error");
  for (double a : m.amplitude) require(!std::isinf(a), where + ": an infinite amplitude");
}

void check_fit_quality(const FitQuality& q) {
  require(std::isnan(q.r_squared) || q.r_squared <= 1.0 + kRSquaredTolerance,
          "R^2 = " + num(q.r_squared) + " > 1");
  require(std::isnan(q.nrmse) || q.nrmse >= 0.0, "NRMSE = " + num(q.nrmse));
  require(std::isnan(q.residual_rms) || q.residual_rms >= 0.0,
          "residual rms = " + num(q.residual_rms));
}

}  // namespace

void set_violation_handler(ViolationHandler handler) {
  g_handler = handler ? handler : &abort_on_violation;
}

void require(bool ok, const std::string& what) {
  if (!ok) g_handler(what);
}

void check_table(const Table& t) {
  require(t.names.size() == t.columns.size(), "table: names and columns differ in number");
  const std::size_t rows = t.rows();
  std::size_t gaps = 0;  // NaN cells: the gaps the table counts (csv.hpp); never an infinity
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    require(t.columns[c].size() == rows, "table: column " + std::to_string(c + 1) +
                                             " has " + std::to_string(t.columns[c].size()) +
                                             " cells, column 1 " + std::to_string(rows));
    for (double v : t.columns[c]) {
      gaps += std::isnan(v) ? 1 : 0;
      if (std::isinf(v)) {
        require(false, "table: an infinite cell in column " + std::to_string(c + 1));
        break;
      }
    }
  }
  require(gaps == t.gap_cells, "table: " + std::to_string(gaps) + " NaN cells, gap_cells " +
                                   std::to_string(t.gap_cells));
  require((t.gap_cells == 0) == (t.first_gap_line == 0), "table: first_gap_line and gap_cells");
  require(t.delimiter == ',' || t.delimiter == ';' || t.delimiter == '\t' || t.delimiter == ' ',
          "table: delimiter " + std::to_string(static_cast<int>(t.delimiter)));
  require(!(t.decimal_comma && t.delimiter == ','), "table: decimal comma with ','");
  for (std::size_t r = 1; r < rows; ++r) {
    if (!(t.line_of_row(r) > t.line_of_row(r - 1))) {
      require(false, "table: the line of row " + std::to_string(r) + " does not increase");
      break;
    }
  }
}

void check_time_record(const TimeRecord& rec) {
  const std::size_t n = rec.size();
  require(n >= 2, "time record: fewer than two samples");
  if (n < 2) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(rec.time_s[i]) || (i > 0 && !(rec.time_s[i] > rec.time_s[i - 1]))) {
      require(false, "time record: time not finite and strictly increasing at sample " +
                         std::to_string(i) + " (" + num(rec.time_s[i]) + ")");
      return;
    }
  }
  const double fs = rec.sample_rate_hz;
  require(std::isfinite(fs) && fs > 0.0, "time record: sample rate " + num(fs));
  const double span = rec.time_s.back() - rec.time_s.front();
  const double expected = static_cast<double>(n - 1) / span;
  require(std::isfinite(expected), "time record: (N - 1) / (t_last - t_0) = " + num(expected));
  require(std::abs(fs - expected) <= kRateTolerance * expected,
          "time record: sample rate " + num(fs) + " is not (N - 1) / (t_last - t_0) = " +
              num(expected));
  require(std::isfinite(rec.max_time_jitter) && rec.max_time_jitter >= 0.0,
          "time record: jitter " + num(rec.max_time_jitter));
  require(!rec.channels.empty(), "time record: no channel");
  for (const Channel& c : rec.channels) {
    require(c.values.size() == n, "time record: channel '" + c.name + "' has " +
                                      std::to_string(c.values.size()) + " samples for " +
                                      std::to_string(n) + " time stamps");
    for (double v : c.values) {  // NaN marks a gap (record.hpp), repaired by bridge_gaps
      if (std::isinf(v)) {
        require(false, "time record: an infinite sample in '" + c.name + "'");
        break;
      }
    }
  }
}

void check_frf_record(const FrfRecord& rec) {
  const std::size_t n = rec.size();
  require(n >= 1, "FRF: no line");
  require(rec.response.size() == n, "FRF: responses and frequencies differ in number");
  require(rec.coherence.empty() || rec.coherence.size() == n, "FRF: coherence length");
  for (std::size_t i = 0; i < n; ++i) {
    const double f = rec.frequency_hz[i];
    if (!std::isfinite(f) || f < 0.0 || (i > 0 && !(f > rec.frequency_hz[i - 1]))) {
      require(false, "FRF: frequency not finite, >= 0 and increasing at line " +
                         std::to_string(i) + " (" + num(f) + ")");
      return;
    }
  }
  for (std::size_t i = 0; i < rec.response.size(); ++i) {
    const auto h = rec.response[i];
    if (!std::isfinite(h.real()) || !std::isfinite(h.imag()) ||
        (!rec.has_phase && h.imag() != 0.0)) {
      require(false, "FRF: response at line " + std::to_string(i) + " not finite (or has an "
                     "imaginary part without phase)");
      return;
    }
  }
  for (double c : rec.coherence) {
    if (!(c >= 0.0 && c <= 1.0)) {
      require(false, "FRF: coherence " + num(c) + " outside [0, 1]");
      return;
    }
  }
}

void check_uff_function(const UffFunction& f) {
  const std::string where = "UFF block " + std::to_string(f.index);
  require(f.index >= 1 && f.line >= 1, where + ": index or line not 1-based");
  const int t = f.ordinate_data_type;
  require(t == 2 || t == 4 || t == 5 || t == 6, where + ": ordinate type " + std::to_string(t));
  require(!f.values.empty(), where + ": no points");
  require(f.even_spacing ? f.abscissa_values.empty()
                         : f.abscissa_values.size() == f.values.size(),
          where + ": abscissa values do not match the points");
  if (!f.is_complex()) {
    for (const auto& v : f.values) {
      if (v.imag() != 0.0) {
        require(false, where + ": an imaginary part in a real ordinate type");
        break;
      }
    }
  }
}

namespace {

// The per-mode parts of a result: modes (the FRF and sweep routes list none yet), channels,
// hits, backbone rows.
void check_result_modes(const Identification& id) {
  for (std::size_t i = 0; i < id.modes.size(); ++i) {
    check_mode(id.modes[i], "mode " + std::to_string(i + 1));
  }
  for (const ChannelResult& c : id.channels) check_mode(c.estimate, "channel " + c.channel);
  for (std::size_t i = 0; i < id.hits.size(); ++i) {
    const HitResult& h = id.hits[i];
    const std::string where = "hit " + std::to_string(i + 1);
    check_mode(h.estimate, where);
    require(!(h.start_s > h.end_s), where + ": the decay ends before it starts");
  }
  for (const BackbonePoint& b : id.backbone) {
    require(!std::isinf(b.amplitude), "backbone: an infinite amplitude");
    check_mode(b.estimate, "backbone row");
  }
}

}  // namespace

void check_identification(const Identification& id) {
  require(id.kind == "free_decay" || id.kind == "frf" || id.kind == "sweep" ||
              id.kind == "impact" || id.kind == "ambient",
          "identification: kind '" + id.kind + "'");
  const Estimate& r = id.recommended;
  require(std::isfinite(r.natural_frequency_hz) && r.natural_frequency_hz > 0.0,
          "identification: recommended f_n = " + num(r.natural_frequency_hz));
  require(std::isfinite(r.damping_ratio),
          "identification: recommended zeta = " + num(r.damping_ratio));
  check_estimate(r, "recommended " + r.method);
  const bool explained = !r.note.empty() || !id.warnings.empty();
  require(explained || (std::isfinite(r.natural_frequency_hz_std) &&
                        std::isfinite(r.damping_ratio_std)),
          "identification: a non-finite standard error of the recommended estimate, no note "
          "and no warning");
  for (const Estimate& e : id.estimates) check_estimate(e, "estimate " + e.method);
  check_fit_quality(id.fit);
  // A suspect result says why through its typed reasons (their text: suspicion_text, at the
  // edges), with or without a warning of the route.
  for (const Suspicion q : id.suspicions)
    require(!suspicion_text(q).empty(), "identification: a suspicion without its text");
  require((id.status == Status::kSuspect) == !id.suspicions.empty(),
          "identification: the status and its reasons (suspicions) disagree");
  require(id.samples_used <= id.samples, "identification: more samples used than the record has");
  if (id.kind != "frf") {
    require(std::isfinite(id.sample_rate_hz) && id.sample_rate_hz > 0.0,
            "identification: sample rate " + num(id.sample_rate_hz));
    require(!(id.window_start_s > id.window_end_s), "identification: the window is reversed");
  }
  check_result_modes(id);
  if (id.band) {
    require(std::isfinite(id.band->low_hz) && std::isfinite(id.band->high_hz) &&
                id.band->low_hz >= 0.0 && id.band->high_hz > id.band->low_hz,
            "identification: band [" + num(id.band->low_hz) + ", " + num(id.band->high_hz) + "]");
  }
}

}  // namespace sdofid::fuzz
