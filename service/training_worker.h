#pragma once
// A training process: one job of the trainer (trainer/model_update.h) run in a process of its own,
// `drcmpc-service --training-worker-fd N --store S --parent-pid P`, started by the service for each
// job.
//
// Why a process: the trainer generates data in forked workers and must be called from a
// single-threaded process (io/process_pool.h: fork copies only the calling thread), which the
// service is not; and a job that is cancelled or crashes must not take the service with it. The
// store's publish is atomic, so killing this process at any point leaves the previous active
// version in place.
//
// Protocol (JSON frames of service/worker_protocol.h on fd):
//   service -> worker: {"kind": "train", "name", "config", "base_dir"}
//                    | {"kind": "update", "name", "records"}
//   worker -> service: {"progress": f, "stage": s} ... then {"version": v} | {"error", "field"}
#include <string>

namespace drcmpc::service {

// parent_pid: the service; the worker exits at once if that is not its parent any more.
int runTrainingWorker(int fd, const std::string& store_root, int parent_pid);

}  // namespace drcmpc::service
