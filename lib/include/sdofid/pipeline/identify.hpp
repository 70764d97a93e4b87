#pragma once

#include <complex>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/model/oscillator.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A frequency band [low_hz, high_hz].
struct Band {
  double low_hz = 0.0;
  double high_hz = 0.0;
};

/// A named array of numbers an estimator reports (per-cycle decrements, the
/// zeta-against-amplitude table, ...). All series of one table have equal length.
struct Series {
  std::string name;
  std::vector<double> values;
};

/// One estimator's answer, with its own numbers.
struct Estimate {
  std::string method;  ///< e.g. "time_fit", "log_decrement", "half_power", "frf_fit"
  double natural_frequency_hz = kNaN;
  /// Standard error; NaN when the method gives none, +inf when the record bounds it on one side
  /// only (time_fit without oscillation: see its numbers zeta_95_low / zeta_95_high).
  double natural_frequency_hz_std = kNaN;
  double damping_ratio = kNaN;
  double damping_ratio_std = kNaN;  ///< as natural_frequency_hz_std
  double damped_frequency_hz = kNaN;
  bool valid = true;   ///< false: the estimator ran but its answer is not to be used
  std::string note;    ///< why it is invalid, or a caveat
  std::vector<std::pair<std::string, double>> numbers;  ///< estimator-specific scalars
  std::vector<Series> series;                           ///< estimator-specific arrays
};

/// Quality of the recommended nonlinear fit.
struct FitQuality {
  bool converged = false;
  std::string termination;       ///< the solver's reason for stopping
  int iterations = 0;
  std::size_t residuals = 0;     ///< number of residuals (samples or 2 x lines)
  std::size_t parameters = 0;
  double r_squared = kNaN;       ///< 1 - SS_res / SS_tot
  double nrmse = kNaN;           ///< rms(residual) / rms(data - mean)
  double residual_rms = kNaN;    ///< noise estimate
  double weighted_cost = kNaN;   ///< 1/2 sum (r_j / sigma_j)^2 at the solution (when known)
};

/// Data and fitted curves kept for plots and reports.
struct Curves {
  std::vector<double> x;         ///< time_s or frequency_hz of the analysed window
  std::vector<double> data;      ///< the record (real part for FRFs)
  std::vector<double> data_imag; ///< FRFs: imaginary part (or empty)
  std::vector<double> fit;       ///< the recommended model at x
  std::vector<double> fit_imag;
};

/// How far a result can be trusted (the first rule: no confident wrong number). kSuspect: the
/// numbers are printed, `warnings` say why they may be wrong, and the CLI exits 6.
enum class Status { kOk, kSuspect };

/// Why a result is suspect (Status::kSuspect): each reason is a typed warning, its display text
/// is given at the edges (report, JSON: suspicion_text in sdofid/pipeline/qualify.hpp).
enum class Suspicion {
  kDampingAtBound,       ///< zeta at a bound of its search (about 0, or the box edge)
  kFrequencyAtBound,     ///< f_n at or beyond the edge of the analysed band
  kStdZero,              ///< a standard error is zero
  kStdNotFinite,         ///< a standard error is NaN (no covariance)
  kStdBelowCrlb,         ///< a standard error below the Cramer-Rao bound of the record
  kNotConverged,         ///< the recommended fit did not converge
  kResidualStructure,    ///< the residuals hold structure the model and noise model do not
  kEstimatorsDisagree,   ///< independent estimators disagree beyond their combined errors
  kNonlinear,            ///< a nonlinearity test fired (harmonics, amplitude-dependent f or zeta)
  kNotADecay,            ///< the record is not the free decay the route assumed
  kNoResonanceInBand,    ///< an FRF band without a resolved resonance peak
  kHitsDisagree,         ///< the decays of a multi-hit record disagree (chi^2 test)
  kModelAmbiguous,       ///< FRF shapes fit alike by BIC but their poles differ
  kMissingSamples,       ///< samples were missing: only the longest gap-free part was analysed
  kRecordTooShort,       ///< ambient: fewer correlation times 1 / (zeta w_n) than the estimators need
  kSpectralRdDisagree,   ///< ambient: the spectral and random-decrement estimates disagree
  kChannelsDisagree,     ///< the channels' own poles disagree with one shared pole (chi^2 test)
};

