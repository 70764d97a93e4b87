// The compiled part of the Python package `sdofid` (pybind11): the extension `sdofid._sdofid`.
// numpy arrays in, an Identification object out; a library error is raised as the exception
// sdofid._errors.library_error builds (a subclass of sdofid.Error and of FileNotFoundError,
// PermissionError, ValueError, ... as fits), carrying the library's message and error kind. The
// GIL is released while the library works, so identifications on several Python threads run
// concurrently. The typed, documented public functions are the Python wrappers in
// python/sdofid/_api.py; this module's functions are private (`sdofid._sdofid`).
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <complex>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "sdofid/pipeline/api.hpp"
#include "sdofid/pipeline/batch.hpp"
#include "sdofid/core/error.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/model/oscillator.hpp"
#include "sdofid/output/report.hpp"
#include "sdofid/sdofid.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace {

using RealArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using ComplexArray = py::array_t<std::complex<double>, py::array::c_style | py::array::forcecast>;

const char* code_name(sdofid::ErrorCode c) {
  switch (c) {
    case sdofid::ErrorCode::kInvalidArgument:
      return "invalid_argument";
    case sdofid::ErrorCode::kIo:
      return "io";
    case sdofid::ErrorCode::kMalformedInput:
      return "malformed_input";
    case sdofid::ErrorCode::kNotIdentifiable:
      return "not_identifiable";
    case sdofid::ErrorCode::kInternal:
      break;
  }
  return "internal";
}

// Raises the exception sdofid._errors.library_error(kind, exit_code, message, file, line,
// column, text) returns: the Python classes (and the choice of FileNotFoundError,
// PermissionError, ... for an unreadable file) live in Python.
[[noreturn]] void raise(const sdofid::Error& e) {
  py::object build = py::module_::import("sdofid._errors").attr("library_error");
  py::object exc = build(code_name(e.code), static_cast<int>(sdofid::exit_code_for(e.code)),
                         e.message, e.file, e.line, e.column, e.to_string());
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(exc.ptr())), exc.ptr());
  throw py::error_already_set();
}

sdofid::Identification unwrap(sdofid::Expected<sdofid::Identification> id) {
  if (!id) raise(id.error());
  return std::move(*id);
}

// Runs the library without the GIL, then raises (with the GIL) on an error.
template <class F>
sdofid::Identification run(F&& f) {
  sdofid::Expected<sdofid::Identification> id = [&] {
    py::gil_scoped_release release;
    return f();
  }();
  return unwrap(std::move(id));
}

std::span<const double> span_of(const RealArray& a, const char* name) {
  if (a.ndim() != 1) throw py::value_error(std::string(name) + " must be a 1-D array");
  return {a.data(), static_cast<std::size_t>(a.size())};
}

std::optional<RealArray> optional_array(const py::object& o) {
  if (o.is_none()) return std::nullopt;
  return RealArray::ensure(o);
}

RealArray real_array(const py::object& o, const char* name) {
  auto a = RealArray::ensure(o);
  if (!a) throw py::type_error(std::string(name) + " must be an array of numbers");
  return a;
}

// The keyword options shared by every function.
using OptionalBand = std::optional<std::pair<double, double>>;

sdofid::IdentifyOptions identify_options(const OptionalBand& band, std::optional<double> mass_kg,
                                         const std::optional<std::string>& model, std::optional<bool> remove_drift,
                                         int max_iterations, bool keep_curves) {
  sdofid::IdentifyOptions o;
  if (band) o.band = sdofid::Band{band->first, band->second};
  o.mass_kg = mass_kg;
  if (model) {  // None: the shape the file states, else the one of least BIC
    const auto m = sdofid::parse_frf_model(*model);
    if (!m) {
      throw py::value_error("unknown model '" + *model +
                            "' (receptance, mobility, accelerance, base-relative, "
                            "transmissibility, eccentric-mass, transmitted-force, seismometer, "
                            "accelerometer)");
    }
    o.model = *m;
  }
  o.remove_drift = remove_drift;
  if (max_iterations < 1) throw py::value_error("max_iterations must be >= 1");
  o.max_iterations = max_iterations;
  o.keep_curves = keep_curves;
  return o;
}

