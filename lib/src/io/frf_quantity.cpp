// The FRF shape a file states: column names and units, UFF58 headers (THEORY.md section 4).
#include "sdofid/io/frf_quantity.hpp"

#include <array>
#include <cctype>
#include <string>
#include <utility>

#include "sdofid/io/uff.hpp"

namespace sdofid {
namespace {

std::string lowered(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

void replace_all(std::string& s, std::string_view from, std::string_view to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
}

// "(...)" or "[...]" whose first bracket closes at the end: "(m/s)" yes, "(m/s)/(m/s)" no.
bool encloses(std::string_view u) {
  if (u.size() < 2 || !((u.front() == '(' && u.back() == ')') ||
                        (u.front() == '[' && u.back() == ']')))
    return false;
  int depth = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (u[i] == '(' || u[i] == '[') ++depth;
    if ((u[i] == ')' || u[i] == ']') && --depth == 0) return i + 1 == u.size();
  }
  return false;
}

// A unit in one spelling: lower case, no blanks, '*' or '.' products, superscripts as "^2",
// micro as 'u', without enclosing brackets.
std::string normal_unit(std::string_view unit) {
  std::string u;
  for (char c : lowered(unit))
    if (!std::isspace(static_cast<unsigned char>(c)) && c != '*' && c != '.') u += c;
  replace_all(u, "\xc2\xb2", "^2");  // superscript two
  replace_all(u, "\xc2\xb5", "u");   // micro sign
  replace_all(u, "\xce\xbc", "u");   // Greek mu
  replace_all(u, "^^", "^");
  if (u.size() >= 3 && u.ends_with("s2") && u[u.size() - 3] == '/') u.insert(u.size() - 1, "^");
  while (encloses(u)) u = u.substr(1, u.size() - 2);
  return u;
}

struct UnitWord {
  std::string_view unit;
  PhysicalQuantity quantity;
};

// Units of the quantities a vibration FRF relates (SI and the customary ones analysers offer).
constexpr std::array<UnitWord, 30> kUnits{{
    {"m", PhysicalQuantity::kDisplacement},      {"cm", PhysicalQuantity::kDisplacement},
    {"mm", PhysicalQuantity::kDisplacement},     {"um", PhysicalQuantity::kDisplacement},
    {"nm", PhysicalQuantity::kDisplacement},     {"in", PhysicalQuantity::kDisplacement},
    {"mil", PhysicalQuantity::kDisplacement},    {"mils", PhysicalQuantity::kDisplacement},
    {"m/s", PhysicalQuantity::kVelocity},        {"cm/s", PhysicalQuantity::kVelocity},
    {"mm/s", PhysicalQuantity::kVelocity},       {"um/s", PhysicalQuantity::kVelocity},
    {"in/s", PhysicalQuantity::kVelocity},       {"ips", PhysicalQuantity::kVelocity},
    {"ms^-1", PhysicalQuantity::kVelocity},      {"ms-1", PhysicalQuantity::kVelocity},
    {"m/s^2", PhysicalQuantity::kAcceleration},  {"cm/s^2", PhysicalQuantity::kAcceleration},
    {"mm/s^2", PhysicalQuantity::kAcceleration}, {"in/s^2", PhysicalQuantity::kAcceleration},
    {"ms^-2", PhysicalQuantity::kAcceleration},  {"ms-2", PhysicalQuantity::kAcceleration},
    {"g", PhysicalQuantity::kAcceleration},      {"gn", PhysicalQuantity::kAcceleration},
    {"n", PhysicalQuantity::kForce},             {"kn", PhysicalQuantity::kForce},
    {"mn", PhysicalQuantity::kForce},            {"lbf", PhysicalQuantity::kForce},
    {"lb", PhysicalQuantity::kForce},            {"kgf", PhysicalQuantity::kForce},
}};

std::optional<PhysicalQuantity> quantity_of_normal(std::string_view u) {
  for (const auto& w : kUnits)
    if (w.unit == u) return w.quantity;
  return std::nullopt;
}

FrfModel shape_of_motion(PhysicalQuantity motion) {
  switch (motion) {
    case PhysicalQuantity::kVelocity:
      return FrfModel::kMobility;
    case PhysicalQuantity::kAcceleration:
      return FrfModel::kAccelerance;
    default:
      return FrfModel::kReceptance;
  }
}

// A ratio unit "A/B" (normalised) split at a top-level '/': a motion over a force, or a motion
// over the same motion (transmissibility).
std::optional<FrfModel> shape_of_ratio(std::string_view u) {
  int depth = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (u[i] == '(' || u[i] == '[') ++depth;
    if (u[i] == ')' || u[i] == ']') --depth;
    if (u[i] != '/' || depth != 0) continue;
    const auto num = quantity_of_normal(normal_unit(u.substr(0, i)));
    const auto den = quantity_of_normal(normal_unit(u.substr(i + 1)));
    if (!num || !den || *num == PhysicalQuantity::kForce) continue;
    if (*den == PhysicalQuantity::kForce) return shape_of_motion(*num);
    if (*den == *num) return FrfModel::kTransmissibility;
  }
  return std::nullopt;
}

std::optional<FrfModel> shape_of_unit(std::string_view unit) {
  std::string u = normal_unit(unit);
  if (u.starts_with("dbre")) u = normal_unit(u.substr(4));  // "dB re 1 (m/s^2)/N"
  if (u.starts_with("1")) u = normal_unit(u.substr(1));
  return shape_of_ratio(u);
}

// The last bracketed or parenthesised part of a header ("|H| [(m/s^2)/N]" -> "(m/s^2)/N").
std::string_view trailing_bracket(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  if (s.empty() || (s.back() != ']' && s.back() != ')')) return {};
  const char close = s.back(), open = close == ']' ? '[' : '(';
  int depth = 0;
  for (std::size_t i = s.size(); i-- > 0;) {
    if (s[i] == close) ++depth;
    if (s[i] == open && --depth == 0) return s.substr(i + 1, s.size() - i - 2);
  }
  return {};
}

struct ShapeWord {
  std::string_view word;
  FrfModel model;
};

constexpr std::array<ShapeWord, 6> kShapeWords{{
    {"receptance", FrfModel::kReceptance},
    {"compliance", FrfModel::kReceptance},
    {"mobility", FrfModel::kMobility},
    {"accelerance", FrfModel::kAccelerance},
    {"inertance", FrfModel::kAccelerance},
    {"transmissibility", FrfModel::kTransmissibility},
}};

std::optional<FrfModel> shape_of_words(std::string_view header) {
  const std::string low = lowered(header);
  for (std::size_t i = 0; i < low.size();) {
    if (!std::isalpha(static_cast<unsigned char>(low[i]))) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < low.size() && std::isalpha(static_cast<unsigned char>(low[j]))) ++j;
    const std::string_view word(low.data() + i, j - i);
    for (const auto& w : kShapeWords)
      if (w.word == word) return w.model;
    i = j;
  }
  return std::nullopt;
}

