#include "ball_contacts.hpp"

namespace debrislab::sim::contact {

// The stages compiled for three instruction sets, two, four and eight contacts an instruction (SSE2 of any
// x86-64, AVX2, AVX-512); the dynamic loader picks the widest this processor runs. Every lane does the
// same IEEE operations (no fused multiply-adds: -ffp-contract=off), so all three give the same bits.
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#endif
void BallContactBatch::evaluate(double dt) {
  geometry_and_normal_force(dt);
  shear(dt);
  rolling_and_moments(dt);
}

}  // namespace debrislab::sim::contact
