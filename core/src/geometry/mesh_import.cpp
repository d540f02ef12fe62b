#include "poise/mesh_import.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <filesystem>
#include <map>
#include <sstream>
#include <vector>

#include "poise/convex_hull.h"
#include "poise/limits.h"

namespace poise {
namespace {

Eigen::Matrix4d toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

std::string number(float v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
  return buf;
}

struct VertexKey {
  double x, y, z;
  bool operator<(const VertexKey& o) const {
    if (x != o.x) return x < o.x;
    if (y != o.y) return y < o.y;
    return z < o.z;
  }
};

// collect the triangles of every mesh under `node`, welding identical positions across meshes, and each
// mesh's vertices on their own (the first non-finite vertex goes to `bad`, as text: NaN breaks the weld's
// ordering, and the hull then dropped or merged vertices silently)
void collect(const aiScene* scene, const aiNode* node, const Eigen::Matrix4d& parent, MeshImport& out,
             std::map<VertexKey, int>& weld, std::string& bad) {
  const Eigen::Matrix4d X = parent * toEigen(node->mTransformation);
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    std::vector<int> index(mesh->mNumVertices);
    std::vector<Eigen::Vector3d>& own = out.meshVertices.emplace_back();
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& a = mesh->mVertices[v];
      if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(a.z)) {
        if (bad.empty()) {
          bad = "(" + number(a.x) + ", " + number(a.y) + ", " + number(a.z) + ")";  // the importer renumbers vertices
        }
        index[v] = 0;
        continue;
      }
      const Eigen::Vector3d p = (X * Eigen::Vector4d(a.x, a.y, a.z, 1.0)).head<3>();
      own.push_back(p);
      auto [it, inserted] = weld.emplace(VertexKey{p.x(), p.y(), p.z()}, static_cast<int>(out.mesh.vertices.size()));
      if (inserted) out.mesh.vertices.push_back(p);
      index[v] = it->second;
    }
    const bool flips = X.topLeftCorner<3, 3>().determinant() < 0;
    const std::size_t trianglesBefore = out.mesh.triangles.size();
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      // points and lines carry no surface; a polygon becomes a fan, whose signed areas and volumes are
      // exact for any planar polygon, convex or not
      for (unsigned k = 2; k < face.mNumIndices; ++k) {
        std::array<int, 3> t{index[face.mIndices[0]], index[face.mIndices[k - 1]], index[face.mIndices[k]]};
        if (flips) std::swap(t[1], t[2]);
        out.mesh.triangles.push_back(t);
      }
    }
    if (out.mesh.triangles.size() == trianglesBefore) out.meshVertices.pop_back();  // points or lines: no part
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], X, out, weld, bad);
}


// a count a header announces against what the file's size can hold at minBytes each: assimp's readers
// allocate for the announced counts before reading them (found by fuzzing); empty when it fits
std::string countProblem(double n, double minBytes, std::uintmax_t fileSize, const std::string& what) {
  if (n * minBytes <= static_cast<double>(fileSize)) return {};
  char count[32];
  std::snprintf(count, sizeof count, "%.4g", n);
  return std::string("its header announces ") + count + " " + what + ", more than its " + std::to_string(fileSize) +
         " bytes can hold";
}

// a PLY header line by line (assimp's PLY reader never returns on some malformed headers: found by fuzzing),
// then its element counts against the file's size; empty when both hold
std::string plyHeaderProblem(const std::string& head, std::uintmax_t fileSize) {
  static const char* const kTypes[] = {"char",  "uchar", "short",   "ushort",  "int",     "uint",    "float",   "double",
                                       "int8",  "uint8", "int16",   "uint16",  "int32",   "uint32",  "float32", "float64"};
  auto isType = [](const std::string& t) {
    for (const char* k : kTypes) {
      if (t == k) return true;
    }
    return false;
  };
  std::istringstream in(head);
  std::string line, tooMany;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::vector<std::string> w;
    for (std::string t; ls >> t;) w.push_back(t);
    bool ok = false;
    if (number == 1) ok = w.size() == 1 && w[0] == "ply";
    else if (w.empty()) ok = false;
    else if (w[0] == "end_header") return w.size() == 1 ? tooMany : "its end_header line has more on it";
    else if (w[0] == "comment" || w[0] == "obj_info") ok = true;
    else if (w[0] == "format") ok = w.size() == 3 && (w[1] == "ascii" || w[1] == "binary_little_endian" || w[1] == "binary_big_endian");
    else if (w[0] == "element") {
      ok = w.size() == 3 && w[2].find_first_not_of("0123456789") == std::string::npos;
      if (ok && tooMany.empty()) tooMany = countProblem(std::strtod(w[2].c_str(), nullptr), 1, fileSize, "\"" + w[1] + "\" elements");
    }
    else if (w[0] == "property") ok = (w.size() == 3 && isType(w[1])) || (w.size() == 5 && w[1] == "list" && isType(w[2]) && isType(w[3]));
    if (!ok) {
      std::string shown = line.substr(0, 60);
      for (char& c : shown) {
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
      }
      return "header line " + std::to_string(number) + " (\"" + shown + "\") is not a PLY header line";
    }
  }
  return "no end_header line in its first 4096 bytes";
}

