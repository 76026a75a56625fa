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
// constraint (studies/operating.hpp; docs/optimize.md "Robust objectives").
namespace bionicwear::studies {

/// Adds the chute objectives to the optimiser's registry (idempotent).
void register_chute_objectives();

}  // namespace bionicwear::studies
