// The lab run's pieces that run.cpp needs for --resume.
#pragma once

#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/run.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/scene.hpp"

namespace debrislab::sim::detail {

/// The lab as a scene: the flume's walls and the bin's fill as placed, before settling.
Scene lab_scene(const LabScene& lab);

/// Continues a lab run from `checkpoint` to its end: one written in its flow, or one written before its
/// release (the packed fill growing, or settling), from which the growth or the settling goes on; `scene` is
/// lab_scene(lab).
RunSummary resume_lab(const LabScene& lab, const Scene& scene, const runfile::Checkpoint& checkpoint,
                      const RunOptions& options);

}  // namespace debrislab::sim::detail
