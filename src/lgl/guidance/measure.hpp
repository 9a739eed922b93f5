// The S-L-T-V measure of guidance areas and their intersections, for the consistency utility U_cons.
#pragma once

#include "lgl/guidance/area.hpp"

namespace lgl::guidance {

/// mu(a ∩ b): the 4-D volume of the intersection in (s, l, absolute time, v) [m * m * s * m/s].
///   mu = |L_a ∩ L_b| * ∫_v ∫_T |S_a(T - t0_a, v) ∩ S_b(T - t0_b, v)| dT dv
/// over the common time window (absolute T) and the common speed range. For each speed node the
/// time integral is exact (the overlap length is piecewise linear in T; it is integrated between
/// the breakpoints of the lower and upper envelopes); the speed integral is the trapezoid rule on the
/// nodes of for_each_speed_node (the finer of the two measure_dv). 0 when the lanes' bands are disjoint
/// (different target lanes) or the windows do not overlap. Symmetric in a and b.
double measure(const GuidanceArea& a, const GuidanceArea& b);

/// mu(a) = measure(a, a).
double measure(const GuidanceArea& a);

}  // namespace lgl::guidance
