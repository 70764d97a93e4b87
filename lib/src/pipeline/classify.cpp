// classify_record: what a time record is, from its column names and the shape of its signals
// (issue 21, item 1). The router switches on the RecordPlan it returns.
#include "sdofid/pipeline/classify.hpp"

#include <algorithm>
#include <span>
#include <array>
#include <cctype>
#include <cmath>
#include <string>
#include <utility>

#include "dsp/median.hpp"
#include "sdofid/dsp/pulse.hpp"

namespace sdofid {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A unit string normalised: blanks dropped, "²" -> "^2", "**" -> "^", the micro signs (UTF-8
// U+00B5, U+03BC, and a cp1252 byte 0xB5) -> "u".
std::string normalise_unit(std::string u) {
  const std::array<std::pair<std::string_view, std::string_view>, 6> subst{{
      {"\xc2\xb2", "^2"}, {"**", "^"}, {"\xc2\xb5", "u"}, {"\xce\xbc", "u"}, {"\xb5", "u"},
      {" ", ""}}};
  for (const auto& [from, to] : subst) {
    for (std::size_t p = u.find(from); p != std::string::npos; p = u.find(from, p + to.size())) {
      u.replace(p, from.size(), to);
    }
  }
  return u;
}

MeasuredQuantity quantity_of_unit(const std::string& unit) {
  struct Entry {
    std::string_view unit;
    MeasuredQuantity quantity;
  };
  static constexpr std::array<Entry, 37> kUnits{{
      {"m", MeasuredQuantity::kDisplacement},     {"mm", MeasuredQuantity::kDisplacement},
      {"um", MeasuredQuantity::kDisplacement},    {"nm", MeasuredQuantity::kDisplacement},
      {"cm", MeasuredQuantity::kDisplacement},    {"in", MeasuredQuantity::kDisplacement},
      {"mil", MeasuredQuantity::kDisplacement},   {"micron", MeasuredQuantity::kDisplacement},
      {"m/s", MeasuredQuantity::kVelocity},       {"mm/s", MeasuredQuantity::kVelocity},
      {"um/s", MeasuredQuantity::kVelocity},      {"cm/s", MeasuredQuantity::kVelocity},
      {"in/s", MeasuredQuantity::kVelocity},      {"ips", MeasuredQuantity::kVelocity},
      {"ms-1", MeasuredQuantity::kVelocity},      {"ms^-1", MeasuredQuantity::kVelocity},
      {"m/s^2", MeasuredQuantity::kAcceleration}, {"m/s2", MeasuredQuantity::kAcceleration},
      {"ms2", MeasuredQuantity::kAcceleration},   {"ms-2", MeasuredQuantity::kAcceleration},
      {"ms^-2", MeasuredQuantity::kAcceleration}, {"mm/s^2", MeasuredQuantity::kAcceleration},
      {"mm/s2", MeasuredQuantity::kAcceleration}, {"m/s/s", MeasuredQuantity::kAcceleration},
      {"in/s^2", MeasuredQuantity::kAcceleration}, {"g", MeasuredQuantity::kAcceleration},
      {"gs", MeasuredQuantity::kAcceleration},    {"g's", MeasuredQuantity::kAcceleration},
      {"mg", MeasuredQuantity::kAcceleration},    {"n", MeasuredQuantity::kForce},
      {"kn", MeasuredQuantity::kForce},           {"lbf", MeasuredQuantity::kForce},
      {"lb", MeasuredQuantity::kForce},           {"kgf", MeasuredQuantity::kForce},
      {"newton", MeasuredQuantity::kForce},       {"newtons", MeasuredQuantity::kForce},
      {"mn", MeasuredQuantity::kForce},
  }};
  for (const auto& e : kUnits) {
    if (unit == e.unit) return e.quantity;
  }
  return MeasuredQuantity::kUnknown;
}

// The unit a name states: the last bracketed or parenthesised group, else the part after the
// last '_' or blank (e.g. "force_N", "accel_ms2", "ch1_g").
std::optional<std::string> unit_of(const std::string& name) {
  for (const auto& [open, close] : {std::pair{'[', ']'}, std::pair{'(', ')'}}) {
    const std::size_t c = name.rfind(close);
    const std::size_t o = c == std::string::npos ? c : name.rfind(open, c);
    if (o != std::string::npos) return normalise_unit(name.substr(o + 1, c - o - 1));
  }
  const std::size_t p = name.find_last_of("_ ");
  if (p == std::string::npos || p + 1 >= name.size()) return std::nullopt;
  return normalise_unit(name.substr(p + 1));
}

// The alphabetic words of a lower-case name ("hammer_force_n" -> hammer, force, n).
std::vector<std::string> words_of(const std::string& name) {
  std::vector<std::string> words;
  std::string w;
  for (char c : name) {
    if (std::isalpha(static_cast<unsigned char>(c))) {
      w += c;
    } else if (!w.empty()) {
      words.push_back(std::move(w));
      w.clear();
    }
  }
  if (!w.empty()) words.push_back(std::move(w));
  return words;
}

bool starts_with_any(const std::string& w, std::initializer_list<std::string_view> prefixes) {
  return std::any_of(prefixes.begin(), prefixes.end(),
                     [&](std::string_view p) { return w.starts_with(p); });
}

// Role and quantity that the words of a name state.
NameClass classify_words(const std::vector<std::string>& words) {
  NameClass c;
  for (const auto& w : words) {
    if (starts_with_any(w, {"base", "shaker", "ground"})) c.role = ChannelRole::kBase;
  }
  for (const auto& w : words) {
    const bool force_word = starts_with_any(w, {"force", "hammer", "kraft", "excit", "load"}) ||
                            w == "f" || w == "exc";
    if (force_word && !c.role) {
      c.role = ChannelRole::kForce;
      c.quantity = MeasuredQuantity::kForce;
    }
    if (starts_with_any(w, {"response", "resp", "output"}) && !c.role) {
      c.role = ChannelRole::kResponse;
    }
    if (c.quantity != MeasuredQuantity::kUnknown) continue;
    if (starts_with_any(w, {"acc"})) c.quantity = MeasuredQuantity::kAcceleration;
    if (starts_with_any(w, {"vel"})) c.quantity = MeasuredQuantity::kVelocity;
    if (starts_with_any(w, {"disp", "displacement"})) c.quantity = MeasuredQuantity::kDisplacement;
  }
  if (c.role || c.quantity != MeasuredQuantity::kUnknown) c.source = RoleSource::kName;
  return c;
}

double rms(std::span<const double> x, double centre) {
  double s = 0.0;
  for (double v : x) s += (v - centre) * (v - centre);
  return x.empty() ? 0.0 : std::sqrt(s / static_cast<double>(x.size()));
}

}  // namespace

NameClass classify_name(std::string_view raw) {
  const std::string name = lower(raw);
  NameClass c = classify_words(words_of(name));
  if (const auto unit = unit_of(name)) {
    const MeasuredQuantity q = quantity_of_unit(*unit);
    if (q != MeasuredQuantity::kUnknown) {
      // A unit is the more precise statement (a "force" column in N; an "accel" in g).
      if (c.quantity == MeasuredQuantity::kUnknown || q != MeasuredQuantity::kForce || !c.role) {
        c.quantity = q;
        c.source = RoleSource::kUnit;
      }
      if (q == MeasuredQuantity::kForce && !c.role) c.role = ChannelRole::kForce;
    }
  }
  if (name == "f") {
    c.role = ChannelRole::kForce;
    c.quantity = MeasuredQuantity::kForce;
    c.source = RoleSource::kName;
  }
  return c;
}

SignalShape classify_shape(std::span<const double> x, double sample_rate_hz) {
  const std::size_t n = x.size();
  if (n < 16) return SignalShape::kOther;
  const std::optional<Pulse> pulse = find_pulse(x, sample_rate_hz);
  if (pulse && is_impact_pulse(*pulse)) return SignalShape::kPulse;
  // Quarter rms about the median: dying away, or active throughout.
  std::vector<double> copy(x.begin(), x.end());
  const double centre = detail::median(copy);
  const std::size_t q = n / 4;
  std::array<double, 4> r{};
  for (std::size_t k = 0; k < 4; ++k) r[k] = rms(x.subspan(k * q, k == 3 ? n - 3 * q : q), centre);
  const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
  // Factor 4 in rms (12 dB): a free decay over a record long enough to see it end falls
  // further; a stationary signal's quarters differ by far less.
  constexpr double kRmsRatio = 4.0;
  std::size_t k_peak = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (std::abs(x[i] - centre) > std::abs(x[k_peak] - centre)) k_peak = i;
  }
  const std::size_t peak_quarter = std::min<std::size_t>(3, k_peak / std::max<std::size_t>(q, 1));
  if (r[3] * kRmsRatio < r[peak_quarter]) return SignalShape::kDecay;
  if (*hi <= kRmsRatio * *lo) return SignalShape::kStationary;
  return SignalShape::kOther;
}

