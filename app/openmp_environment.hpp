// How debrislab's OpenMP threads wait at a barrier.
//
// libgomp's default is to spin 300,000 times at a barrier before sleeping. A DEM step has several barriers,
// so with more busy threads than cores (a second run beside the first, a render, a compile, two MPI ranks on
// one node) the spinning threads take the cores from the threads that have work, and each run becomes tens
// of times slower. debrislab therefore spins only default_spin_count times before a waiting thread sleeps
// (GOMP_SPINCOUNT), unless the user set OMP_WAIT_POLICY or GOMP_SPINCOUNT. Measured on 2 cores
// (bench/README.md, "Runs side by side"): alone as fast as libgomp's default, two runs at once about 2x one
// run instead of about 30x; a passive policy (no spin at all) costs a run alone about 12%.
//
// libgomp reads its environment once, when it is loaded, before main(); and a setenv() made even earlier
// (from .preinit_array) is undone when libc's own initialiser sets environ again. So the choice takes effect
// by executing the program once more with the variable set (/proc/self/exe, the same arguments).
#pragma once

namespace debrislab::app {

inline constexpr const char* default_spin_count = "300";

/// Call first in main(). When neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT is set, sets GOMP_SPINCOUNT to
/// default_spin_count and executes the program again (it does not return then); otherwise returns at once.
void adopt_wait_policy(char** argv);

/// How OpenMP's threads wait and who chose it, for the run summary: "spin 300, then sleep (debrislab's
/// default)", "OMP_WAIT_POLICY=active", ...
const char* wait_policy_description();

}  // namespace debrislab::app
