// Private: the FRF route's stages that other pipeline files call.
#pragma once

#include "sdofid/pipeline/identify.hpp"

namespace sdofid::detail {

/// identify_frf with the shape given: options.model must be set (it is used as given; the
/// caller fills model_source). The band and its fallbacks as identify_frf documents.
[[nodiscard]] Expected<Identification> identify_frf_shape(const FrfRecord& frf,
                                                          const IdentifyOptions& options);

}  // namespace sdofid::detail
