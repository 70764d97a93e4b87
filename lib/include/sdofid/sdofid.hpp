// sdofid: identification of single-degree-of-freedom oscillators from measured records.
// The one header to include: it forwards every public header.
#pragma once

#include <string_view>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"
#include "sdofid/dsp/peaks.hpp"
#include "sdofid/dsp/pulse.hpp"
#include "sdofid/dsp/spectrum.hpp"
#include "sdofid/dsp/welch.hpp"
#include "sdofid/estimators/backbone.hpp"
#include "sdofid/estimators/fdd.hpp"
#include "sdofid/estimators/half_power.hpp"
#include "sdofid/estimators/log_decrement.hpp"
#include "sdofid/estimators/noise_model.hpp"
#include "sdofid/estimators/random_decrement.hpp"
#include "sdofid/fit/decay_fit.hpp"
#include "sdofid/fit/frf_fit.hpp"
#include "sdofid/fit/joint_decay_fit.hpp"
#include "sdofid/fit/joint_frf_fit.hpp"
#include "sdofid/fit/psd_fit.hpp"
#include "sdofid/fit/sweep.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/io/frf.hpp"
#include "sdofid/io/frf_quantity.hpp"
#include "sdofid/io/gaps.hpp"
#include "sdofid/io/lvm.hpp"
#include "sdofid/io/mat.hpp"
#include "sdofid/io/sound.hpp"
#include "sdofid/io/uff.hpp"
#include "sdofid/model/crlb.hpp"
#include "sdofid/model/oscillator.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/output/plot.hpp"
#include "sdofid/output/report.hpp"
#include "sdofid/pipeline/ambient.hpp"
#include "sdofid/pipeline/api.hpp"
#include "sdofid/pipeline/batch.hpp"
#include "sdofid/pipeline/classify.hpp"
#include "sdofid/pipeline/hits.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/identify_multi.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid {
inline constexpr std::string_view kVersion = "0.1.0";
}  // namespace sdofid
