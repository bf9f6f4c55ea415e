#include "mpi_queue.hpp"

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#ifdef DEBRISLAB_WITH_MPI
#include <mpi.h>
#endif

#include "debrislab/sim/error.hpp"

namespace debrislab::app {

bool launched_as_mpi_ranks() {
#ifdef DEBRISLAB_WITH_MPI
  for (const char* size : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "SLURM_NTASKS"}) {
    const char* value = std::getenv(size);
    if (value != nullptr && std::atoi(value) > 1 &&
        (std::getenv("OMPI_COMM_WORLD_RANK") != nullptr || std::getenv("PMI_RANK") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr)) {
      return true;
    }
  }
#endif
  return false;
}

#ifdef DEBRISLAB_WITH_MPI

namespace {

constexpr int kResultTag = 1;  // a rank's report on its last task, asking for the next
constexpr int kTaskTag = 2;    // rank 0's answer: the next task, or -1 for none

// A report is one letter and the result's text: 'r' ready (before the first task), 'd' done, 's' stopped
// (the task was not done, the rank takes no more).
std::string report(char kind, const std::string& text = {}) {
  return kind + text;
}
}  // namespace

MpiSession::MpiSession() {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  MPI_Finalize();
}

std::vector<TaskResult> run_task_queue(const MpiSession& session, int task_count,
                                       const std::function<TaskResult(int task)>& work,
                                       const std::atomic<int>* stop) {
  if (session.size() < 2) throw RunError("the MPI task queue needs at least two ranks");
  if (session.rank() == 0) {
    std::vector<TaskResult> results(static_cast<std::size_t>(task_count));
    std::vector<int> doing(static_cast<std::size_t>(session.size()), -1);
    int next = 0, finished = 0;
    while (finished < session.size() - 1) {
      int waiting = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, kResultTag, MPI_COMM_WORLD, &waiting, &status);
      if (waiting == 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      int length = 0;
      MPI_Get_count(&status, MPI_CHAR, &length);
      std::string message(static_cast<std::size_t>(length), '\0');
      MPI_Recv(message.data(), length, MPI_CHAR, status.MPI_SOURCE, kResultTag, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      const int source = status.MPI_SOURCE;
      int& task_of_source = doing[static_cast<std::size_t>(source)];
      const char kind = message.empty() ? 'r' : message.front();
      if (task_of_source >= 0 && kind == 'd')
        results[static_cast<std::size_t>(task_of_source)] = message.substr(1);
      const bool stopping = kind == 's' || (stop != nullptr && stop->load() != 0);
      const int task = !stopping && next < task_count ? next++ : -1;
      task_of_source = task;
      if (task < 0) ++finished;
      MPI_Send(&task, 1, MPI_INT, source, kTaskTag, MPI_COMM_WORLD);
    }
    return results;
  }
  std::string message = report('r');
  for (;;) {
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, kResultTag, MPI_COMM_WORLD);
    int task = -1;
    MPI_Recv(&task, 1, MPI_INT, 0, kTaskTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (task < 0) return {};
    const TaskResult result = work(task);
    message = result ? report('d', *result) : report('s');
  }
}

#else

MpiSession::MpiSession() {}
MpiSession::~MpiSession() = default;

std::vector<TaskResult> run_task_queue(const MpiSession&, int, const std::function<TaskResult(int)>&,
                                       const std::atomic<int>*) {
  throw RunError("this debrislab was built without MPI: the sweep runs on one machine (--jobs N)");
}

#endif

}  // namespace debrislab::app
