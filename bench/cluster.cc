#include "bench/cluster.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

#include "core/error.h"

#ifdef FDB_HAVE_MPI
// the C API only: no C++ bindings (deprecated, and a separate library)
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace fdb::bench::cluster {

using nlohmann::json;

namespace {

int g_rank = 0, g_size = 1;
bool g_started = false, g_stopped = false;

// fault injection for the tests (scripts/mpi_check.sh): under MPI, an item whose name contains
// FDB_FAULT_ITEM fails on whichever rank runs it
[[maybe_unused]] void Run(const Executor& execute, const Item& item) {
  if (const char* f = std::getenv("FDB_FAULT_ITEM"); f && *f && item.name.find(f) != std::string::npos)
    throw Error("fault injected by FDB_FAULT_ITEM");
  execute(item);
}

void RunInOrder(std::vector<Item>& items, const Executor& execute) {
  for (const Item& it : items) {
    try {
      execute(it);
    } catch (const std::exception& e) {
      throw Error("work item " + it.name + " failed on rank 0: " + e.what());
    }
  }
}

#ifdef FDB_HAVE_MPI
constexpr int kItemTag = 1, kResultTag = 2, kStopTag = 3;
// an idle rank looks for a message this often: items take seconds, and a blocking MPI receive
// would spin a core that the ranks' own threads need
constexpr auto kPoll = std::chrono::milliseconds(2);

bool LaunchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

void SendText(const std::string& s, int to, int tag) {
  MPI_Send(s.data(), int(s.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

// Waits (polling) for a message from `from` (or any rank) with `tag` (or any tag); returns its
// text and fills the source and tag.
std::string ReceiveText(int from, int tag, int& source, int& got_tag) {
  MPI_Status st;
  for (int flag = 0;;) {
    MPI_Iprobe(from, tag, MPI_COMM_WORLD, &flag, &st);
    if (flag) break;
    std::this_thread::sleep_for(kPoll);
  }
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(size_t(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  source = st.MPI_SOURCE;
  got_tag = st.MPI_TAG;
  return s;
}
#endif

}  // namespace

std::string MpiLibrary() {
#ifdef FDB_HAVE_MPI
  char v[MPI_MAX_LIBRARY_VERSION_STRING];
  int n = 0;
  MPI_Get_library_version(v, &n);
  std::string s(v, size_t(std::max(0, n)));
  s = s.substr(0, s.find_first_of("\n,"));
  return s.empty() ? "MPI" : s;
#else
  return "";
#endif
}

Session::Session(int& argc, char**& argv) {
#ifdef FDB_HAVE_MPI
  if (!LaunchedByMpi()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  g_started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  if (provided < MPI_THREAD_SERIALIZED && g_size > 1) {
    // rank 0 runs items while a second thread answers the other ranks
    if (g_rank == 0)
      std::fprintf(stderr, "fdbench: the MPI library offers no MPI_THREAD_SERIALIZED; running on one rank\n");
    MPI_Finalize();
    std::exit(g_rank == 0 ? 1 : 0);
  }
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
#ifdef FDB_HAVE_MPI
  if (!g_started) return;
  StopWorkers();
  MPI_Finalize();
#endif
}

int Rank() { return g_rank; }
int Size() { return g_size; }
bool Active() { return g_size > 1; }

void StopWorkers() {
#ifdef FDB_HAVE_MPI
  if (!g_started || g_rank != 0 || g_stopped) return;
  g_stopped = true;
  for (int r = 1; r < g_size; ++r) SendText("", r, kStopTag);
#endif
}

void RunItems(std::vector<Item> items, const Executor& execute) {
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.expected_seconds > b.expected_seconds; });
  if (!Active() || items.empty()) return RunInOrder(items, execute);
#ifdef FDB_HAVE_MPI
  if (g_rank != 0) throw Error("cluster::RunItems called on rank " + std::to_string(g_rank));
  std::mutex mu;
  size_t next = 0;
  std::string failure;  // the first failure, with item and rank
  auto take = [&](size_t& i) {
    std::lock_guard<std::mutex> lock(mu);
    if (!failure.empty() || next >= items.size()) return false;
    i = next++;
    return true;
  };
  auto fail = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(mu);
    if (failure.empty()) failure = what;
  };
  // the other ranks' items: only this thread calls MPI while the items run
  std::thread coordinator([&] {
    auto send = [&](size_t i, int to) {
      SendText(json{{"i", i}, {"kind", items[i].kind}, {"name", items[i].name}, {"spec", items[i].spec}}.dump(), to,
               kItemTag);
    };
    int outstanding = 0;
    for (int r = 1; r < g_size; ++r) {
      size_t i = 0;
      if (!take(i)) break;
      send(i, r);
      ++outstanding;
    }
    while (outstanding > 0) {
      int source = 0, tag = 0;
      const std::string text = ReceiveText(MPI_ANY_SOURCE, kResultTag, source, tag);
      --outstanding;
      try {
        const json r = json::parse(text);
        if (!r.at("ok").get<bool>())
          fail("work item " + items[r.at("i").get<size_t>()].name + " failed on rank " + std::to_string(source) + ": " +
               r.at("error").get<std::string>());
      } catch (const json::exception& e) {
        fail("rank " + std::to_string(source) + " sent an unreadable result: " + e.what());
      }
      size_t i = 0;
      if (take(i)) {
        send(i, source);
        ++outstanding;
      }
    }
  });
  for (size_t i = 0; take(i);) {
    try {
      Run(execute, items[i]);
    } catch (const std::exception& e) {
      fail("work item " + items[i].name + " failed on rank 0: " + e.what());
    }
  }
  coordinator.join();
  if (!failure.empty()) throw Error(failure);
#endif
}

int Serve(const Executor& execute) {
#ifdef FDB_HAVE_MPI
  if (!g_started || g_rank == 0) return 0;
  for (;;) {
    int source = 0, tag = 0;
    const std::string text = ReceiveText(0, MPI_ANY_TAG, source, tag);
    if (tag == kStopTag) return 0;
    if (tag != kItemTag) continue;
    json result;
    try {
      const json m = json::parse(text);
      result["i"] = m.at("i");
      Run(execute, Item{m.at("kind").get<std::string>(), m.at("spec"), m.at("name").get<std::string>(), 0});
      result["ok"] = true;
    } catch (const std::exception& e) {
      result["ok"] = false;
      result["error"] = e.what();
    }
    SendText(result.dump(), 0, kResultTag);
  }
#else
  (void)execute;
  return 0;
#endif
}

}  // namespace fdb::bench::cluster
