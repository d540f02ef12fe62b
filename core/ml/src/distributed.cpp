#include "poise/ml/distributed.h"

#define USE_C10D_GLOO 1
#include <torch/torch.h>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdlib>
#include <stdexcept>

namespace poise::ml {
namespace {

// a variable's value, or "" when it is not set
std::string variable(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? std::string() : std::string(v);
}

long integerVariable(const char* name, const std::string& value, long min, long max, const char* what) {
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end != '\0' || v < min || v > max) {
    throw std::invalid_argument(std::string(name) + "=\"" + value + "\": expected " + what);
  }
  return v;
}

// an exception's message without c10's backtrace
std::string reason(const std::exception& e) {
  const auto* c10 = dynamic_cast<const c10::Error*>(&e);
  std::string text = c10 != nullptr ? c10->what_without_backtrace() : e.what();
  if (const auto cut = text.find("\nException raised from"); cut != std::string::npos) text.resize(cut);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text.substr(0, 300);
}

bool isLoopback(const std::string& host) { return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1"; }

}  // namespace

DistributedOptions distributedFromEnvironment() {
  DistributedOptions o;
  std::string sizeName = "WORLD_SIZE", rankName = "RANK";
  if (variable("WORLD_SIZE").empty() && !variable("SLURM_NTASKS").empty())
    sizeName = "SLURM_NTASKS", rankName = "SLURM_PROCID";
  const std::string size = variable(sizeName.c_str()), rank = variable(rankName.c_str());
  if (size.empty()) {
    throw std::invalid_argument(
        "WORLD_SIZE is not set (nor SLURM_NTASKS): start every process of the run with "
        "WORLD_SIZE, RANK, MASTER_ADDR and MASTER_PORT, as torchrun and srun do");
  }
  o.worldSize =
      static_cast<int>(integerVariable(sizeName.c_str(), size, 1, 65536, "the number of processes, 1 to 65536"));
  if (rank.empty())
    throw std::invalid_argument(rankName + " is not set: each process needs its rank, 0 to " +
                                std::to_string(o.worldSize - 1));
  o.rank = static_cast<int>(integerVariable(rankName.c_str(), rank, 0, o.worldSize - 1,
                                            ("this process's rank, 0 to " + std::to_string(o.worldSize - 1)).c_str()));
  if (!variable("MASTER_ADDR").empty()) o.masterAddress = variable("MASTER_ADDR");
  if (!variable("MASTER_PORT").empty()) {
    o.masterPort =
        static_cast<int>(integerVariable("MASTER_PORT", variable("MASTER_PORT"), 1, 65535, "a TCP port, 1 to 65535"));
  }
  return o;
}

struct ProcessGroup::Impl {
  DistributedOptions options;
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;

  std::chrono::milliseconds timeout() const {
    return std::chrono::milliseconds(static_cast<long long>(options.timeoutSeconds * 1000));
  }

  void sumTensor(at::Tensor& t) {
    std::vector<at::Tensor> tensors{t};
    try {
      group->allreduce(tensors)->wait(timeout());
    } catch (const std::exception& e) {
      throw std::runtime_error("distributed training: rank " + std::to_string(options.rank) + " of " +
                               std::to_string(options.worldSize) +
                               " lost the other processes (one stopped or the "
                               "network failed): " +
                               reason(e));
    }
  }
};

ProcessGroup::ProcessGroup(const DistributedOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  const std::string where = options.masterAddress + ":" + std::to_string(options.masterPort);
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<std::uint16_t>(options.masterPort);
    so.isServer = options.rank == 0;
    so.numWorkers = static_cast<std::size_t>(options.worldSize);
    so.waitWorkers = true;
    so.timeout = impl_->timeout();
    impl_->store = c10::make_intrusive<c10d::TCPStore>(options.masterAddress, so);
    auto go = c10d::ProcessGroupGloo::Options::create(impl_->timeout());
    // on one machine the loopback interface; elsewhere the interface of this host's name (or GLOO_SOCKET_IFNAME)
    const char* ifname = std::getenv("GLOO_SOCKET_IFNAME");
    if (ifname != nullptr && *ifname != '\0')
      go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
    else if (isLoopback(options.masterAddress))
      go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      go->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    go->threads = 1;
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, options.rank, options.worldSize, go);
  } catch (const std::exception& e) {
    throw std::runtime_error("distributed training: rank " + std::to_string(options.rank) + " could not meet the " +
                             std::to_string(options.worldSize) + " processes of the run at " + where + " within " +
                             std::to_string(static_cast<long long>(options.timeoutSeconds)) +
                             " s (is every rank "
                             "started, with the same MASTER_ADDR and MASTER_PORT, and the port free?): " +
                             reason(e));
  }
}

ProcessGroup::~ProcessGroup() = default;

int ProcessGroup::rank() const { return impl_->options.rank; }
int ProcessGroup::size() const { return impl_->options.worldSize; }

void ProcessGroup::sum(std::vector<double>& values) {
  at::Tensor t = torch::from_blob(values.data(), {static_cast<long>(values.size())}, torch::kFloat64);
  impl_->sumTensor(t);
}

void ProcessGroup::sum(float* values, std::size_t count) {
  at::Tensor t = torch::from_blob(values, {static_cast<long>(count)}, torch::kFloat32);
  impl_->sumTensor(t);
}

}  // namespace poise::ml