std::string in_quotes(std::string_view s) { return "'" + std::string(s) + "'"; }

std::optional<PhysicalQuantity> uff_motion(int spec) {
  switch (spec) {
    case kUffSpecDisplacement:
      return PhysicalQuantity::kDisplacement;
    case kUffSpecVelocity:
      return PhysicalQuantity::kVelocity;
    case kUffSpecAcceleration:
      return PhysicalQuantity::kAcceleration;
    default:
      return std::nullopt;
  }
}

std::string label_of(const UffAxis& a) {
  return a.units_label == "NONE" ? std::string() : a.units_label;
}

}  // namespace

std::string_view to_string(PhysicalQuantity quantity) noexcept {
  switch (quantity) {
    case PhysicalQuantity::kDisplacement:
      return "displacement";
    case PhysicalQuantity::kVelocity:
      return "velocity";
    case PhysicalQuantity::kAcceleration:
      return "acceleration";
    case PhysicalQuantity::kForce:
      return "force";
  }
  return "displacement";
}

std::optional<PhysicalQuantity> quantity_from_unit(std::string_view unit) noexcept {
  return quantity_of_normal(normal_unit(unit));
}

std::optional<StatedShape> frf_shape_from_header(std::string_view header) {
  if (const auto m = shape_of_words(header))
    return StatedShape{*m, "column name " + in_quotes(header)};
  const std::string_view bracket = trailing_bracket(header);
  for (const std::string_view unit : {bracket, header}) {
    if (unit.empty()) continue;
    if (const auto m = shape_of_unit(unit)) return StatedShape{*m, "unit " + in_quotes(unit)};
  }
  return std::nullopt;
}

std::optional<StatedShape> frf_shape_from_headers(std::span<const std::string> headers) {
  std::optional<StatedShape> out;
  for (const std::string& h : headers) {
    auto s = frf_shape_from_header(h);
    if (!s) continue;
    if (out && out->model != s->model) return std::nullopt;  // they disagree: nothing stated
    if (!out) out = std::move(s);
  }
  return out;
}

std::optional<StatedShape> frf_shape_from_uff(const UffFunction& f) {
  if (f.function_type == kUffTransmissibility)
    return StatedShape{FrfModel::kTransmissibility, "UFF58 function type 5 (transmissibility)"};
  const auto num = uff_motion(f.ordinate.spec_data_type);
  if (num && f.denominator.spec_data_type == kUffSpecExcitationForce)
    return StatedShape{shape_of_motion(*num),
                       "UFF58 header: ordinate " + std::string(to_string(*num)) +
                           " over excitation force"};
  if (num && f.denominator.spec_data_type == f.ordinate.spec_data_type)
    return StatedShape{FrfModel::kTransmissibility,
                       "UFF58 header: ordinate " + std::string(to_string(*num)) + " over " +
                           std::string(to_string(*num))};
  const std::string top = label_of(f.ordinate), bottom = label_of(f.denominator);
  if (!top.empty() && !bottom.empty()) {
    const auto qt = quantity_from_unit(top), qb = quantity_from_unit(bottom);
    if (qt && qb && *qt != PhysicalQuantity::kForce &&
        (*qb == PhysicalQuantity::kForce || *qb == *qt))
      return StatedShape{*qb == PhysicalQuantity::kForce ? shape_of_motion(*qt)
                                                 : FrfModel::kTransmissibility,
                         "UFF58 units labels " + in_quotes(top) + " over " + in_quotes(bottom)};
  }
  if (!top.empty())
    if (const auto m = shape_of_unit(top))
      return StatedShape{*m, "UFF58 ordinate units label " + in_quotes(top)};
  return std::nullopt;
}

}  // namespace sdofid
