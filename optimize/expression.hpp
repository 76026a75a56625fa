#pragma once
// `objective = "expression"`: objectives and constraints written as
// muparser expressions over the study variables, for testing the
// optimisers on functions with known answers.
//
//   [objective]
//   f1 = "x1"                                   # objectives, minimised
//   f2 = "(1 + 9*x2) * (1 - sqrt(x1 / (1 + 9*x2)))"
//   g1 = "6 - (x2 + 9*x1) <= 0"                # constraints: "A <= B" or "A >= B"
//   noise = 0.0        # Gaussian noise sigma added to every objective
//   noise_common = 0.5 # share of the noise variance common to all points of one seed
//
// Keys f1, f2, ... name the objectives (optimizer.objectives defaults to
// all of them, in numeric order); g1, g2, ... the constraints, reported as
// A - B (<= 0 holds).  `^` is the power operator.  An expression that does
// not parse, or names something that is not a study variable, is an
// InputError naming the key, the expression and the rule.  No smooth
// reference exists: the baseline is objective 0 (reduction % not reported),
// and there is no throughput.
#include <memory>

#include "optimize/evaluator.hpp"

namespace bionicwear::opt {

std::unique_ptr<Evaluator> make_expression_evaluator(const ObjectiveConfig& cfg);

}  // namespace bionicwear::opt
