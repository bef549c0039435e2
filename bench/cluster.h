// The paper pipeline across processes and machines (issue 20, docs/cluster.md): `mpirun -n R
// fdbench paper|eval|collect ...`. Rank 0 runs the command itself. Wherever the command reaches a
// group of independent work items (collection shards, the tuning grid, the main fits, every
// ablation's fits), it hands the items that are not finished yet to all ranks, rank 0 included,
// one at a time and largest expected cost first; each rank runs its items with its own --jobs
// threads and leaves their results where a single process would (the run's cache, a shard
// folder). Rank 0 then goes on as a single process does and finds every item finished, so the
// outputs are the single-process bytes. The run folder must be on storage every rank sees; that
// folder is the only state the ranks share.
//
// Built when CMake finds MPI (Debian's libopenmpi-dev; FDB_MPI=OFF builds without); without it,
// or when not started by mpirun, every function here is the one-process case.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fdb::bench::cluster {

// "OpenMPI 4.1.4" (the library's own version string, first line) or "" when built without MPI.
std::string MpiLibrary();

// Starts MPI when this process was launched by an MPI launcher (mpirun, srun): MPI_Init_thread
// asking for MPI_THREAD_SERIALIZED. A no-op otherwise. The destructor finalises MPI; on rank 0 it
// first tells the other ranks to stop, so that an error on rank 0 never leaves them waiting.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

int Rank();   // 0 without MPI
int Size();   // 1 without MPI
bool Active();  // Size() > 1

// One work item: what it is ("fit", "collect"), everything a rank needs to run it, a name for
// messages, and its expected seconds (for the order).
struct Item {
  std::string kind;
  nlohmann::json spec;
  std::string name;
  double expected_seconds = 0;
};

// Runs one item on this rank; throws on failure. The same function on every rank.
using Executor = std::function<void(const Item&)>;

// Rank 0: runs `items` over every rank (itself included), largest expected_seconds first, each
// rank one at a time; returns when all have finished. When an item fails, no further items are
// handed out, the others' current items finish, and fdb::Error names the failed item, its rank
// and the error. With one rank it runs the items in order here.
void RunItems(std::vector<Item> items, const Executor& execute);

// Ranks > 0: runs what rank 0 hands out until it says stop. Returns the exit code (0).
int Serve(const Executor& execute);

// Rank 0: tells every other rank to stop serving (once; the Session's destructor calls it too).
void StopWorkers();

}  // namespace fdb::bench::cluster
