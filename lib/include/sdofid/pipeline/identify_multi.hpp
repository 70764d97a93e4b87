// The routes of records with several channels (issue 21, items 2, 3 and 6): impact tests
// (a force pulse and its responses) and several responses of one structure.
#pragma once

#include <span>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"
#include "sdofid/pipeline/classify.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid {

/// Several responses of one structure (RecordPlan::responses of a kMultiResponse record, or the
/// responses of an impact after the hit): each channel identified on its own as a free decay
/// (Identification::channels, with its role, quantity and modes), then the joint fit
/// (fit_joint_decay: f_n and zeta of every mode shared, each channel with its own amplitudes,
/// offset, drift and noise level) as the top-level estimate "joint_time_fit", its modes in
/// Identification::modes. Channels whose estimates differ by more than 3 combined standard
/// errors are named in a warning. A channel that cannot be identified is left out with a
/// warning; when none can, the first channel's error.
[[nodiscard]] Expected<Identification> identify_responses(const TimeRecord& record,
                                                          const RecordPlan& plan,
                                                          const IdentifyOptions& options = {});

/// Impact test (kind "impact"): the hammer pulse in the force channel (find_pulse), then
/// - the free decay of the response(s) after the pulse and its guard, fitted in the time domain
///   (identify_free_decay, or identify_responses for several);
/// - H1 of the hit (estimate_frf over the whole record) with the force window on the force and,
///   when the response has not decayed to 1 % by the record's end, the exponential window on
///   both channels, fitted by identify_frf with the shape of the response quantity (receptance,
///   mobility, accelerance; receptance when unknown), the window's damping removed exactly
///   (remove_window_damping) as the estimate "impact_frf_fit";
/// and recommends the one with the smaller relative standard errors.
[[nodiscard]] Expected<Identification> identify_impact(const TimeRecord& record,
                                                       const RecordPlan& plan,
                                                       const IdentifyOptions& options = {});

/// Several FRFs of one structure (the FRF columns of a table, the dataset-58 blocks of a
/// universal file; issue 21, item 5): each identified on its own (identify_frf, its shape from
/// the file; the FRFs whose shape nothing states take the one of least BIC summed over them) as
/// Identification::channels (name, shape, quantity where the shape says it), then the global fit
/// (fit_joint_frf over each FRF's own band: f_n and zeta shared, each FRF its own residue and
/// residual terms, weighted by its own noise level) as the top-level estimate "joint_frf_fit",
/// its modes (with every FRF's residue) in Identification::modes. Pairs of FRFs whose own poles
/// differ by more than 3 combined standard errors are named in a warning; when the FRFs' own
/// poles are inconsistent with the shared one (chi^2 beyond its 0.999 quantile) the joint std is
/// widened by sqrt(chi^2 / dof) and the result is suspect (Suspicion::kChannelsDisagree). An FRF
/// that cannot be identified is left out with a warning; when none can, the first one's error.
[[nodiscard]] Expected<Identification> identify_frfs(std::span<const FrfRecord> frfs,
                                                     const IdentifyOptions& options = {});

/// The believed roles of every channel of `plan` (Identification::columns).
[[nodiscard]] std::vector<ColumnBelief> column_beliefs(const RecordPlan& plan);

}  // namespace sdofid