RecordPlan classify_record(const TimeRecord& rec) {
  RecordPlan plan;
  const double fs = rec.sample_rate_hz;
  for (std::size_t i = 0; i < rec.channels.size(); ++i) {
    const Channel& ch = rec.channels[i];
    const NameClass nc = classify_name(ch.name);
    ChannelClass c;
    c.index = i;
    c.name = ch.name;
    c.role = nc.role.value_or(ChannelRole::kResponse);
    c.quantity = nc.quantity;
    c.role_source = nc.role ? nc.source : RoleSource::kDefault;
    c.quantity_source = nc.quantity != MeasuredQuantity::kUnknown ? nc.source : RoleSource::kDefault;
    c.shape = classify_shape(ch.values, fs);
    plan.channels.push_back(std::move(c));
  }
  if (plan.channels.size() < 2) {
    if (!plan.channels.empty()) plan.responses.push_back(0);
    return plan;
  }
  // The input: the first channel whose name says force or base; else the only pulse beside
  // channels that are not pulses (a hammer's force channel with a name that says nothing).
  for (const auto& c : plan.channels) {
    if (c.role != ChannelRole::kResponse) {
      plan.input = c.index;
      break;
    }
  }
  if (!plan.input) {
    const auto pulses = std::count_if(plan.channels.begin(), plan.channels.end(),
                                      [](const ChannelClass& c) { return c.shape == SignalShape::kPulse; });
    if (pulses == 1) {
      for (auto& c : plan.channels) {
        if (c.shape != SignalShape::kPulse) continue;
        c.role = ChannelRole::kForce;
        c.role_source = RoleSource::kShape;
        if (c.quantity == MeasuredQuantity::kUnknown) c.quantity = MeasuredQuantity::kForce;
        plan.input = c.index;
      }
    }
  }
  for (auto& c : plan.channels) {
    if (plan.input && c.index == *plan.input) continue;
    c.role = ChannelRole::kResponse;  // a second force-named channel is analysed as a response
    plan.responses.push_back(c.index);
  }
  if (plan.input) {
    const SignalShape s = plan.channels[*plan.input].shape;
    // A named input that is not a clean pulse is still a hit when a pulse holds most of its
    // energy (a double hit, a noisy force channel); otherwise it drives a sweep (random or
    // swept, or one that starts late), as the legacy route took it.
    constexpr double kNamedHitEnergyFraction = 0.5;
    const std::optional<Pulse> p = find_pulse(rec.channels[*plan.input].values, fs);
    const bool hit = s == SignalShape::kPulse ||
                     (s != SignalShape::kStationary && p && p->energy_fraction >= kNamedHitEnergyFraction);
    plan.kind = hit ? RecordClass::kImpact : RecordClass::kSweep;
    return plan;
  }
  const bool all_named = std::all_of(plan.channels.begin(), plan.channels.end(), [](const auto& c) {
    return c.quantity != MeasuredQuantity::kUnknown && c.quantity != MeasuredQuantity::kForce;
  });
  const bool all_decay = std::all_of(plan.channels.begin(), plan.channels.end(),
                                     [](const auto& c) { return c.shape == SignalShape::kDecay; });
  if (all_named || all_decay || plan.channels.size() > 2) {
    plan.kind = RecordClass::kMultiResponse;
    return plan;
  }
  // Two channels and nothing said: the legacy default, a sweep with the input first.
  plan.kind = RecordClass::kSweep;
  plan.input = 0;
  plan.channels[0].role = ChannelRole::kForce;
  plan.responses = {1};
  return plan;
}

