#pragma once
// Internal: the registry table is split over several translation units;
// each appends its rows.
#include <vector>

#include "analytic/registry.hpp"

namespace bionicwear::analytic::detail {
void append_more_models(std::vector<Model>& all);  // registry_models_more.cpp
}
