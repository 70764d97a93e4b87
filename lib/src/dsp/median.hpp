// Private: the median of a sample, exact, in about one pass over a large sample.
#pragma once

#include <span>

namespace sdofid::detail {

/// The upper median of v: element n / 2 of the sorted values (NaN if v is empty). Exact: a
/// sorted sample of about a thousand evenly spaced elements brackets it, and only the elements
/// inside the bracket are ranked; when the bracket misses, nth_element over all of v.
[[nodiscard]] double median(std::span<const double> v);

}  // namespace sdofid::detail
