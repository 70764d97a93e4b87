/* sdofid.h: the C API of libsdofid (identification of single-degree-of-freedom oscillators).
 *
 * Plain C (C89 types plus <stddef.h>/<stdint.h>), for C programs and foreign-function
 * interfaces: LabVIEW's Call Library Function node, MATLAB loadlibrary, Python ctypes.
 *
 * - Every function returns SDOFID_OK (0) or an error code; the codes are the exit codes of the
 *   sdof-id command line. No exception crosses this interface, nothing aborts on bad data.
 * - The caller owns all storage: inputs are arrays of doubles, results are written into a
 *   caller's sdofid_result (a struct of doubles only). Nothing is allocated for the caller
 *   to free.
 * - After each identification, sdofid_last_error() and sdofid_last_json() give the message
 *   and the JSON object (the output of `sdof-id --json`: every estimate, warnings, ...) of the
 *   last call made ON THE SAME THREAD (thread-local). In LabVIEW, configure the nodes to run
 *   in the same thread (e.g. "Run in UI thread"), or use the sdofid_copy_* functions right
 *   after the call in the same node chain.
 * - Thread-safe: independent calls may run concurrently on different threads.
 */
#ifndef SDOFID_H
#define SDOFID_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#if defined(SDOFID_BUILDING)
#define SDOFID_C_API __declspec(dllexport)
#else
#define SDOFID_C_API __declspec(dllimport)
#endif
#else
#define SDOFID_C_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Layout version of sdofid_options and sdofid_result; compare with sdofid_abi_version(). */
#define SDOFID_ABI_VERSION 3 /* 2: sdofid_result.status; 3: the standard errors of k and c */

/* Return codes (the sdof-id exit codes). */
#define SDOFID_OK 0
#define SDOFID_ERROR_INTERNAL 1         /* an unexpected failure (please report it) */
#define SDOFID_ERROR_INVALID_ARGUMENT 2 /* an argument or option is out of range (CLI: usage) */
#define SDOFID_ERROR_IO 3               /* the file cannot be read */
#define SDOFID_ERROR_MALFORMED_INPUT 4  /* the data are not a valid record */
#define SDOFID_ERROR_NOT_IDENTIFIABLE 5 /* valid record, no identifiable oscillator in it */
/* Identified, but suspect: the result IS filled in, sdofid_result.status is
 * SDOFID_STATUS_SUSPECT and the JSON's "warnings" / "suspect_reasons" say why. */
#define SDOFID_SUSPECT 6

/* sdofid_result.status */
#define SDOFID_STATUS_OK 0
#define SDOFID_STATUS_SUSPECT 1

/* FRF shapes (sdofid_options.model), THEORY.md section 4. SDOFID_MODEL_AUTO: the shape the
 * record states (FRF files: column names and units, the UFF58 header), else the one of least
 * BIC (the JSON's "model", "model_source" and "model_scores" say which and why); sweeps:
 * receptance. 0 (a zero-initialised struct) is receptance, used as given. */
#define SDOFID_MODEL_AUTO (-1)
#define SDOFID_MODEL_RECEPTANCE 0
#define SDOFID_MODEL_MOBILITY 1
#define SDOFID_MODEL_ACCELERANCE 2
#define SDOFID_MODEL_BASE_RELATIVE 3
#define SDOFID_MODEL_TRANSMISSIBILITY 4
#define SDOFID_MODEL_ECCENTRIC_MASS 5
#define SDOFID_MODEL_TRANSMITTED_FORCE 6
#define SDOFID_MODEL_SEISMOMETER 7
#define SDOFID_MODEL_ACCELEROMETER 8

/* Record kinds (sdofid_result.kind). */
#define SDOFID_KIND_FREE_DECAY 1
#define SDOFID_KIND_FRF 2
#define SDOFID_KIND_SWEEP 3
#define SDOFID_KIND_IMPACT 4 /* a hammer test: force pulse and response(s) */

/* Estimators (sdofid_result.method); 0 = another one (its name is in the JSON "method"). */
#define SDOFID_METHOD_OTHER 0
#define SDOFID_METHOD_TIME_FIT 1
#define SDOFID_METHOD_LOG_DECREMENT 2
#define SDOFID_METHOD_LOG_DECREMENT_REGRESSION 3
#define SDOFID_METHOD_SPECTRUM_PEAK 4
#define SDOFID_METHOD_FRF_FIT 5
#define SDOFID_METHOD_HALF_POWER 6
#define SDOFID_METHOD_HALF_POWER_EXACT 7
#define SDOFID_METHOD_PEAK_PICK 8
#define SDOFID_METHOD_SWEEP_TIME_FIT 9

/* Options. A zero-initialised struct ({0}) means the defaults; a NULL pointer too. */
typedef struct sdofid_options {
  double band_low_hz; /* analyse only [band_low_hz, band_high_hz] (one mode); both 0: no band */
  double band_high_hz;
  double mass_kg;           /* > 0: known mass, then k and c are reported too; 0: unknown */
  double sample_rate_hz;    /* sdofid_identify_file: for records without a time column; 0: none */
  int32_t model;            /* SDOFID_MODEL_*: FRF shape of FRF tables and sweeps */
  int32_t drift;            /* free decays: 0 auto, 1 model a linear drift, -1 an offset only */
  int32_t max_iterations;   /* iteration limit of the nonlinear fits; 0: 100 */
  int32_t frequency_domain; /* sweeps: 1 estimate the FRF and fit it (sdof-id --frf); 0 time fit */
  int32_t uff_block;        /* sdofid_identify_file, UFF: 1-based dataset-58 block; 0: the only */
  int32_t reserved;         /* set to 0 */
} sdofid_options;

