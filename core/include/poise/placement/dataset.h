#pragma once
// Datasets of planner placements (docs/dataset-format.md): generated in seeded work units that are each
// written atomically, so that a run can be sharded, resumed after a crash or Ctrl-C, and merged.
#include <cstdint>
#include <string>
#include <vector>

#include "poise/base/progress.h"
#include "poise/placement/planner.h"

namespace poise {

inline constexpr int kDatasetFormatVersion = 1;

struct DatasetConfig {
  std::vector<std::string> sceneFiles;
  std::string objectFile;
  int perScene = 800;
  std::uint64_t seed = 0;
  int unitSize = 50;     ///< placements per work unit (the granularity of resume and sharding)
  int maxAttempts = 10;  ///< planner runs per placement before the dataset fails
  PlannerOptions planner;
};

struct ShardSpec {
  int index = 0, count = 1;  ///< this process does the units u with u % count == index
};

struct DatasetRunSummary {
  int unitsTotal = 0, unitsDone = 0, unitsSkipped = 0;  ///< skipped: already on disk (resume)
  bool complete = false;                                ///< all units present and the merged files written
  double seconds = 0;
};

/// Generate (or resume) the dataset in `outDir`. Throws InputError for bad input (unreadable files, an
/// outDir holding a dataset with other parameters), Cancelled when progress asks to stop (finished units stay).
DatasetRunSummary generateDataset(const DatasetConfig& config, const std::string& outDir, const ShardSpec& shard,
                                  Progress& progress, int threads = 0);

/// Join shard folders into `outDir` (same parameters required) and write the merged files once complete.
DatasetRunSummary mergeDatasets(const std::vector<std::string>& partDirs, const std::string& outDir);

/// A finished dataset folder read back for training.
struct DatasetScene {
  std::string name;
  PointCloud cloud;              ///< world frame, normals, body, robustness
  std::vector<Pose> placements;  ///< X_WO, in index order
};
struct Dataset {
  std::string directory;
  std::string identity;  ///< FNV-1a-64 of config.json: what determines the content (model metadata)
  std::vector<DatasetScene> scenes;
  std::string objectName;
  PointCloud object;  ///< frame O, normals
};
/// Reads manifest.json, the clouds and placements.jsonl. Throws InputError naming the file (and line or
/// field) for a missing, incomplete or malformed folder.
Dataset readDataset(const std::string& directory);

/// FNV-1a 64-bit hash as 16 hex digits (identity of scene/object content in manifests).
std::string fnv1a64(const std::string& bytes);

}  // namespace poise
