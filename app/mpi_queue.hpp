// A work queue over MPI ranks, for `debrislab sweep` under mpirun or srun: rank 0 hands out task numbers to
// the other ranks as they become free (run times differ tenfold between gradations, so a fixed split would
// leave ranks idle) and collects each task's result text; the ranks above 0 do the tasks. Rank 0 waits by
// polling with short sleeps, so that it takes no core from a rank that works (Open MPI's blocking receive
// spins). Built only when CMake finds MPI (DEBRISLAB_WITH_MPI).
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace debrislab::app {

/// True when an MPI launcher started this process as one of several ranks (Open MPI's mpirun, Slurm's srun
/// through PMI or PMIx), so that `sweep` should work as a rank; always false without MPI.
bool launched_as_mpi_ranks();

/// MPI_Init on construction, MPI_Finalize on destruction.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0;
  int size_ = 1;
};

/// What a rank made of a task: its result text (empty for success), or nothing when the rank was stopped (a
/// signal) before the task was done; a stopped rank takes no more tasks.
using TaskResult = std::optional<std::string>;

/// Runs tasks 0 .. task_count - 1 over the ranks: on rank 0 returns each task's result (what `work` returned
/// for it on the rank that did it; nothing for a task a stopped rank gave back or that was never handed
/// out), on every other rank does the tasks it is handed and returns an empty list. Once `stop` holds on
/// rank 0 (the signal it received), rank 0 hands out no more tasks and waits for the tasks under way. Needs
/// at least two ranks.
std::vector<TaskResult> run_task_queue(const MpiSession& session, int task_count,
                                       const std::function<TaskResult(int task)>& work,
                                       const std::atomic<int>* stop);

}  // namespace debrislab::app