std::string_view to_string(MeasuredQuantity q) noexcept {
  switch (q) {
    case MeasuredQuantity::kDisplacement: return "displacement";
    case MeasuredQuantity::kVelocity: return "velocity";
    case MeasuredQuantity::kAcceleration: return "acceleration";
    case MeasuredQuantity::kForce: return "force";
    case MeasuredQuantity::kUnknown: break;
  }
  return "";
}

std::string_view to_string(ChannelRole r) noexcept {
  switch (r) {
    case ChannelRole::kForce: return "force";
    case ChannelRole::kBase: return "base";
    case ChannelRole::kResponse: break;
  }
  return "response";
}

std::string_view to_string(RoleSource s) noexcept {
  switch (s) {
    case RoleSource::kName: return "name";
    case RoleSource::kUnit: return "unit";
    case RoleSource::kShape: return "shape";
    case RoleSource::kDefault: break;
  }
  return "default";
}

std::string_view to_string(RecordClass k) noexcept {
  switch (k) {
    case RecordClass::kMultiResponse: return "multi_response";
    case RecordClass::kImpact: return "impact";
    case RecordClass::kSweep: return "sweep";
    case RecordClass::kFreeDecay: break;
  }
  return "free_decay";
}

std::optional<FrfModel> frf_model_for(MeasuredQuantity q) noexcept {
  switch (q) {
    case MeasuredQuantity::kDisplacement: return FrfModel::kReceptance;
    case MeasuredQuantity::kVelocity: return FrfModel::kMobility;
    case MeasuredQuantity::kAcceleration: return FrfModel::kAccelerance;
    default: break;
  }
  return std::nullopt;
}

}  // namespace sdofid
