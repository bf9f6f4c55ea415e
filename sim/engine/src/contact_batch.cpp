#include "contact_batch.hpp"

namespace debrislab::sim::contact {

// The stages compiled for three instruction sets, two, four and eight contacts an instruction (SSE2 of any
// x86-64, AVX2, AVX-512); the dynamic loader picks the widest this processor runs. `flatten` puts every
// stage into each clone (a stage left out of line would run as SSE2 in all three). Every lane does the
// same IEEE operations (no fused multiply-adds: -ffp-contract=off), so all three give the same bits.
#if defined(__x86_64__) && defined(__GNUC__)
#define DEBRISLAB_CONTACT_CLONES \
  __attribute__((flatten, target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define DEBRISLAB_CONTACT_CLONES
#endif

DEBRISLAB_CONTACT_CLONES void BallContactBatch::evaluate(double dt) {
  frame_and_normal_force(dt);
  shear(dt);
  rolling(dt);
  moments();
}

DEBRISLAB_CONTACT_CLONES void WallContactBatch::evaluate(double dt) {
  frame_and_normal_force(dt);
  shear(dt);
  rolling(dt);
  moments();
}

}  // namespace debrislab::sim::contact
