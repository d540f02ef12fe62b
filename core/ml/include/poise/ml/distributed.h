#pragma once
// Data-parallel training (beyond the paper): the processes of one training run and how they meet, as
// torchrun and Slurm describe them. The gradients are summed over c10d's Gloo process group.
#include <memory>
#include <string>
#include <vector>

namespace poise::ml {

struct DistributedOptions {
  int worldSize = 1;  ///< processes of the run; 1 = one process, nothing distributed
  int rank = 0;       ///< this process, 0 … worldSize − 1; rank 0 writes the checkpoints, the log and the model
  std::string masterAddress = "127.0.0.1";  ///< host of rank 0, whose rendezvous store the others join
  int masterPort = 29500;
  /// the rendezvous and every collective: a process that stays silent this long (it died, the network
  /// failed) makes the others fail with a message naming it, never hang
  double timeoutSeconds = 300;
};

/// The run this process belongs to, from the environment: WORLD_SIZE and RANK (torchrun), else
/// SLURM_NTASKS and SLURM_PROCID (srun); MASTER_ADDR (default 127.0.0.1) and MASTER_PORT (default 29500).
/// Throws std::invalid_argument naming the variable, its value and what it should be.
DistributedOptions distributedFromEnvironment();

/// The processes of a run, joined (rank 0 serves the rendezvous store); collectives over c10d Gloo.
class ProcessGroup {
 public:
  /// Joins the run; throws std::runtime_error naming the address, the port and the timeout when the
  /// others do not come.
  explicit ProcessGroup(const DistributedOptions& options);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const;
  int size() const;
  /// Sums `values` element-wise over the processes, in place (every process gets the sum). Throws
  /// std::runtime_error when a process has gone.
  void sum(std::vector<double>& values);
  /// Sums a float32 buffer of `count` values in place (the gradients).
  void sum(float* values, std::size_t count);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace poise::ml
