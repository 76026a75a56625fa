#pragma once
// The optimiser's chute objectives: "chute:abrasive" (S3 loading chute,
// variables a0-d0) and "chute:erosive" (S4 impact chute, e0-j0).  Each
// evaluation builds the candidate design from a base design file, runs
// run_chute_case() at the study's fidelity and returns the wear over the
// steady window (objective) and the outlet mass flow (throughput), both
// scaled to the full chute width.  Options ([objective] table):
//   design   = base design file (default studies/designs/abrasive_g2.toml
//              or erosive_g2.toml, relative to the study file)
//   smooth   = smooth reference design (loading_smooth / impact_smooth)
//   fidelity = "fast" | "slice" | "full"          (default "fast")
//   metric   = "volume" | "rate"                   (default "volume")
//   sim_time_s, window_s = [b, e], stiffness_scale, slice_width_mm,
//   max_edge_mm                                    (fidelity overrides)
//   [[objective.operating]] name = "...", [operating] keys (feed_kg_s, ...)
//              a robust objective: one case per point, aggregated
//   aggregate = "mean" | "worst"                   (default "mean")
// With constraints.blockage = true each evaluation reports the "blockage"
// constraint (the blockage rule below; docs/optimize.md "Robust objectives").
#include <optional>
#include <string>

#include "studies/chute_case.hpp"

namespace bionicwear::studies {

/// Adds the chute objectives to the optimiser's registry (idempotent).
void register_chute_objectives();

/// The blockage rule's value g (> 0: blocked) and, when blocked, why.
struct BlockageCheck {
  double g = 0;
  std::optional<std::string> reason;
};
/// A chute case is blocked when
///  * its outlet carried less than (1 - tol) x `feed_kg_s` over the window
///    (the outlet and the feed in the case's units: the slice's), or
///  * it never became steady and its hold-up (particles in the chute) still
///    grows over the last quarter of the series by more than tol of its mean
///    (least-squares trend over that stretch).
/// g = the larger of (1 - tol) - outlet / feed and, unsteady, growth - tol.
BlockageCheck blockage_check(const ChuteCaseResult& r, double feed_kg_s, double tol);
/// The reason a case is blocked, or nothing when it flows.
std::optional<std::string> blockage_reason(const ChuteCaseResult& r, double feed_kg_s, double tol);
/// Relative growth of the hold-up over the last quarter of the series (at
/// least three samples; 0 with fewer): trend x span / mean particles.
double holdup_growth(const ChuteCaseResult& r);

}  // namespace bionicwear::studies
