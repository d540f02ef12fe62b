// The model file and the checkpoint header: configuration and metadata JSON, the weights' checksum and
// shapes, save and load (docs/model-files.md).
#include <fstream>

#include "model_internal.h"
#include "poise/base/diagnostics.h"
#include "poise/base/file_io.h"
#include "poise/version.h"

namespace poise::ml {
namespace internal {

nlohmann::json configJson(const ModelConfig& c) {
  nlohmann::json j = {{"denoiser", c.denoiser},
                      {"time_steps", c.timeSteps},
                      {"scene_network_points", c.sceneNetworkPoints},
                      {"object_network_points", c.objectNetworkPoints},
                      {"context", c.context},
                      {"k", c.k},
                      {"query_points", c.queryPoints},
                      {"max_context", c.maxContext},
                      {"latent", c.latent},
                      {"width", c.width},
                      {"time_embedding", c.timeEmbedding},
                      {"position_scale", c.positionScale},
                      {"seed", c.seed}};
  // only when used: files (and checkpoints) of the paper's input stay as they were
  if (c.robustnessFeatureCap > 0) j["robustness_feature_cap"] = c.robustnessFeatureCap;
  return j;
}

// a config field out of its range names the field: a damaged header must not build a giant network
void requireRange(const std::string& path, const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream v;
    v.precision(17);
    v << value;
    std::ostringstream range;
    range << lo << " to " << hi;
    throw InputError(path, "/config/" + std::string(field) + ": " + v.str() + " is out of range (" + range.str() +
                               "); the header is damaged: re-train or copy the file again");
  }
}

ModelConfig configFrom(const nlohmann::json& j, const std::string& path) {
  ModelConfig c;
  try {
    c.denoiser = j.at("denoiser").get<std::string>();
    c.timeSteps = j.at("time_steps").get<int>();
    c.sceneNetworkPoints = j.at("scene_network_points").get<int>();
    c.objectNetworkPoints = j.at("object_network_points").get<int>();
    c.context = j.at("context").get<std::string>();
    c.k = j.at("k").get<int>();
    c.queryPoints = j.at("query_points").get<int>();
    c.maxContext = j.at("max_context").get<int>();
    c.latent = j.at("latent").get<int>();
    c.width = j.at("width").get<int>();
    c.timeEmbedding = j.at("time_embedding").get<int>();
    c.positionScale = j.at("position_scale").get<double>();
    c.seed = j.at("seed").get<std::uint64_t>();
    c.robustnessFeatureCap = j.value("robustness_feature_cap", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "has an incomplete model configuration: " + jsonErrorText(e.what()));
  }
  for (const auto& [field, value, allowed] :
       {std::tuple<const char*, std::string, const char*>{"denoiser", c.denoiser, "\"unet\" or \"mlp\""},
        {"context", c.context, "\"knn\" or \"global\""}}) {
    if (std::string(allowed).find("\"" + value + "\"") == std::string::npos) {
      throw InputError(path, "/config/" + std::string(field) + ": \"" + value + "\" is not " + allowed +
                                 "; the header is damaged: re-train or copy the file again");
    }
  }
  requireRange(path, "time_steps", c.timeSteps, 1, 10000);
  requireRange(path, "scene_network_points", c.sceneNetworkPoints, 1, 1 << 16);
  requireRange(path, "object_network_points", c.objectNetworkPoints, 1, 1 << 16);
  requireRange(path, "k", c.k, 1, 1024);
  requireRange(path, "query_points", c.queryPoints, 0, 1 << 16);  // 0 = every object point
  requireRange(path, "max_context", c.maxContext, 1, 1 << 16);
  requireRange(path, "latent", c.latent, 1, 4096);
  requireRange(path, "width", c.width, 1, 2048);
  requireRange(path, "time_embedding", c.timeEmbedding, 2, 1024);
  requireRange(path, "position_scale", c.positionScale, 1e-6, 1e4);
  requireRange(path, "robustness_feature_cap", c.robustnessFeatureCap, 0, 1e9);
  return c;
}

// FNV-1a 64 over the bytes of every parameter and buffer, in registration order: the weights' identity,
// stored in the header so that a flipped byte is found on loading
std::string weightsChecksum(const Net& net) {
  std::uint64_t h = 14695981039346656037ull;
  auto mix = [&h](const Tensor& t) {
    const Tensor c = t.detach().to(torch::kCPU).contiguous();
    const auto* p = static_cast<const unsigned char*>(c.data_ptr());
    const auto n = static_cast<std::size_t>(c.numel()) * c.element_size();
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  };
  for (const auto& p : net->named_parameters()) mix(p.value());
  for (const auto& b : net->named_buffers()) mix(b.value());
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// FNV-1a 64 of the header's compact JSON (keys sorted) without this checksum itself: format, version,
// configuration, metadata and the weights' checksum
std::string headerChecksum(nlohmann::json header) {
  header.erase("header_fnv1a64");
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : header.dump()) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// every parameter's and buffer's name and shape: a loaded archive replaces tensors whatever their shape
std::vector<std::pair<std::string, std::vector<std::int64_t>>> tensorShapes(const Net& net) {
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> shapes;
  for (const auto& p : net->named_parameters()) shapes.emplace_back(p.key(), p.value().sizes().vec());
  for (const auto& b : net->named_buffers()) shapes.emplace_back(b.key(), b.value().sizes().vec());
  return shapes;
}

std::string shapeText(const std::vector<std::int64_t>& s) {
  std::string t = "[";
  for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + "]";
}

// loads the weights into net and checks them against the header's configuration and checksum
void loadWeights(Net& net, torch::serialize::InputArchive& archive, const std::string& path,
                 const std::string& checksum) {
  const auto expected = tensorShapes(net);
  try {
    net->load(archive);
  } catch (const std::exception&) {
    throw InputError(path, "weights do not match its configuration (a different network layout)");
  }
  const auto loaded = tensorShapes(net);
  for (std::size_t i = 0; i < expected.size() && i < loaded.size(); ++i) {
    if (expected[i] != loaded[i]) {
      throw InputError(path, "weights do not match its configuration: /config gives " + expected[i].first +
                                 " the shape " + shapeText(expected[i].second) + ", the file holds " +
                                 shapeText(loaded[i].second) +
                                 "; the header is damaged: re-train or copy the file again");
    }
  }
  if (checksum.empty()) return;
  const std::string actual = weightsChecksum(net);
  if (actual != checksum) {
    throw InputError(path, "weights are corrupted (checksum " + actual + ", the header says " + checksum +
                               "); re-train or copy the file again");
  }
}

nlohmann::json readHeader(torch::serialize::InputArchive& archive, const std::string& path, const std::string& key,
                          const std::string& bytes) {
  try {
    std::istringstream in(bytes);
    archive.load_from(in);
    c10::IValue value;
    if (!archive.try_read(key, value) || !value.isString()) {
      throw InputError(path, key == "poise_header"
                                 ? "is not a Poise model file (no Poise header); train one with `poise --no-gui train`"
                                 : "is not a Poise training checkpoint (no checkpoint header)");
    }
    return nlohmann::json::parse(value.toStringRef());
  } catch (const c10::Error&) {
    throw InputError(path, "is truncated or corrupted (not a readable model archive); re-train or copy it again");
  } catch (const nlohmann::json::exception&) {
    throw InputError(path, "has a corrupted header; re-train or copy it again");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception&) {  // TorchScript's reader reports some damage as other errors
    throw InputError(path, "is truncated or corrupted (not a readable model archive); re-train or copy it again");
  }
}

nlohmann::json metadataJson(const ModelMetadata& md) {
  nlohmann::json j = {{"dataset_manifest_hash", md.datasetManifestHash},
                      {"excluded_scene", md.excludedScene},
                      {"git_revision", md.gitRevision},
                      {"training_seed", md.trainingSeed},
                      {"epochs", md.epochs},
                      {"final_loss", md.finalLoss}};
  if (!md.objectName.empty()) j["object"] = md.objectName;
  return j;
}

ModelMetadata metadataFrom(const nlohmann::json& md) {
  ModelMetadata out;
  out.datasetManifestHash = md.value("dataset_manifest_hash", "");
  out.excludedScene = md.value("excluded_scene", "");
  out.objectName = md.value("object", "");
  out.gitRevision = md.value("git_revision", "");
  out.trainingSeed = md.value("training_seed", std::uint64_t{0});
  out.epochs = md.value("epochs", 0);
  out.finalLoss = md.value("final_loss", 0.0);
  return out;
}

}  // namespace internal

using namespace internal;

void DiffusionModel::save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  // float32 weights on the CPU, whatever device the model runs on
  Net cpu = impl_->net;
  if (impl_->device.is_cuda()) cpu->to(torch::kCPU);
  nlohmann::json header;
  header["format"] = "poise-diffusion-model";
  header["version"] = kModelFormatVersion;
  header["config"] = configJson(impl_->config);
  header["metadata"] = metadataJson(impl_->metadata);
  header["weights_fnv1a64"] = weightsChecksum(cpu);
  header["header_fnv1a64"] = headerChecksum(header);
  archive.write("poise_header", c10::IValue(header.dump()));
  cpu->save(archive);
  if (impl_->device.is_cuda()) cpu->to(impl_->device);
  std::ostringstream bytes;
  archive.save_to(bytes);
  writeFileAtomically(path, bytes.str());
}