/// What a channel of a record is taken to be.
enum class ChannelRole { kResponse, kForce, kBase };

/// How the energy of a decay is dissipated (THEORY.md section 3 for the viscous case).
enum class DampingModel {
  kViscous,             ///< exponential envelope: zeta is the viscous damping ratio
  kCoulomb,             ///< dry friction: a linear envelope
  kAmplitudeDependent,  ///< f and zeta change with amplitude: see Identification::backbone
};

/// One mode of a record: the four numbers of the JSON contract, plus its size in each channel.
struct ModeEstimate {
  double natural_frequency_hz = kNaN;
  double natural_frequency_hz_std = kNaN;  ///< NaN: none; +inf: unbounded
  double damping_ratio = kNaN;
  double damping_ratio_std = kNaN;
  /// Amplitude (decays) or residue magnitude (FRFs), one per channel of the record, in the
  /// channel's own units.
  std::vector<double> amplitude;
  /// FRFs of a global fit: the complex residue (the gain G of THEORY.md section 4) per channel,
  /// in the channel's own units and sign convention; empty otherwise.
  std::vector<std::complex<double>> residue;
};

/// One channel's own identification in a record of several responses or FRFs.
struct ChannelResult {
  std::string channel;  ///< the column name, or the UFF response node/direction
  ChannelRole role = ChannelRole::kResponse;
  std::string quantity;  ///< the measured quantity, e.g. "acceleration", or empty when unknown
  ModeEstimate estimate;  ///< the channel's own dominant mode
  std::vector<ModeEstimate> modes;  ///< every mode seen in the channel, by frequency
  Status status = Status::kOk;
  /// FRFs: the shape fitted to the channel ("receptance", ...) and where it came from; empty
  /// for time channels.
  std::string model;
  ModelSource model_source = ModelSource::kDefault;
};

/// One decay of a record holding several (hammer hits, plucks).
struct HitResult {
  double start_s = kNaN;
  double end_s = kNaN;
  ModeEstimate estimate;
  Status status = Status::kOk;
};

/// One row of a backbone: frequency and damping against amplitude (nonlinear decays).
struct BackbonePoint {
  double amplitude = kNaN;  ///< in the channel's units
  ModeEstimate estimate;
};

/// One candidate FRF shape's score in the choice by information criterion (THEORY.md section 4
/// shapes; BIC = m ln(2 cost / m) + k ln m over the same m residuals of the same band).
struct ModelScore {
  FrfModel model = FrfModel::kReceptance;
  double bic = kNaN;
};

/// What the tool believed of one column of a time record, and why (issue 21, item 1).
struct ColumnBelief {
  std::string channel;                        ///< the column name
  ChannelRole role = ChannelRole::kResponse;
  std::string quantity;                       ///< "acceleration", ..., or empty when unknown
  std::string basis;                          ///< what said so: "name", "unit", "shape", "default"
};

/// What chose the route (`kind`) of a record.
enum class KindSource {
  kRecord,  ///< the record: its reader, its column names and signals (pipeline/classify)
  kOption,  ///< the `--kind` option (FileOptions::kind)
};

