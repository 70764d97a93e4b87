#include "fft.hpp"

#include <fftw3.h>

#include <algorithm>
#include <list>
#include <mutex>
#include <new>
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
  ~Plan() {
    std::lock_guard<std::mutex> lock(planner_mutex());
    fftw_destroy_plan(plan);
  }
};

namespace {

// The most recently used plans, up to 2^21 points in all: enough for every length one
// identification uses, while a batch of records of many lengths does not grow it without
// bound (a plan holds its twiddle factors: 10 MB for a forward 2^20, the backward one of the
// same length sharing most of them). Longer transforms are planned for their own use.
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
      p = d == Direction::kForward
              ? fftw_plan_dft_r2c_1d(static_cast<int>(n), real, lines, FFTW_ESTIMATE)
              : fftw_plan_dft_c2r_1d(static_cast<int>(n), lines, real, FFTW_ESTIMATE);
    }
    fftw_free(real);
    fftw_free(lines);
    if (p == nullptr) throw std::bad_alloc();
    auto plan = std::shared_ptr<RealFft::Plan>(new RealFft::Plan{p});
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

void RealFft::forward() {
  fftw_execute_dft_r2c(forward_->plan, in_, reinterpret_cast<fftw_complex*>(out_));
}

void RealFft::backward() {
  if (!backward_) backward_ = plan_cache().get(n_, Direction::kBackward);
  fftw_execute_dft_c2r(backward_->plan, reinterpret_cast<fftw_complex*>(out_), in_);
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