DiffusionModel DiffusionModel::load(const std::string& path, bool allowUnverified) {
  torch::serialize::InputArchive archive;
  const nlohmann::json header = readHeader(archive, path, "poise_header", readFile(path));
  if (header.value("format", "") != "poise-diffusion-model") {
    throw InputError(path, "is not a Poise diffusion model (format \"" + header.value("format", "") + "\")");
  }
  const int version = header.value("version", 0);
  const bool older = version == kLegacyModelFormatVersion || version == kUnsignedHeaderFormatVersion;
  if (older && !allowUnverified) {
    throw InputError(path, "has model format version " + std::to_string(version) +
                               (version == kLegacyModelFormatVersion ? " (weights without a checksum)"
                                                                     : " (a header without a checksum)") +
                               "; convert it once with `poise --no-gui model upgrade " + path + " --out NEW.pt`");
  }
  if (version != kModelFormatVersion && !older) {
    throw InputError(path, "has model format version " + std::to_string(version) + "; this Poise reads version " +
                               std::to_string(kModelFormatVersion));
  }
  std::string checksum;
  if (version != kLegacyModelFormatVersion) {
    const auto it = header.find("weights_fnv1a64");
    if (it == header.end() || !it->is_string() || it->get<std::string>().size() != 16) {
      throw InputError(path,
                       "has no weights checksum in its header (weights_fnv1a64); re-train or copy the file again");
    }
    checksum = it->get<std::string>();
  }
  DiffusionModel model(configFrom(header.at("config"), path));
  loadWeights(model.impl_->net, archive, path, checksum);
  // last, so that a damaged configuration is named by its field above: the header as a whole
  if (version == kModelFormatVersion) {
    const auto it = header.find("header_fnv1a64");
    if (it == header.end() || !it->is_string()) {
      throw InputError(path, "has no header checksum (header_fnv1a64); re-train or copy the file again");
    }
    const std::string actual = headerChecksum(header);
    if (actual != it->get<std::string>()) {
      throw InputError(path, "has a corrupted header (checksum " + actual + ", the header says " +
                                 it->get<std::string>() +
                                 "): its configuration or metadata changed; re-train or copy the file again");
    }
  }
  model.impl_->metadata = metadataFrom(header.value("metadata", nlohmann::json::object()));
  return model;
}

DiffusionModel DiffusionModel::fromCheckpoint(const std::string& path) {
  torch::serialize::InputArchive archive;
  const nlohmann::json header = readHeader(archive, path, "poise_checkpoint", readFile(path));
  if (header.value("format", "") != kCheckpointFormat) {
    throw InputError(path, "is not a Poise training checkpoint (format \"" + header.value("format", "") + "\")");
  }
  if (!header.contains("config")) throw InputError(path, "has an incomplete model configuration: no /config");
  return DiffusionModel(configFrom(header.at("config"), path));
}

}  // namespace poise::ml
