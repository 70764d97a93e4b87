#include "dsp/fft.hpp"

#include <fftw3.h>

#include <algorithm>
#include <list>
#include <mutex>
#include <new>
#include <numbers>
#include <utility>
#include <vector>

namespace sdofid::detail {

namespace {

std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

enum class Direction { kForward, kBackward };

}  // namespace

struct RealFft::Plan {
  fftw_plan plan = nullptr;
  // Even n: `plan` is a complex FFT of n / 2 points, and twiddle[k] = exp(-2 pi i k / n),
  // k = 0 .. n / 4, for the split into the real transform. Odd n: an r2c or c2r plan.
  std::vector<std::complex<double>> twiddle;
  [[nodiscard]] bool half_length() const noexcept { return !twiddle.empty(); }
  ~Plan() {
    std::lock_guard<std::mutex> lock(planner_mutex());
    fftw_destroy_plan(plan);
  }
};

namespace {

// exp(-2 pi i k / n) for k = 0 .. n / 4, each the product of two directly computed factors
// (k = j b + l: one of about sqrt(n) coarse and one of b fine angles), so the error stays
// within a few ulp at a cost of about sqrt(n) sines and cosines instead of n.
std::vector<std::complex<double>> half_twiddles(std::size_t n) {
  const std::size_t count = n / 4 + 1;
  std::size_t b = 1;
  while (b * b < count) b <<= 1;
  const double step = -2.0 * std::numbers::pi / static_cast<double>(n);
  std::vector<std::complex<double>> fine(b);
  for (std::size_t l = 0; l < b; ++l) fine[l] = std::polar(1.0, step * static_cast<double>(l));
  std::vector<std::complex<double>> w(count);
  for (std::size_t j = 0; j * b < count; ++j) {
    const std::complex<double> coarse = std::polar(1.0, step * static_cast<double>(j * b));
    for (std::size_t l = 0; l < b && j * b + l < count; ++l) w[j * b + l] = coarse * fine[l];
  }
  return w;
}

// The most recently used plans, up to 2^21 points in all: enough for every length one
// identification uses, while a batch of records of many lengths does not grow it without
// bound (a plan holds its twiddle factors, several MB for 2^20 points; an even length has one
// plan for both directions). Longer transforms are planned for their own use.
class PlanCache {
 public:
  std::shared_ptr<RealFft::Plan> get(std::size_t n, Direction d) {
    std::vector<std::shared_ptr<RealFft::Plan>> evicted;  // destroyed after the lock is given up
    std::lock_guard<std::mutex> lock(planner_mutex());
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->n == n && it->direction == d) {
        entries_.splice(entries_.begin(), entries_, it);
        return entries_.front().plan;
      }
    }
    // FFTW_ESTIMATE plans without touching the arrays; the new-array execute functions need
    // only the same alignment, which fftw_alloc_* always gives.
    double* real = fftw_alloc_real(n);
    fftw_complex* lines = fftw_alloc_complex(n / 2 + 1);
    fftw_plan p = nullptr;
    if (real != nullptr && lines != nullptr) {
      if (n % 2 == 0) {
        p = fftw_plan_dft_1d(static_cast<int>(n / 2), reinterpret_cast<fftw_complex*>(real), lines,
                             FFTW_FORWARD, FFTW_ESTIMATE);
      } else {
        p = d == Direction::kForward
                ? fftw_plan_dft_r2c_1d(static_cast<int>(n), real, lines, FFTW_ESTIMATE)
                : fftw_plan_dft_c2r_1d(static_cast<int>(n), lines, real, FFTW_ESTIMATE);
      }
    }
    fftw_free(real);
    fftw_free(lines);
    if (p == nullptr) throw std::bad_alloc();
    auto plan = std::shared_ptr<RealFft::Plan>(new RealFft::Plan{p, {}});
    if (n % 2 == 0) plan->twiddle = half_twiddles(n);
    if (n > kMaxCachedLength) return plan;  // planned for this transform alone
    entries_.push_front({n, d, plan});
    total_ += n;
    while (total_ > kMaxTotalLength && entries_.size() > 1) {
      total_ -= entries_.back().n;
      evicted.push_back(std::move(entries_.back().plan));
      entries_.pop_back();
    }
    return plan;  // the lock is given up before `evicted` destroys what it holds
  }

 private:
  static constexpr std::size_t kMaxCachedLength = std::size_t{1} << 20;
  static constexpr std::size_t kMaxTotalLength = std::size_t{1} << 21;
  struct Entry {
    std::size_t n;
    Direction direction;
    std::shared_ptr<RealFft::Plan> plan;
  };
  std::list<Entry> entries_;
  std::size_t total_ = 0;
};

