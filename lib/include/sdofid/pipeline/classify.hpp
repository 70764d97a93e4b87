// What a time record is, from its content and its column names (issue 21, item 1): which
// channel is a force or a base motion, what each response measures, and so which route
// identifies it. The router (identify_file) switches on RecordPlan::kind.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sdofid/core/record.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid {

/// The physical quantity a channel measures, from its name or unit.
enum class MeasuredQuantity { kUnknown, kDisplacement, kVelocity, kAcceleration, kForce };

/// How a channel's role or quantity was found.
enum class RoleSource {
  kName,     ///< a word of the column name ("force", "hammer", "accel", "disp", ...)
  kUnit,     ///< the unit in the name ("[N]", "_g", "(mm/s)", "m/s^2", ...)
  kShape,    ///< the signal itself (a short pulse then quiet: an impact force)
  kDefault,  ///< nothing said: the route's default (a response)
};

/// The shape of an excitation signal (issue 21, item 1).
enum class SignalShape {
  kPulse,       ///< a short one-signed pulse, then quiet (a hammer hit)
  kStationary,  ///< active over the whole record (a sweep or random input, a forced response)
  kDecay,       ///< large early, then dying away (a free response)
  kOther,
};

/// What the classification believed of one channel.
struct ChannelClass {
  std::size_t index = 0;  ///< in TimeRecord::channels
  std::string name;
  ChannelRole role = ChannelRole::kResponse;
  MeasuredQuantity quantity = MeasuredQuantity::kUnknown;
  RoleSource role_source = RoleSource::kDefault;
  RoleSource quantity_source = RoleSource::kDefault;  ///< what stated the quantity
  SignalShape shape = SignalShape::kOther;
};

/// The routes of a time record.
enum class RecordClass {
  kFreeDecay,      ///< one response, no excitation: identify_free_decay
  kMultiResponse,  ///< several responses, no excitation: each channel and the joint fit
  kImpact,         ///< a force pulse and the response(s): identify_impact
  kSweep,          ///< an input that is active throughout (force or base) and a response
};

/// The classification of a time record: the route and the channels it uses.
struct RecordPlan {
  RecordClass kind = RecordClass::kFreeDecay;
  std::optional<std::size_t> input;    ///< the force or base channel (impact, sweep)
  std::vector<std::size_t> responses;  ///< the response channels, in file order
  std::vector<ChannelClass> channels;  ///< every channel, in file order
};

/// MeasuredQuantity and role a column name states: words (force, F, hammer, Kraft, excitation, load;
/// base; acc/accel, vel, disp) and units in brackets, parentheses or after the last '_' or
/// blank (N, kN, lbf; m, mm, um, µm; m/s, mm/s; m/s^2, m/s², ms2, g). nullopt: it says nothing.
struct NameClass {
  std::optional<ChannelRole> role;
  MeasuredQuantity quantity = MeasuredQuantity::kUnknown;
  RoleSource source = RoleSource::kDefault;
};
[[nodiscard]] NameClass classify_name(std::string_view name);

/// The shape of a signal (see SignalShape): kPulse when the samples beyond 10 % of the largest
/// excursion from the median all lie in one run of one sign no longer than 2 % of the record
/// (at most 20 ms), and nothing after it exceeds 10 % (a hammer's pulse over its noise); kDecay
/// when the rms of the last quarter is below a quarter of the rms of the quarter around the
/// largest excursion; kStationary when every quarter's rms is within a factor 4 of the others.
[[nodiscard]] SignalShape classify_shape(std::span<const double> x, double sample_rate_hz);

/// Classifies a time record of at least two channels (one channel: kFreeDecay):
/// - an input is the channel whose name says force or base, else the only channel of kPulse
///   shape beside responses that are not pulses;
/// - an input of kPulse shape makes an impact, any other input a sweep (the legacy default of
///   two channels with nothing said and not both decaying is a sweep too, input first);
/// - without an input, every channel is a response: kMultiResponse.
[[nodiscard]] RecordPlan classify_record(const TimeRecord& record);

/// Display names (JSON, text report): "displacement", "velocity", "acceleration", "force", "".
[[nodiscard]] std::string_view to_string(MeasuredQuantity quantity) noexcept;
/// "response", "force", "base".
[[nodiscard]] std::string_view to_string(ChannelRole role) noexcept;
/// "name", "unit", "shape", "default".
[[nodiscard]] std::string_view to_string(RoleSource source) noexcept;
/// "free_decay", "multi_response", "impact", "sweep".
[[nodiscard]] std::string_view to_string(RecordClass kind) noexcept;

/// The FRF shape of force to `quantity` (THEORY.md section 4): receptance, mobility,
/// accelerance; nullopt when the quantity is unknown.
[[nodiscard]] std::optional<FrfModel> frf_model_for(MeasuredQuantity response) noexcept;

}  // namespace sdofid
