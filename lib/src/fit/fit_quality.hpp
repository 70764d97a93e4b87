// Private: the recommended fit's quality, as Identification::fit reports it.
#pragma once

#include "sdofid/pipeline/identify.hpp"

namespace sdofid::detail {

/// The FitQuality of a fit result (DecayFitResult, FrfFitResult: the same field names).
template <class FitResult>
FitQuality fit_quality(const FitResult& r) {
  FitQuality q;
  q.converged = r.converged;
  q.termination = r.termination;
  q.iterations = r.iterations;
  q.residuals = r.residuals;
  q.parameters = r.parameters;
  q.r_squared = r.r_squared;
  q.nrmse = r.nrmse;
  q.residual_rms = r.residual_rms;
  if constexpr (requires { r.weighted_cost; }) q.weighted_cost = r.weighted_cost;
  return q;
}

}  // namespace sdofid::detail