/* The result: the recommended estimate and the quality of its fit, all doubles (a LabVIEW
 * cluster of 25 DBL). On an error every number is NaN and the counts are 0. */
typedef struct sdofid_result {
  double natural_frequency_hz;     /* f_n */
  double natural_frequency_hz_std; /* its standard error (NaN when the method gives none) */
  double damping_ratio;            /* zeta */
  double damping_ratio_std;
  double damped_frequency_hz; /* f_d = f_n sqrt(1 - zeta^2) */
  double converged;           /* 1: the recommended fit converged; 0: not (still a result) */
  double valid;               /* 1: the recommended estimate is usable; 0: see the warnings */
  double r_squared;           /* 1 - SS_res / SS_tot of the fit */
  double nrmse;               /* rms(residual) / rms(data - mean) */
  double residual_rms;        /* noise estimate */
  double iterations;
  double window_start_s; /* free decay / sweep: the analysed part of the record */
  double window_end_s;
  double band_low_hz; /* the band used (given or chosen); NaN when none */
  double band_high_hz;
  double sample_rate_hz;
  double samples;           /* samples (or FRF lines) in the record */
  double samples_used;      /* in the analysed window */
  double stiffness_n_per_m; /* with a known mass; otherwise NaN */
  double damping_n_s_per_m;
  double critical_damping_n_s_per_m;
  double kind;      /* SDOFID_KIND_* */
  double method;    /* SDOFID_METHOD_* of the recommended estimate */
  double estimates; /* number of estimators that ran (each one is in the JSON) */
  double warnings;  /* number of warnings (their text is in the JSON) */
  double status;    /* SDOFID_STATUS_OK or SDOFID_STATUS_SUSPECT (then the call returns 6) */
  double stiffness_n_per_m_std; /* standard errors of k and c (delta method from those of f_n */
  double damping_n_s_per_m_std; /* and zeta); NaN without a mass or a standard error */
} sdofid_result;

/* The library version ("0.1.0") and SDOFID_ABI_VERSION of the library loaded. */
SDOFID_C_API const char* sdofid_version(void);
SDOFID_C_API int sdofid_abi_version(void);

/* Fills *opts with the defaults (the same as a zero-initialised struct, max_iterations 100). */
SDOFID_C_API void sdofid_default_options(sdofid_options* opts);

/* Free decay of n samples taken at sample_rate_hz (t_k = k / fs), THEORY.md sections 2-3. */
SDOFID_C_API int sdofid_identify_decay(const double* samples, size_t n, double sample_rate_hz,
                                       const sdofid_options* opts, sdofid_result* out);

/* Free decay with time stamps in seconds (strictly increasing, uniform within 0.25 samples). */
SDOFID_C_API int sdofid_identify_decay_with_time(const double* time_s, const double* samples,
                                                 size_t n, const sdofid_options* opts,
                                                 sdofid_result* out);

/* FRF table of n lines, THEORY.md sections 4-5: frequency in Hz, real and imaginary parts;
 * imag NULL: `real` holds the magnitude |H| (no phase); coherence NULL: none. */
SDOFID_C_API int sdofid_identify_frf(const double* frequency_hz, const double* real,
                                     const double* imag, const double* coherence, size_t n,
                                     const sdofid_options* opts, sdofid_result* out);

/* Swept-sine input/output record of n samples at sample_rate_hz (THEORY.md section 6);
 * opts->frequency_domain chooses the FRF route. */
SDOFID_C_API int sdofid_identify_sweep(const double* input, const double* output, size_t n,
                                       double sample_rate_hz, const sdofid_options* opts,
                                       sdofid_result* out);

/* The same with time stamps in seconds. */
SDOFID_C_API int sdofid_identify_sweep_with_time(const double* time_s, const double* input,
                                                 const double* output, size_t n,
                                                 const sdofid_options* opts, sdofid_result* out);

/* A record file (CSV time record, CSV FRF table, UFF dataset 58), as `sdof-id FILE`:
 * column: the response column (name or 1-based index), input/output: sweep columns;
 * NULL or "" for each: chosen as the command line does. */
SDOFID_C_API int sdofid_identify_file(const char* path, const char* column, const char* input,
                                      const char* output, const sdofid_options* opts,
                                      sdofid_result* out);

/* Of the last identification on this thread: the error message ("" after success;
 * "file:line:column: message" where they apply) and the JSON object (`sdof-id --json`:
 * the identification, or {"error": ..., "exit_code": ...}). Valid until the next sdofid_*
 * identification on this thread; never NULL. */
SDOFID_C_API const char* sdofid_last_error(void);
SDOFID_C_API const char* sdofid_last_json(void);

/* The same into a caller's buffer of `size` bytes (always NUL-terminated when size > 0,
 * truncated if needed). Returns the full length (excluding the NUL), as snprintf does. */
SDOFID_C_API size_t sdofid_copy_last_error(char* buffer, size_t size);
SDOFID_C_API size_t sdofid_copy_last_json(char* buffer, size_t size);

/* The name of an SDOFID_METHOD_* code ("time_fit", ...), "other" for 0 or an unknown code. */
SDOFID_C_API const char* sdofid_method_name(int method);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SDOFID_H */
