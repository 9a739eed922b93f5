// Checks a reasoning result against the brute-force oracle (shared by the differential and reuse tests).
#pragma once

#include <vector>

#include "lgl/reasoning/reasoner.hpp"
#include "oracle.hpp"

namespace testutil {

/// Sum of the utilities of the preferences whose bit is set in `mask`.
int utility_of_mask(const std::vector<lgl::htsl::Preference>& prefs, unsigned mask);

/// GoogleTest expectations: the status, the candidate set, each candidate's minimal length and best
/// utility equal the oracle's; every witness is legal and safe (oracle), reaches the goal exactly at its end
/// (htsl evaluator), earns the reported preference utility (oracle and htsl evaluator), has consistent
/// u_effi / utility, names the snapshot's cars, and is a shortest among the equally good scenarios, and
/// (`witness_order`, for a Reasoner with fixed_witness_order) the first of those in the documented order
/// (oracle::first_witnesses).
void expect_matches_oracle(const oracle::Problem& p, const lgl::reasoning::ReasoningResult& res, double w1, double w2,
                           bool witness_order = true);

}  // namespace testutil
