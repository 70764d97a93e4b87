// Private: the free-decay status rules that need the fit and the analysed window.
#pragma once

#include <span>

#include "sdofid/fit/decay_fit.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::detail {

/// On the recommended time fit `f` over the window (t, x):
/// 1. the residuals' AR noise model (fit_ar_noise): the time fit's standard errors are scaled
///    by sqrt(S(f_d) / sigma^2), the noise power at the damped frequency over white noise of the
///    same variance (the information on f_n and zeta lies within a few bandwidths of f_d, where
///    coloured noise is about as strong as S(f_d) says); the model is reported in the time_fit
///    estimate's numbers (noise_ar_order, noise_ar1, noise_spectrum_ratio);
/// 2. residual structure: the residual variance of the window's first and last quarter differ
///    by more than kVarianceRatio and by more than kVarianceSigmas of the log ratio's std
///    sqrt(2 K (1/n1 + 1/n2)) (K: the AR model's variance inflation): model error that follows
///    the decay (a forced start, a nonlinearity) or a new event;
/// 3. a standard error under kCrlbFraction of the Cramer-Rao bound of the record (crlb.hpp);
/// then qualify(id).
void assess_decay(Identification& id, const DecayFitResult& f, std::span<const double> t,
                   std::span<const double> x);

}  // namespace sdofid::detail
