#pragma once
// Warm starts of a design evaluation from another design's steady stream:
// the smooth chute's particles at the end of its window, laid onto the new
// design's slice and wall.  Two steps, each a pure function of the state:
//  - a periodic slice of one width re-laid onto another (the slice width
//    follows the texture period): copies of the slice side by side across
//    the periodic axis, cut to the new width, minus the particles the cut
//    makes overlap their neighbours across the new periodic boundary;
//  - the particles that the new wall (a texture standing where the smooth
//    bottom was) overlaps by more than a fraction of their radius, or that
//    lie behind it, removed.
// The stream then re-settles on the new wall before the window
// (studies/chute_case.hpp, WarmStart).
#include <cstddef>
#include <vector>

#include "mesher/wall_mesh.hpp"
#include "studies/chute_case.hpp"

namespace bionicwear::studies {

/// `ps` from a periodic slice [-from/2, from/2) along y onto [-to/2, to/2):
/// tiled copies shifted by multiples of `from`, those with y in the new
/// slice kept; then, of two particles overlapping across the new boundary
/// by more than `max_overlap_fraction` of the smaller radius, the later one
/// dropped (counted in `*dropped` when given).  from == to returns `ps`
/// unchanged.
/// @pre from > 0, to > 0, every y in [-from/2, from/2].
std::vector<CaseParticle> relay_periodic_slice(const std::vector<CaseParticle>& ps, double from, double to,
                                               double max_overlap_fraction, std::size_t* dropped = nullptr);

/// Removes from `ps` the particles that `wall` overlaps by more than
/// `max_overlap_fraction` x their radius and, in a slice, those whose centre
/// lies behind the wall within `max_reach` of it (inside a texture element:
/// on the other side than most of the particles near the wall); returns how
/// many it removed.  period > 0: a slice periodic along y on
/// [-period/2, period/2) (particles near its edges meet the wall's far side
/// too); 0: the full width (overlaps only: its side walls face their own way).
std::size_t drop_wall_overlaps(std::vector<CaseParticle>& ps, const mesher::WallMesh& wall,
                               double max_overlap_fraction, double max_reach, double period);

}  // namespace bionicwear::studies