/// Everything identified from one record; the same numbers the CLI prints and writes as JSON.
struct Identification {
  std::string kind;    ///< "free_decay", "frf", "sweep", "impact" or "ambient"
  KindSource kind_source = KindSource::kRecord;  ///< JSON "kind_source": "option" when forced
  std::string source;  ///< file name, when from a file
  std::string channel; ///< the analysed column(s)
  Estimate recommended;          ///< the recommended estimate (a copy of one of `estimates`)
  std::vector<Estimate> estimates;  ///< every estimator that ran, in order
  FitQuality fit;
  double window_start_s = kNaN;  ///< free decay / sweep: the part of the record analysed
  double window_end_s = kNaN;
  std::optional<Band> band;      ///< the frequency band used (given or chosen)
  double sample_rate_hz = kNaN;
  std::size_t samples = 0;       ///< samples (or FRF lines) in the record
  std::size_t samples_used = 0;  ///< samples (or lines) in the analysed window
  std::string model;             ///< FRF shape fitted ("receptance", ...), empty for decays
  ModelSource model_source = ModelSource::kDefault;  ///< where `model` came from
  std::string model_evidence;    ///< kNames / kHeader: what states it ("unit '(m/s^2)/N'")
  /// kCriterion: every candidate shape's score, best (the chosen one) first, the runner-up next.
  std::vector<ModelScore> model_scores;
  std::optional<double> mass_kg;
  std::optional<PhysicalParameters> physical;  ///< with a known mass (THEORY.md section 1)
  Status status = Status::kOk;  ///< kSuspect exactly when `suspicions` is not empty
  std::vector<Suspicion> suspicions;     ///< why the result is suspect, each reason once
  std::vector<ModeEstimate> modes;       ///< every mode, sorted by frequency (one at least)
  std::vector<ChannelResult> channels;   ///< several responses or FRFs: each channel's own
  std::vector<HitResult> hits;           ///< several decays: each one's own
  DampingModel damping_model = DampingModel::kViscous;
  std::vector<BackbonePoint> backbone;   ///< amplitude-dependent decays
  std::vector<ColumnBelief> columns;     ///< time records: each column's believed role
  std::vector<std::string> warnings;
  Curves curves;
  std::string report;            ///< a short human-readable summary
};

/// Options shared by every identification. Defaults suit a typical lab record.
struct IdentifyOptions {
  /// Restrict the analysis to one mode: band-pass (decays) or line range (FRFs).
  std::optional<Band> band;
  /// Known mass: then k and c are reported too.
  std::optional<double> mass_kg;
  /// FRF shape for FRF tables and sweeps (THEORY.md section 4). Unset: an FRF's shape is the
  /// one its file states (FrfRecord::stated_model), else the candidate shape of least BIC
  /// (identify_frf); a sweep's is receptance. Set: used as given (a warning when the file states
  /// another shape).
  std::optional<FrfModel> model;
  /// Free decays: model a linear drift besides the offset (auto when unset).
  std::optional<bool> remove_drift;
  /// Iteration limit of every nonlinear fit.
  int max_iterations = 100;
  /// Keep Curves in the result (for plots).
  bool keep_curves = false;
  /// Time records: analyse only [first, second] s of the record (`--window START:END`).
  std::optional<std::pair<double, double>> window_s;
  /// Records with several decays (hits): identify only the 1-based hit N (`--hit N`);
  /// unset: every hit, pooled (identify_decay_record, sdofid/pipeline/hits.hpp).
  std::optional<std::size_t> hit;
};

/// Free decay of `record.channels[channel]` (THEORY.md sections 2-3). Without oscillation the
/// time_fit estimate also carries the 95 % profile-likelihood interval of zeta (numbers
/// zeta_95_low, zeta_95_high: the zeta whose best f_n raises the RSS by at most 3.84 sigma^2) and
/// the slow decay rate decay_rate_per_s = w_n (zeta - sqrt(zeta^2 - 1)), or zeta w_n below
/// zeta = 1; its std is widened to cover a far wider interval, and infinite for an open one or
/// when the slow exponential falls by less than 10 % over the window (it is then the offset's).
[[nodiscard]] Expected<Identification> identify_free_decay(const TimeRecord& record,
                                                           std::size_t channel,
                                                           const IdentifyOptions& options = {});

