// Private: real FFTs of any length through FFTW, with the plans kept in a process-wide cache.
//
// Planning costs more than a transform of the sizes used here. FFTW_ESTIMATE still searches
// its solvers: for a real transform 6-70 ms at 2^13-2^21 points on a 2 GHz core, for a complex
// one of half the length 1-8 ms. So an even length n goes through a complex FFT of n / 2 points
// and an O(n) split (both directions through the one forward plan), an odd one through FFTW's
// real transforms. Each plan is made once per process and executed with FFTW's new-array
// functions, which are safe to call from several threads on one plan. FFTW's planner itself
// is not thread-safe: planning and destroying take one lock.
#pragma once

#include <complex>
#include <cstddef>
#include <memory>

namespace sdofid::detail {

/// A length-n real FFT and its buffers: real() holds n samples, spectrum() n / 2 + 1 lines.
/// Throws std::bad_alloc when the buffers or the plan cannot be had.
class RealFft {
 public:
  explicit RealFft(std::size_t n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  [[nodiscard]] double* real() noexcept { return in_; }
  [[nodiscard]] std::complex<double>* spectrum() noexcept { return out_; }
  /// spectrum() = DFT of real(): X_k = sum_i x_i exp(-2 pi i k / n), k = 0 .. n / 2.
  void forward();
  /// real() = n times the inverse DFT of spectrum() (unnormalised); overwrites spectrum().
  void backward();

  struct Plan;  // a cached FFTW plan

 private:
  std::size_t n_;
  double* in_ = nullptr;
  std::complex<double>* out_ = nullptr;
  std::shared_ptr<Plan> forward_, backward_;
};

/// The smallest length of the form 2^a 3^b 5^c that is at least n (FFTW is fastest on those).
[[nodiscard]] std::size_t good_fft_size(std::size_t n);

}  // namespace sdofid::detail
