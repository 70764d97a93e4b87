// What an FRF is, as a file states it: the shape (THEORY.md section 4) from column names and
// units, or from a UFF58 header.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "sdofid/model/oscillator.hpp"

namespace sdofid {

struct UffFunction;

/// A measured physical quantity, as a channel's name or unit states it.
enum class PhysicalQuantity { kDisplacement, kVelocity, kAcceleration, kForce };

/// "displacement", "velocity", "acceleration", "force".
[[nodiscard]] std::string_view to_string(PhysicalQuantity quantity) noexcept;

/// The quantity a unit measures: m, cm, mm, um (also µm, μm), nm, in, mil -> displacement;
/// m/s, cm/s, mm/s, um/s, in/s, ips -> velocity; m/s^2 (also m/s², m/s2, m/s**2, m s^-2), mm/s^2,
/// in/s^2, g -> acceleration; N, kN, lbf, lb -> force. Case and blanks are ignored, enclosing
/// parentheses or brackets too. Anything else: nullopt.
[[nodiscard]] std::optional<PhysicalQuantity> quantity_from_unit(std::string_view unit) noexcept;

/// An FRF shape a file states, and what states it (for the report).
struct StatedShape {
  FrfModel model = FrfModel::kReceptance;
  std::string evidence;  ///< e.g. "column name 'accelerance_re'", "unit '(m/s^2)/N'"
};

/// The shape one column header of an FRF table states (THEORY.md section 4, Table 1):
/// - a word of the name: "receptance", "compliance" -> receptance; "mobility" -> mobility;
///   "accelerance", "inertance" -> accelerance; "transmissibility" -> transmissibility;
/// - else its unit (the last bracketed or parenthesised part, or the whole header): a motion
///   over a force ("m/N", "(m/s)/N", "[(m/s^2)/N]", "g/N", "mm/s/N") -> receptance, mobility or
///   accelerance by the motion (quantity_from_unit); a motion over the same kind of motion
///   ("g/g", "(m/s^2)/(m/s^2)", "m/m") -> transmissibility.
/// nullopt when it says nothing ("H1_re", "magnitude", "phase [deg]", "|H| [dB]").
[[nodiscard]] std::optional<StatedShape> frf_shape_from_header(std::string_view header);

/// The shape the headers of one FRF's columns state: the first that states one; nullopt when
/// none does or when two state different shapes.
[[nodiscard]] std::optional<StatedShape> frf_shape_from_headers(
    std::span<const std::string> headers);

/// The shape a dataset-58 block's header states: function type 5 -> transmissibility; else the
/// ordinate (record 9) over the denominator (record 10): specific data types 8, 11, 12
/// (displacement, velocity, acceleration) over 13 (excitation force) -> receptance, mobility,
/// accelerance, the same motion type over itself -> transmissibility; else their units labels
/// as in frf_shape_from_header (an ordinate label "m/s^2/N" alone also states it).
[[nodiscard]] std::optional<StatedShape> frf_shape_from_uff(const UffFunction& function);

}  // namespace sdofid