py::array_t<double> numpy_of(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::object tuple_or_none(const std::optional<sdofid::Band>& b) {
  if (!b) return py::none();
  return py::make_tuple(b->low_hz, b->high_hz);
}

// Shared keyword arguments, in order.
#define SDOFID_COMMON_ARGS                                                                        \
  py::arg("band") = py::none(), py::arg("mass_kg") = py::none(), py::arg("model") = py::none(), \
  py::arg("remove_drift") = py::none(), py::arg("max_iterations") = 100,                          \
  py::arg("keep_curves") = false

sdofid::Identification identify_decay(const py::object& samples, std::optional<double> fs,
                                      const py::object& time_s, const std::string& name,
                                      const std::string& source, const OptionalBand& band,
                                      std::optional<double> mass_kg, const std::optional<std::string>& model,
                                      std::optional<bool> remove_drift, int max_iterations,
                                      bool keep_curves) {
  sdofid::DecayDataOptions o;
  o.identify = identify_options(band, mass_kg, model, remove_drift, max_iterations, keep_curves);
  o.name = name;
  o.source = source;
  const RealArray x = real_array(samples, "samples");
  const auto xs = span_of(x, "samples");
  if (fs.has_value() == !time_s.is_none()) {
    throw py::value_error("give exactly one of sample_rate_hz and time_s");
  }
  if (fs) {
    return run([&] { return sdofid::identify_decay_data(xs, *fs, o); });
  }
  const RealArray t = real_array(time_s, "time_s");
  const auto ts = span_of(t, "time_s");
  return run([&] { return sdofid::identify_decay_data(ts, xs, o); });
}

sdofid::Identification identify_frf(const py::object& frequency_hz, const py::object& response,
                                    const py::object& coherence, bool magnitude_only,
                                    const std::string& name, const std::string& source,
                                    const OptionalBand& band, std::optional<double> mass_kg,
                                    const std::optional<std::string>& model, std::optional<bool> remove_drift,
                                    int max_iterations, bool keep_curves) {
  sdofid::FrfDataOptions o;
  o.identify = identify_options(band, mass_kg, model, remove_drift, max_iterations, keep_curves);
  o.name = name;
  o.source = source;
  const RealArray f = real_array(frequency_hz, "frequency_hz");
  const auto fs = span_of(f, "frequency_hz");
  const auto coh = optional_array(coherence);
  const std::span<const double> cs = coh ? span_of(*coh, "coherence") : std::span<const double>{};
  const py::array h = py::array::ensure(response);
  if (!h) throw py::type_error("response must be an array");
  if (magnitude_only) {
    const RealArray m = real_array(response, "response");
    const auto ms = span_of(m, "response");
    return run([&] { return sdofid::identify_frf_magnitude_data(fs, ms, cs, o); });
  }
  if (h.dtype().kind() != 'c') {
    throw py::type_error(
        "response must be complex (H = re + 1j * im); for |H| only pass magnitude_only=True");
  }
  const ComplexArray hc = ComplexArray::ensure(response);
  if (hc.ndim() != 1) throw py::value_error("response must be a 1-D array");
  const std::span<const std::complex<double>> hs(hc.data(), static_cast<std::size_t>(hc.size()));
  return run([&] { return sdofid::identify_frf_data(fs, hs, cs, o); });
}

sdofid::Identification identify_sweep(const py::object& input, const py::object& output,
                                      std::optional<double> fs, const py::object& time_s,
                                      bool frequency_domain, const std::string& source,
                                      const OptionalBand& band, std::optional<double> mass_kg,
                                      const std::optional<std::string>& model, std::optional<bool> remove_drift,
                                      int max_iterations, bool keep_curves) {
  sdofid::SweepDataOptions o;
  o.identify = identify_options(band, mass_kg, model, remove_drift, max_iterations, keep_curves);
  o.frequency_domain = frequency_domain;
  o.source = source;
  const RealArray u = real_array(input, "input");
  const RealArray y = real_array(output, "output");
  const auto us = span_of(u, "input");
  const auto ys = span_of(y, "output");
  if (fs.has_value() == !time_s.is_none()) {
    throw py::value_error("give exactly one of sample_rate_hz and time_s");
  }
  if (fs) {
    return run([&] { return sdofid::identify_sweep_data(us, ys, *fs, o); });
  }
  const RealArray t = real_array(time_s, "time_s");
  const auto ts = span_of(t, "time_s");
  return run([&] { return sdofid::identify_sweep_data(ts, us, ys, o); });
}

sdofid::Identification identify_file(
    const std::filesystem::path& path, const std::optional<std::string>& column,
    const std::optional<std::string>& input, const std::optional<std::string>& output,
    std::optional<double> sample_rate_hz, bool frf, std::optional<std::size_t> block,
    const OptionalBand& band, std::optional<double> mass_kg, const std::optional<std::string>& model,
    std::optional<bool> remove_drift, int max_iterations, bool keep_curves) {
  sdofid::FileOptions o;
  o.identify = identify_options(band, mass_kg, model, remove_drift, max_iterations, keep_curves);
  o.column = column.value_or("");
  o.input = input.value_or("");
  o.output = output.value_or("");
  o.sample_rate_hz = sample_rate_hz;
  o.frf = frf;
  o.block = block;
  return run([&] {
    auto id = sdofid::identify_file(path, o);
    if (!id && id.error().file.empty()) id.error().file = path.string();  // as the CLI says
    return id;
  });
}

py::dict numbers_of(const sdofid::Estimate& e) {
  py::dict d;
  for (const auto& [name, value] : e.numbers) d[py::str(name)] = value;
  return d;
}

py::dict series_of(const sdofid::Estimate& e) {
  py::dict d;
  for (const auto& s : e.series) d[py::str(s.name)] = numpy_of(s.values);
  return d;
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void bind_enums(py::module_& m) {
  py::enum_<sdofid::Status>(m, "Status",
                            "How far a result can be trusted: ok, or suspect (the numbers are "
                            "given, the warnings say why they may be wrong; sdof-id exits 6).")
      .value("ok", sdofid::Status::kOk)
      .value("suspect", sdofid::Status::kSuspect);
  py::enum_<sdofid::ChannelRole>(m, "ChannelRole", "What a channel of a record is taken to be.")
      .value("response", sdofid::ChannelRole::kResponse)
      .value("force", sdofid::ChannelRole::kForce)
      .value("base", sdofid::ChannelRole::kBase);
  py::enum_<sdofid::DampingModel>(m, "DampingModel",
                                  "How a decay dissipates energy: viscous (exponential envelope), "
                                  "coulomb (dry friction, linear envelope), amplitude_dependent.")
      .value("viscous", sdofid::DampingModel::kViscous)
      .value("coulomb", sdofid::DampingModel::kCoulomb)
      .value("amplitude_dependent", sdofid::DampingModel::kAmplitudeDependent);
}

// The parts of the result of a record with several modes, channels or decays.
void bind_parts(py::module_& m) {
  using sdofid::ModeEstimate;
  py::class_<ModeEstimate>(m, "ModeEstimate", "One mode: the four numbers of the JSON contract.")
      .def_readonly("natural_frequency_hz", &ModeEstimate::natural_frequency_hz, "f_n in Hz")
      .def_readonly("natural_frequency_hz_std", &ModeEstimate::natural_frequency_hz_std,
                    "standard error of f_n in Hz (nan: none; inf: unbounded)")
      .def_readonly("damping_ratio", &ModeEstimate::damping_ratio, "zeta (dimensionless)")
      .def_readonly("damping_ratio_std", &ModeEstimate::damping_ratio_std,
                    "standard error of zeta (nan: none; inf: unbounded)")
      .def_readonly("amplitude", &ModeEstimate::amplitude,
                    "amplitude (decays) or residue magnitude (FRFs) per channel, in its units")
      .def_readonly("residue", &ModeEstimate::residue,
                    "several FRFs: the complex residue per channel (empty otherwise)")
      .def("__repr__", [](const ModeEstimate& e) {
        return "<sdofid.ModeEstimate f_n=" + number_text(e.natural_frequency_hz) +
               " Hz, zeta=" + number_text(e.damping_ratio) + ">";
      });
  using sdofid::ChannelResult;
  py::class_<ChannelResult>(m, "ChannelResult", "One channel's own identification.")
      .def_readonly("channel", &ChannelResult::channel, "the column name, or the UFF node")
      .def_readonly("role", &ChannelResult::role)
      .def_readonly("quantity", &ChannelResult::quantity, "e.g. 'acceleration', or empty")
      .def_readonly("estimate", &ChannelResult::estimate, "the channel's dominant mode")
      .def_readonly("modes", &ChannelResult::modes, "every mode seen in the channel")
      .def_readonly("status", &ChannelResult::status)
      .def_readonly("model", &ChannelResult::model, "FRFs: the shape fitted, or empty")
      .def_property_readonly(
          "model_source", [](const ChannelResult& c) { return std::string(sdofid::to_string(c.model_source)); },
          "FRFs: where the shape came from (option, names, header, criterion, default)");
  using sdofid::HitResult;
  py::class_<HitResult>(m, "HitResult", "One decay of a record holding several (hits, plucks).")
      .def_readonly("start_s", &HitResult::start_s, "start of the decay in s")
      .def_readonly("end_s", &HitResult::end_s, "end of the decay in s")
      .def_readonly("estimate", &HitResult::estimate)
      .def_readonly("status", &HitResult::status);
  using sdofid::BackbonePoint;
  py::class_<BackbonePoint>(m, "BackbonePoint", "f_n and zeta at one amplitude (nonlinear decays).")
      .def_readonly("amplitude", &BackbonePoint::amplitude, "in the channel's units")
      .def_readonly("estimate", &BackbonePoint::estimate);
  using sdofid::ColumnBelief;
  py::class_<ColumnBelief>(m, "ColumnBelief", "What a column of a time record was taken for.")
      .def_readonly("channel", &ColumnBelief::channel, "the column name")
      .def_readonly("role", &ColumnBelief::role)
      .def_readonly("quantity", &ColumnBelief::quantity, "e.g. 'acceleration', or empty")
      .def_readonly("basis", &ColumnBelief::basis, "'name', 'unit', 'shape' or 'default'");
}

void bind_estimate(py::module_& m) {
  py::class_<sdofid::Estimate>(m, "Estimate", "One estimator's answer.")
      .def_readonly("method", &sdofid::Estimate::method)
      .def_readonly("natural_frequency_hz", &sdofid::Estimate::natural_frequency_hz, "f_n in Hz")
      .def_readonly("natural_frequency_hz_std", &sdofid::Estimate::natural_frequency_hz_std,
                    "standard error of f_n in Hz (nan: none; inf: unbounded)")
      .def_readonly("damping_ratio", &sdofid::Estimate::damping_ratio, "zeta (dimensionless)")
      .def_readonly("damping_ratio_std", &sdofid::Estimate::damping_ratio_std,
                    "standard error of zeta (nan: none; inf: unbounded)")
      .def_readonly("damped_frequency_hz", &sdofid::Estimate::damped_frequency_hz,
                    "f_d = f_n sqrt(1 - zeta^2) in Hz")
      .def_readonly("valid", &sdofid::Estimate::valid)
      .def_readonly("note", &sdofid::Estimate::note)
      .def_property_readonly("numbers", &numbers_of, "estimator-specific scalars (dict)")
      .def_property_readonly("series", &series_of, "estimator-specific arrays (dict of arrays)")
      .def("__repr__", [](const sdofid::Estimate& e) {
        return "<sdofid.Estimate " + e.method + ": f_n=" + std::to_string(e.natural_frequency_hz) +
               " Hz, zeta=" + std::to_string(e.damping_ratio) + (e.valid ? "" : " (invalid)") + ">";
      });

  py::class_<sdofid::FitQuality>(m, "FitQuality", "Quality of the recommended nonlinear fit.")
      .def_readonly("converged", &sdofid::FitQuality::converged)
      .def_readonly("termination", &sdofid::FitQuality::termination)
      .def_readonly("iterations", &sdofid::FitQuality::iterations)
      .def_readonly("residuals", &sdofid::FitQuality::residuals)
      .def_readonly("parameters", &sdofid::FitQuality::parameters)
      .def_readonly("r_squared", &sdofid::FitQuality::r_squared)
      .def_readonly("nrmse", &sdofid::FitQuality::nrmse)
      .def_readonly("residual_rms", &sdofid::FitQuality::residual_rms);
}

using Id = sdofid::Identification;

void bind_recommended(py::class_<Id>& c) {
  c.def_property_readonly(
       "natural_frequency_hz", [](const Id& id) { return id.recommended.natural_frequency_hz; },
       "natural frequency f_n in Hz (the recommended estimate)")
      .def_property_readonly(
          "natural_frequency_hz_std",
          [](const Id& id) { return id.recommended.natural_frequency_hz_std; },
          "standard error of f_n in Hz (nan: none; inf: unbounded)")
      .def_property_readonly(
          "damping_ratio", [](const Id& id) { return id.recommended.damping_ratio; },
          "damping ratio zeta, dimensionless (the recommended estimate)")
      .def_property_readonly(
          "damping_ratio_std", [](const Id& id) { return id.recommended.damping_ratio_std; },
          "standard error of zeta (nan: none; inf: unbounded)")
      .def_property_readonly(
          "damped_frequency_hz", [](const Id& id) { return id.recommended.damped_frequency_hz; },
          "damped natural frequency f_d in Hz")
      .def_property_readonly(
          "f_n", [](const Id& id) { return id.recommended.natural_frequency_hz; },
          "natural frequency in Hz (the recommended estimate)")
      .def_property_readonly(
          "f_n_std", [](const Id& id) { return id.recommended.natural_frequency_hz_std; },
          "standard error of f_n in Hz")
      .def_property_readonly(
          "zeta", [](const Id& id) { return id.recommended.damping_ratio; },
          "damping ratio (the recommended estimate)")
      .def_property_readonly(
          "zeta_std", [](const Id& id) { return id.recommended.damping_ratio_std; },
          "standard error of zeta")
      .def_property_readonly(
          "method", [](const Id& id) { return id.recommended.method; },
          "the estimator of the recommended estimate, e.g. 'time_fit', 'frf_fit'");
}

void bind_identification(py::module_& m) {
  py::class_<Id> c(m, "Identification",
                   "Everything identified from one record: the same numbers as sdof-id --json.");
  bind_recommended(c);
  c.def_readonly("recommended", &Id::recommended)
      .def_readonly("estimates", &Id::estimates, "every estimator that ran, in order")
      .def_readonly("fit", &Id::fit)
      .def_readonly("kind", &Id::kind, "'free_decay', 'frf', 'sweep', ...")
      .def_readonly("source", &Id::source, "the file (or the name given), or empty")
      .def_readonly("channel", &Id::channel, "the analysed column(s)")
      .def_readonly("model", &Id::model, "FRF shape fitted ('receptance', ...), empty for decays")
      .def_property_readonly(
          "model_source",
          [](const Id& id) { return std::string(sdofid::to_string(id.model_source)); },
          "where the FRF shape came from: option, names, header, criterion or default")
      .def_readonly("model_evidence", &Id::model_evidence)
      .def_property_readonly(
          "model_scores",
          [](const Id& id) {
            py::list out;
            for (const auto& s : id.model_scores)
              out.append(py::make_tuple(std::string(sdofid::to_string(s.model)), s.bic));
            return out;
          },
          "criterion: (shape, BIC) of every candidate, best first")
      .def_readonly("status", &Id::status, "sdofid.Status.ok or sdofid.Status.suspect")
      .def_readonly("modes", &Id::modes, "every mode, by frequency (ModeEstimate list)")
      .def_readonly("channels", &Id::channels, "each channel's own result (several responses)")
      .def_readonly("columns", &Id::columns, "what each column was taken for (ColumnBelief list)")
      .def_readonly("hits", &Id::hits, "each decay's own result (several decays in a record)")
      .def_readonly("damping_model", &Id::damping_model)
      .def_readonly("backbone", &Id::backbone, "f_n and zeta against amplitude (nonlinear)")
      .def_property_readonly(
          "warnings", [](const Id& id) { return sdofid::displayed_warnings(id); },
          "why the result may be wrong (list of str; the reasons of a suspect status last)")
      .def_property_readonly(
          "suspect_reasons",
          [](const Id& id) {
            std::vector<std::string> codes;
            for (const sdofid::Suspicion s : id.suspicions)
              codes.emplace_back(sdofid::suspicion_code(s));
            return codes;
          },
          "why the result is suspect: codes such as 'damping_at_bound' (list of str)")
      .def_readonly("report", &Id::report)
      .def_readonly("sample_rate_hz", &Id::sample_rate_hz, "in Hz (nan for FRF tables)")
      .def_readonly("samples", &Id::samples, "samples (or FRF lines) in the record")
      .def_readonly("samples_used", &Id::samples_used, "samples (or lines) analysed")
      .def_readonly("mass_kg", &Id::mass_kg, "the mass given, in kg, or None")
      .def_property_readonly(
          "window_s",
          [](const Id& id) { return py::make_tuple(id.window_start_s, id.window_end_s); },
          "(start, end) of the analysed part of the record in s")
      .def_property_readonly(
          "band_hz", [](const Id& id) { return tuple_or_none(id.band); },
          "(low, high) of the frequency band used, in Hz, or None")
      .def_property_readonly(
          "physical",
          [](const Id& id) -> py::object {
            if (!id.physical) return py::none();
            return py::dict(
                "stiffness_n_per_m"_a = id.physical->stiffness_n_per_m,
                "stiffness_n_per_m_std"_a = id.physical->stiffness_std_n_per_m,
                "damping_n_s_per_m"_a = id.physical->damping_n_s_per_m,
                "damping_n_s_per_m_std"_a = id.physical->damping_std_n_s_per_m,
                "critical_damping_n_s_per_m"_a = id.physical->critical_damping_n_s_per_m);
          },
          "k in N/m, c and c_c in N s/m (with mass_kg), else None")
      .def_property_readonly(
          "curves",
          [](const Id& id) -> py::object {
            const auto& cv = id.curves;
            if (cv.x.empty()) return py::none();
            return py::dict("x"_a = numpy_of(cv.x), "data"_a = numpy_of(cv.data),
                            "data_imag"_a = numpy_of(cv.data_imag), "fit"_a = numpy_of(cv.fit),
                            "fit_imag"_a = numpy_of(cv.fit_imag));
          },
          "data and fitted curves (keep_curves=True), else None")
      .def(
          "to_json", [](const Id& id, int indent) { return sdofid::to_json(id, indent); },
          py::arg("indent") = 2, "the JSON object of sdof-id --json (indent < 0: one line)")
      .def("format_report", &sdofid::format_report, "the readable report of sdof-id")
      .def("__repr__", [](const Id& id) {
        return "<sdofid.Identification " + id.kind + " " + id.recommended.method +
               ": f_n=" + std::to_string(id.recommended.natural_frequency_hz) +
               " Hz, zeta=" + std::to_string(id.recommended.damping_ratio) + ">";
      });
}

}  // namespace

PYBIND11_MODULE(_sdofid, m) {
  m.doc() =
      "The compiled part of sdofid (private: use the package `sdofid`, whose functions are "
      "typed and documented).";
  m.attr("__version__") = std::string(sdofid::kVersion);
  bind_enums(m);
  bind_parts(m);
  bind_estimate(m);
  bind_identification(m);

  m.def("identify_decay", &identify_decay, py::arg("samples"), py::kw_only(),
        py::arg("sample_rate_hz") = py::none(), py::arg("time_s") = py::none(),
        py::arg("name") = "response", py::arg("source") = "", SDOFID_COMMON_ARGS);
  m.def("identify_frf", &identify_frf, py::arg("frequency_hz"), py::arg("response"),
        py::arg("coherence") = py::none(), py::kw_only(), py::arg("magnitude_only") = false,
        py::arg("name") = "H", py::arg("source") = "", SDOFID_COMMON_ARGS);
  m.def("identify_sweep", &identify_sweep, py::arg("input"), py::arg("output"), py::kw_only(),
        py::arg("sample_rate_hz") = py::none(), py::arg("time_s") = py::none(),
        py::arg("frequency_domain") = false, py::arg("source") = "", SDOFID_COMMON_ARGS);
  m.def("identify_file", &identify_file, py::arg("path"), py::kw_only(),
        py::arg("column") = py::none(), py::arg("input") = py::none(),
        py::arg("output") = py::none(), py::arg("sample_rate_hz") = py::none(),
        py::arg("frf") = false, py::arg("block") = py::none(), SDOFID_COMMON_ARGS);
  m.def(
      "list_records",
      [](const std::filesystem::path& dir) {
        auto paths = sdofid::list_records(dir);
        if (!paths) raise(paths.error());
        std::vector<std::string> out;
        for (const auto& p : *paths) out.push_back(p.string());
        return out;
      },
      py::arg("directory"));
}