// an OFF header's vertex and face counts against the file's size; empty when they fit
std::string offCountProblem(const std::string& head, std::uintmax_t fileSize) {
  // tokens of the header, comment lines left out: [keyword] vertices faces edges
  std::istringstream in(head);
  std::string line, tokens;
  while (std::getline(in, line) && tokens.size() < 256) {
    if (line.empty() || line[0] != '#') tokens += line + " ";
  }
  std::istringstream ts(tokens);
  std::string first;
  ts >> first;
  double vertices = 0, faces = 0;
  if (first.find("OFF") == std::string::npos) ts.seekg(0);
  if (!(ts >> vertices >> faces)) return {};  // assimp reports it
  // a vertex is at least "x y z\n" (6 bytes), a face at least "3 a b c\n" (8 bytes)
  std::string problem = countProblem(vertices, 6, fileSize, "vertices");
  if (problem.empty()) problem = countProblem(faces, 8, fileSize, "faces");
  return problem;
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// assimp's OBJ reader copies each line into a buffer of the file's size (its cache, at most 16 MiB) and parses
// numbers there with atoi, which reads on to a NUL: a line as long as the file leaves none, and a line longer
// than the cache overruns it (fuzzing). So OBJ files go to assimp from memory, two bytes longer than the file,
// with lines (continuations joined) of at most 1 MiB and material libraries commented out (Poise reads the
// geometry only; from memory, assimp would look for them in the working folder); false (with the error) when
// a line is longer
bool readObjFile(const std::string& path, std::string& bytes, Diagnostics& diag, const std::string& where,
                 const std::string& diagPath) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  bytes = content.str();
  constexpr std::size_t kLongestLine = std::size_t(1) << 20;
  std::size_t length = 0, line = 1, longLine = 0;
  for (std::size_t i = 0; i < bytes.size() && longLine == 0; ++i) {
    if ((i == 0 || bytes[i - 1] == '\n') && bytes.compare(i, 6, "mtllib") == 0) bytes[i] = '#';
    if (bytes[i] == '\n') {
      ++line;
      if (i == 0 || bytes[i - 1] != '\\') length = 0;  // a backslash before the line end continues the line
    } else if (++length > kLongestLine) {
      longLine = line;
    }
  }
  if (longLine != 0) {
    diag.error(where, diagPath, "mesh file \"" + path + "\" is not a readable OBJ file: line " +
                                    std::to_string(longLine) + " is longer than 1 MiB");
    return false;
  }
  bytes += "\n\n";
  return true;
}

// reads the head of the file and checks a PLY header or OFF counts against the file's size before assimp,
// which would allocate what they claim; false (with the error) when the file cannot be read or lies
bool probeMeshFile(const std::string& path, Diagnostics& diag, const std::string& where, const std::string& diagPath) {
  std::ifstream probe(path, std::ios::binary);
  if (!probe) {
    diag.error(where, diagPath, "cannot read mesh file \"" + path + "\": " + std::strerror(errno) +
                                    ". Check the path (relative paths start at the scene file's folder).");
    return false;
  }
  std::string head(4096, '\0');
  probe.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(probe.gcount()));
  // assimp takes a file for PLY by its extension or a first word "ply" in any case
  std::string magic = head.substr(0, 3);
  for (char& c : magic) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string ext = lowerExtension(path);
  const bool ply = magic == "ply" || ext == ".ply";
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && (ply || ext == ".off")) {
    const std::string problem = ply ? plyHeaderProblem(head, size) : offCountProblem(head, size);
    if (!problem.empty()) {
      diag.error(where, diagPath, "mesh file \"" + path + "\" is not a readable " + (ply ? "PLY" : "OFF") +
                                      " file: " + problem);
      return false;
    }
  }
  return true;
}

// the import's vertex and triangle counts within the input limits (else the error)
bool withinMeshLimits(const aiScene* scene, const std::string& path, Diagnostics& diag, const std::string& where,
                      const std::string& diagPath) {
  std::size_t vertices = 0, triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    vertices += scene->mMeshes[m]->mNumVertices;
    for (unsigned f = 0; f < scene->mMeshes[m]->mNumFaces; ++f) {
      const unsigned n = scene->mMeshes[m]->mFaces[f].mNumIndices;
      triangles += n > 2 ? n - 2 : 0;
    }
  }
  const InputLimits& limits = inputLimits();
  if (vertices > limits.meshVertices || triangles > limits.meshTriangles) {
    const bool v = vertices > limits.meshVertices;
    diag.error(where, diagPath, "mesh file \"" + path + "\": " +
                                    (v ? aboveLimit(vertices, limits.meshVertices, raisedInputLimits().meshVertices, "vertices")
                                       : aboveLimit(triangles, limits.meshTriangles, raisedInputLimits().meshTriangles,
                                                    "triangles")) +
                                    " (or simplify the mesh: contacts use its convex hull)");
    return false;
  }
  return true;
}