/// FRF table (THEORY.md sections 4-5). The shape: options.model when set (model_source
/// kOption; a warning when frf.stated_model is another shape); else frf.stated_model (kNames or
/// kHeader, model_evidence says what states it); else each of receptance, mobility, accelerance
/// and transmissibility is fitted and the one of least BIC on the same band's residuals is
/// kept, receptance when none is 2 or more below it (weak evidence, Kass and Raftery 1995); the
/// first candidate's refusals decide whether there is a resonance (kCriterion; model_scores
/// lists every candidate, the kept one first). When the kept shape and the runner-up are within
/// 2 in BIC and their poles differ by more than 3 combined std, the result is kSuspect.
///
/// Without options.band the band is the dominant peak of |H|
/// +- 4 half-power bandwidths (at least +- 15 lines); where that band is refused, or the fitted
/// f_n lies outside it, it is chosen around the peak of |H|'s 5-line average, then (up to 2048
/// lines) it is the whole table, with a warning.
///
/// Refused (kNotIdentifiable) as "no resonance" when the fit explains the band's variation about
/// its mean no better than F = 20 allows, or when the fit is unresolved (half-power band under
/// one line) and its highest line rises less than sqrt(2 ln(lines / 0.01)) noise std above the
/// median |H|: what the largest of that many noise lines exceeds once in 100.
[[nodiscard]] Expected<Identification> identify_frf(const FrfRecord& frf,
                                                    const IdentifyOptions& options = {});

/// Swept-sine input/output record. frequency_domain: estimate the FRF (H1/H2) and fit it;
/// otherwise fit the oscillator driven by the measured input in the time domain.
[[nodiscard]] Expected<Identification> identify_sweep(const TimeRecord& record, std::size_t input,
                                                      std::size_t output, bool frequency_domain,
                                                      const IdentifyOptions& options = {});

}  // namespace sdofid

namespace sdofid {

/// The routes a record can take (`--kind`): what the record is taken to be.
enum class Route { kFreeDecay, kFrf, kSweep, kImpact, kAmbient };

/// The route's name as `--kind` and the JSON's `kind` spell it ("free_decay", "frf", "sweep",
/// "impact", "ambient").
[[nodiscard]] const char* route_name(Route route) noexcept;

/// The route of a `--kind` name, or nullopt for an unknown one.
[[nodiscard]] std::optional<Route> parse_route(std::string_view name) noexcept;

/// What to read from a file and how to identify it (the options of `sdof-id FILE`).
struct FileOptions {
  /// Force the route (`--kind`); unset: chosen from the record (time records that are
  /// stationary by classify_stationarity, with no force channel, are ambient).
  std::optional<Route> kind;
  std::string column;      ///< response column (name or 1-based index); decay or FRF column
  std::string input;       ///< sweep input column (default: the first after time)
  std::string output;      ///< sweep output column (default: the next one)
  std::optional<double> sample_rate_hz;  ///< for time records without a time column
  bool frf = false;        ///< identify in the frequency domain (FRF tables, sweeps -> FRF)
  std::optional<std::size_t> block;      ///< UFF: 1-based dataset-58 block
  /// MATLAB MAT-files: the variable (or struct, or struct.field) to read (`--variable`; see
  /// MatOptions::variable); empty: chosen by name and shape.
  std::string variable;
  IdentifyOptions identify;
};

/// Reads a record (CSV time record, CSV FRF table, or UFF dataset 58) and identifies it:
/// - UFF (by extension .uff/.unv or content): the chosen block, an FRF or a time response;
/// - an FRF table (first column a frequency): identify_frf;
/// - a time record: with `column` given, or a single channel, a free decay; with two channels
///   (or input/output given), a sweep (FRF route with `frf`, otherwise the time-domain fit);
///   with more channels and nothing chosen, an error listing the columns.
[[nodiscard]] Expected<Identification> identify_file(const std::filesystem::path& path,
                                                     const FileOptions& options);

}  // namespace sdofid
