// Registry rows for the sliding, erosion, indentation and thermal models.
#include "dem/wear/analytic/registry_rows.hpp"

namespace bionicwear::analytic::detail {

void append_more_models(std::vector<Model>& /*all*/) {}

}  // namespace bionicwear::analytic::detail