// contacts see a mesh's convex hull: a closed mesh smaller than its hull (by more than 0.1 %) is warned of
void warnIfNotConvex(const TriangleMesh& mesh, const std::string& path, Diagnostics& diag, const std::string& where,
                     const std::string& diagPath) {
  const double volume = mesh.signedVolume(), hullVolume = convexHull(mesh.vertices).signedVolume();
  if (!(volume > 0) || hullVolume <= volume * 1.001) return;
  char excess[32];
  std::snprintf(excess, sizeof excess, "%.3g", 100 * (hullVolume / volume - 1));
  diag.warning(where, diagPath, "mesh \"" + path + "\" is not convex: contacts use its convex hull, " + excess +
                                    " % larger than the mesh; to keep its shape, give the body a \"compound\" shape "
                                    "of convex parts or a mesh file with one mesh per convex part");
}

}  // namespace

std::optional<MeshImport> importMesh(const std::string& path, Diagnostics& diag, const std::string& diagFile,
                                     const std::string& diagPath) {
  const std::string where = diagFile.empty() ? path : diagFile;
  if (!probeMeshFile(path, diag, where, diagPath)) return std::nullopt;
  Assimp::Importer importer;
  // coordinates are used as written (Poise is z up): no Y-up conversion of COLLADA files
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // ValidateDataStructure first: assimp rejects a broken scene instead of aborting in a later step; polygons
  // are triangulated here (collect), not by assimp's step, which aborts on some malformed faces (fuzzing)
  const unsigned steps = aiProcess_ValidateDataStructure | aiProcess_JoinIdenticalVertices;
  std::string obj;
  if (lowerExtension(path) == ".obj" && !readObjFile(path, obj, diag, where, diagPath)) return std::nullopt;
  const aiScene* scene = obj.empty() ? importer.ReadFile(path, steps)
                                     : importer.ReadFileFromMemory(obj.data(), obj.size(), steps, "obj");
  if (!scene || !scene->mRootNode) {
    diag.error(where, diagPath, "cannot import mesh file \"" + path + "\": " + importer.GetErrorString() +
                                    ". Supported: OBJ, STL, PLY, glTF/GLB, DAE, OFF, 3DS and other assimp formats.");
    return std::nullopt;
  }
  if (!withinMeshLimits(scene, path, diag, where, diagPath)) return std::nullopt;
  MeshImport result;
  std::map<VertexKey, int> weld;
  std::string bad;
  collect(scene, scene->mRootNode, Eigen::Matrix4d::Identity(), result, weld, bad);
  if (!bad.empty()) {
    diag.error(where, diagPath, "mesh file \"" + path + "\" has a vertex " + bad +
                                    " that is not three finite numbers; fix the file (coordinates in m)");
    return std::nullopt;
  }
  if (result.mesh.triangles.empty()) {
    diag.error(where, diagPath, "mesh file \"" + path + "\" contains no triangles; a body needs a surface");
    return std::nullopt;
  }
  try {
    convexHull(result.mesh.vertices);
  } catch (const std::invalid_argument&) {
    diag.error(where, diagPath, "mesh file \"" + path + "\" is degenerate: its " +
                                    std::to_string(result.mesh.vertices.size()) +
                                    " vertices span no volume (flat or collinear)");
    return std::nullopt;
  }
  // several meshes are a body's convex parts, each taken as the hull of its vertices: the merged surface's
  // closedness says nothing about them
  if (result.meshVertices.size() >= 2) return result;
  const MeshTopology topo = analyseTopology(result.mesh);
  result.closed = topo.closed() && result.mesh.signedVolume() != 0;
  if (!topo.closed()) {
    diag.warning(where, diagPath, "mesh \"" + path + "\" is not closed (" + std::to_string(topo.boundaryEdges) +
                                      " open edges, " + std::to_string(topo.nonManifoldEdges) +
                                      " non-manifold edges); its convex hull gives the mass properties");
    return result;
  }
  if (result.mesh.signedVolume() < 0) {
    for (auto& t : result.mesh.triangles) std::swap(t[1], t[2]);
    diag.warning(where, diagPath, "mesh \"" + path + "\" has inward-facing triangles; flipped to face outward");
  }
  warnIfNotConvex(result.mesh, path, diag, where, diagPath);
  return result;
}

}  // namespace poise