PlanCache& plan_cache() {
  planner_mutex();  // constructed first, so destroyed after the cache (whose plans lock it)
  static PlanCache cache;
  return cache;
}

}  // namespace

RealFft::RealFft(std::size_t n) : n_(n) {
  in_ = fftw_alloc_real(n);
  out_ = reinterpret_cast<std::complex<double>*>(fftw_alloc_complex(n / 2 + 1));
  if (in_ == nullptr || out_ == nullptr) {
    fftw_free(in_);
    fftw_free(out_);
    throw std::bad_alloc();
  }
  try {
    forward_ = plan_cache().get(n, Direction::kForward);
  } catch (...) {
    fftw_free(in_);
    fftw_free(out_);
    throw;
  }
}

RealFft::~RealFft() {
  fftw_free(in_);
  fftw_free(out_);
}

// Even n = 2m goes through a complex FFT of m points, which FFTW plans several times faster
// than a real one (1-8 ms against 6-70 ms for 2^13-2^21 points here): z_j = x_2j + i x_2j+1
// has Z_k = E_k + i O_k, the DFTs of the even and the odd samples, and with w_k = exp(-2 pi i
// k / n), X_k = E_k + w_k O_k and X_(m-k) = conj(E_k - w_k O_k), where E_k = (Z_k +
// conj(Z_(m-k))) / 2 and O_k = (Z_k - conj(Z_(m-k))) / 2i.
void RealFft::forward() {
  if (!forward_->half_length()) {
    fftw_execute_dft_r2c(forward_->plan, in_, reinterpret_cast<fftw_complex*>(out_));
    return;
  }
  const std::size_t m = n_ / 2;
  std::complex<double>* X = out_;
  fftw_execute_dft(forward_->plan, reinterpret_cast<fftw_complex*>(in_),
                   reinterpret_cast<fftw_complex*>(X));
  const std::complex<double>* w = forward_->twiddle.data();
  const std::complex<double> z0 = X[0];
  X[0] = {z0.real() + z0.imag(), 0.0};
  X[m] = {z0.real() - z0.imag(), 0.0};
  for (std::size_t k = 1; 2 * k <= m; ++k) {
    const std::complex<double> a = X[k], b = std::conj(X[m - k]);
    const std::complex<double> e = 0.5 * (a + b);
    const std::complex<double> wo =
        w[k] * std::complex<double>(0.5 * (a - b).imag(), -0.5 * (a - b).real());
    X[k] = e + wo;
    if (m - k != k) X[m - k] = std::conj(e - wo);
  }
}

// The inverse of forward(): 2 Z_k = (X_k + conj(X_(m-k))) + i conj(w_k) (X_k - conj(X_(m-k))),
// then z = m times the inverse DFT of Z, done as conj(DFT(conj(Z))) with the one plan.
void RealFft::backward() {
  if (backward_ == nullptr && !forward_->half_length()) {
    backward_ = plan_cache().get(n_, Direction::kBackward);
  }
  if (backward_ != nullptr) {
    fftw_execute_dft_c2r(backward_->plan, reinterpret_cast<fftw_complex*>(out_), in_);
    return;
  }
  const std::size_t m = n_ / 2;
  std::complex<double>* Z = out_;
  const std::complex<double>* w = forward_->twiddle.data();
  // As FFTW's c2r does, the imaginary parts of X_0 and X_m are ignored.
  const double x0 = Z[0].real(), xm = Z[m].real();
  Z[0] = std::conj(std::complex<double>(x0 + xm, x0 - xm));
  for (std::size_t k = 1; 2 * k <= m; ++k) {
    const std::complex<double> a = Z[k], b = std::conj(Z[m - k]);
    const std::complex<double> s = a + b;
    const std::complex<double> d = std::conj(w[k]) * (a - b);
    const std::complex<double> t(-d.imag(), d.real());  // i conj(w_k) (a - b)
    Z[k] = std::conj(s + t);
    if (m - k != k) Z[m - k] = s - t;  // conj(conj(s - t))
  }
  fftw_execute_dft(forward_->plan, reinterpret_cast<fftw_complex*>(Z),
                   reinterpret_cast<fftw_complex*>(in_));
  for (std::size_t j = 1; j < n_; j += 2) in_[j] = -in_[j];
}

std::size_t good_fft_size(std::size_t n) {
  std::size_t best = 1;
  while (best < n) best <<= 1;
  for (std::size_t p3 = 1; p3 < best; p3 *= 3) {
    for (std::size_t p5 = p3; p5 < best; p5 *= 5) {
      std::size_t m = p5;
      while (m < n) m <<= 1;
      best = std::min(best, m);
    }
  }
  return best;
}

}  // namespace sdofid::detail
