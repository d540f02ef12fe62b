#pragma once
// PLY (binary little-endian or ASCII) and PCD (binary or ASCII) files with normals, body id and scalar
// fields, readable by PCL, Open3D and MeshLab. Layout documented in docs/point-cloud-format.md.
#include <string>

#include "poise/cloud/point_cloud.h"

namespace poise {

enum class CloudEncoding { Binary, Ascii };

/// Writes atomically; throws InputError naming the path on failure.
void writePly(const PointCloud& cloud, const std::string& path, CloudEncoding encoding = CloudEncoding::Binary);
void writePcd(const PointCloud& cloud, const std::string& path, CloudEncoding encoding = CloudEncoding::Binary);
/// Chooses PLY or PCD from the extension (.ply / .pcd); throws InputError for any other.
void writeCloud(const PointCloud& cloud, const std::string& path, CloudEncoding encoding = CloudEncoding::Binary);

/// Reads x, y, z (required), nx, ny, nz / normal_x… (optional), body (optional) and every other
/// numeric vertex property as a scalar field. Throws InputError with file and reason.
PointCloud readPly(const std::string& path);
PointCloud readPcd(const std::string& path);
PointCloud readCloud(const std::string& path);

}  // namespace poise
