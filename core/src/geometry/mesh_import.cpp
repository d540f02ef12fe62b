#include "poise/geometry/mesh_import.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "poise/base/file_io.h"
#include "poise/base/limits.h"
#include "poise/geometry/convex_hull.h"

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
  static const char* const kTypes[] = {"char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
                                       "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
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
    if (number == 1)
      ok = w.size() == 1 && w[0] == "ply";
    else if (w.empty())
      ok = false;
    else if (w[0] == "end_header")
      return w.size() == 1 ? tooMany : "its end_header line has more on it";
    else if (w[0] == "comment" || w[0] == "obj_info")
      ok = true;
    else if (w[0] == "format")
      ok = w.size() == 3 && (w[1] == "ascii" || w[1] == "binary_little_endian" || w[1] == "binary_big_endian");
    else if (w[0] == "element") {
      ok = w.size() == 3 && w[2].find_first_not_of("0123456789") == std::string::npos;
      if (ok && tooMany.empty())
        tooMany = countProblem(std::strtod(w[2].c_str(), nullptr), 1, fileSize, "\"" + w[1] + "\" elements");
    } else if (w[0] == "property")
      ok = (w.size() == 3 && isType(w[1])) || (w.size() == 5 && w[1] == "list" && isType(w[2]) && isType(w[3]));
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

// [+-] digits [. digits] [e [+-] digits], or [+-] . digits [...]: the numbers an OBJ vertex may hold (nan
// and inf pass here, to be named as not finite once read)
bool decimalNumber(const std::string& t) {
  std::size_t i = t.size() > 0 && (t[0] == '+' || t[0] == '-') ? 1 : 0;
  std::string word = t.substr(i);
  for (char& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (word == "nan" || word == "inf" || word == "infinity") return true;
  const auto digits = [&] {
    const std::size_t from = i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i;
    return i - from;
  };
  std::size_t mantissa = digits();
  if (i < t.size() && t[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == t.size();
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
    diag.error(where, diagPath,
               "mesh file \"" + path + "\" is not a readable OBJ file: line " + std::to_string(longLine) +
                   " is longer than 1 MiB");
    return false;
  }
  // assimp reads hexadecimal floats (0x1p3) and stops at a comma (1,5 as 1): a vertex is decimal numbers only
  std::size_t start = 0;
  for (std::size_t number = 1; start < bytes.size(); ++number) {
    const std::size_t end = std::min(bytes.find('\n', start), bytes.size());
    if (bytes.compare(start, 2, "v ") == 0 || bytes.compare(start, 2, "v\t") == 0) {
      std::istringstream tokens(bytes.substr(start + 2, end - start - 2));
      for (std::string t; tokens >> t && t[0] != '#';) {  // a comment ends the line
        if (t != "\\" && !decimalNumber(t)) {
          diag.error(where, diagPath,
                     "mesh file \"" + path + "\" is not a readable OBJ file: line " + std::to_string(number) +
                         ": vertex coordinate \"" + t.substr(0, 40) +
                         "\" is not a decimal number (such as -0.25 or 1.5e-3)");
          return false;
        }
      }
    }
    start = end + 1;
  }
  bytes += "\n\n";
  return true;
}

// reads the head of the file and checks a PLY header or OFF counts against the file's size before assimp,
// which would allocate what they claim; false (with the error) when the file cannot be read or lies
bool probeMeshFile(const std::string& path, Diagnostics& diag, const std::string& where, const std::string& diagPath) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {  // a pipe or a device would block the reads below
    try {
      requireReadableFile(path);
    } catch (const InputError& e) {
      const std::string text = e.what();
      const auto at = text.find("cannot read: ");
      const std::string reason = at == std::string::npos ? text : text.substr(at + 13);
      diag.error(where, diagPath, "cannot read mesh file \"" + path + "\": " + reason);
      return false;
    }
  }
  std::ifstream probe(path, std::ios::binary);
  if (!probe) {
    diag.error(where, diagPath,
               "cannot read mesh file \"" + path + "\": " + std::strerror(errno) +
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
      diag.error(where, diagPath,
                 "mesh file \"" + path + "\" is not a readable " + (ply ? "PLY" : "OFF") + " file: " + problem);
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
    diag.error(where, diagPath,
               "mesh file \"" + path + "\": " +
                   (v ? aboveLimit(vertices, limits.meshVertices, raisedInputLimits().meshVertices, "vertices")
                      : aboveLimit(triangles, limits.meshTriangles, raisedInputLimits().meshTriangles, "triangles")) +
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
  diag.warning(where, diagPath,
               "mesh \"" + path + "\" is not convex: contacts use its convex hull, " + excess +
                   " % larger than the mesh; to keep its shape, give the body a \"compound\" shape "
                   "of convex parts or a mesh file with one mesh per convex part");
}

}  // namespace

namespace {

// assimp's part of an import: the file's meshes, node transforms applied, or the error in diag
bool importWithAssimp(const std::string& path, MeshImport& result, Diagnostics& diag, const std::string& where,
                      const std::string& diagPath) {
  Assimp::Importer importer;
  // coordinates are used as written (Poise is z up): no Y-up conversion of COLLADA files
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // ValidateDataStructure first: assimp rejects a broken scene instead of aborting in a later step; polygons
  // are triangulated here (collect), not by assimp's step, which aborts on some malformed faces (fuzzing)
  const unsigned steps = aiProcess_ValidateDataStructure | aiProcess_JoinIdenticalVertices;
  std::string obj;
  if (lowerExtension(path) == ".obj" && !readObjFile(path, obj, diag, where, diagPath)) return false;
  const aiScene* scene =
      obj.empty() ? importer.ReadFile(path, steps) : importer.ReadFileFromMemory(obj.data(), obj.size(), steps, "obj");
  if (!scene || !scene->mRootNode) {
    // assimp catches its own allocation failures: in the child, that is the memory limit
    if (std::string(importer.GetErrorString()).find("bad_alloc") != std::string::npos) throw std::bad_alloc();
    diag.error(where, diagPath,
               "cannot import mesh file \"" + path + "\": " + importer.GetErrorString() +
                   ". Supported: OBJ, STL, PLY, glTF/GLB, DAE, OFF, 3DS and other assimp formats.");
    return false;
  }
  if (!withinMeshLimits(scene, path, diag, where, diagPath)) return false;
  std::map<VertexKey, int> weld;
  std::string bad;
  collect(scene, scene->mRootNode, Eigen::Matrix4d::Identity(), result, weld, bad);
  if (!bad.empty()) {
    diag.error(where, diagPath,
               "mesh file \"" + path + "\" has a vertex " + bad +
                   " that is not three finite numbers; fix the file (coordinates in m)");
    return false;
  }
  return true;
}

// the child's answer on the pipe: diagnostics, then the meshes (little-endian host layout: same machine)
class Wire {
 public:
  void put(std::uint64_t v) { bytes_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void put(const std::string& t) {
    put(static_cast<std::uint64_t>(t.size()));
    bytes_ += t;
  }
  void put(const Eigen::Vector3d& p) { bytes_.append(reinterpret_cast<const char*>(p.data()), 3 * sizeof(double)); }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class WireReader {
 public:
  explicit WireReader(const std::string& b) : bytes_(b) {}
  std::uint64_t u64() {
    std::uint64_t v = 0;
    take(&v, sizeof v);
    return v;
  }
  std::string text() {
    const std::uint64_t n = count(1);
    std::string t(bytes_.substr(at_, n));
    at_ += n;
    return t;
  }
  Eigen::Vector3d point() {
    Eigen::Vector3d p;
    take(p.data(), 3 * sizeof(double));
    return p;
  }
  /// a count of items of `size` bytes that the rest of the message can hold
  std::uint64_t count(std::size_t size) {
    const std::uint64_t n = u64();
    if (n > (bytes_.size() - at_) / size) throw std::runtime_error("truncated answer");
    return n;
  }

 private:
  void take(void* out, std::size_t n) {
    if (bytes_.size() - at_ < n) throw std::runtime_error("truncated answer");
    std::memcpy(out, bytes_.data() + at_, n);
    at_ += n;
  }
  const std::string& bytes_;
  std::size_t at_ = 0;
};

std::string encodeImport(bool ok, const MeshImport& m, const Diagnostics& diag) {
  Wire w;
  w.put(static_cast<std::uint64_t>(diag.items().size()));
  for (const Diagnostic& d : diag.items()) {
    w.put(static_cast<std::uint64_t>(d.severity == Severity::Error));
    w.put(d.file);
    w.put(d.path);
    w.put(d.message);
  }
  w.put(static_cast<std::uint64_t>(ok));
  w.put(static_cast<std::uint64_t>(m.mesh.vertices.size()));
  for (const auto& p : m.mesh.vertices) w.put(p);
  w.put(static_cast<std::uint64_t>(m.mesh.triangles.size()));
  for (const auto& t : m.mesh.triangles) {
    for (const int i : t) w.put(static_cast<std::uint64_t>(i));
  }
  w.put(static_cast<std::uint64_t>(m.meshVertices.size()));
  for (const auto& part : m.meshVertices) {
    w.put(static_cast<std::uint64_t>(part.size()));
    for (const auto& p : part) w.put(p);
  }
  return w.bytes();
}

bool decodeImport(const std::string& bytes, MeshImport& m, Diagnostics& diag) {
  WireReader r(bytes);
  for (std::uint64_t n = r.count(4 * 8), i = 0; i < n; ++i) {
    const bool error = r.u64() != 0;
    std::string file = r.text(), path = r.text(), message = r.text();
    if (error)
      diag.error(std::move(file), std::move(path), std::move(message));
    else
      diag.warning(std::move(file), std::move(path), std::move(message));
  }
  const bool ok = r.u64() != 0;
  m.mesh.vertices.resize(r.count(24));
  for (auto& p : m.mesh.vertices) p = r.point();
  m.mesh.triangles.resize(r.count(24));
  for (auto& t : m.mesh.triangles) {
    for (int& i : t) {
      const std::uint64_t v = r.u64();
      if (v >= m.mesh.vertices.size()) throw std::runtime_error("bad vertex index");
      i = static_cast<int>(v);
    }
  }
  m.meshVertices.resize(r.count(8));
  for (auto& part : m.meshVertices) {
    part.resize(r.count(24));
    for (auto& p : part) p = r.point();
  }
  return ok;
}

std::uint64_t virtualMemoryBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  unsigned long long pages = 0;
  if (f) {
    if (std::fscanf(f, "%llu", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  return pages * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

// the child's answer on the pipe: its length (8 bytes, this one included), a kind, and for kAnswer the
// encoded import; the parent reads until the length is complete (another thread's child may hold the
// pipe open past this one's exit)
constexpr char kAnswer = 'A', kOutOfMemory = 'M';

bool writeAll(int fd, const char* data, std::size_t size) {
  for (std::size_t at = 0; at < size;) {
    const ssize_t n = ::write(fd, data + at, size - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += static_cast<std::size_t>(n);
  }
  return true;
}

// the child's side: the import, its answer written on `fd`, then _exit (no destructors, atexit handlers or
// leak checks of the parent's state); RLIMIT_AS at `ceiling` bytes turns a runaway import into bad_alloc,
// answered without allocating
[[noreturn]] void importInChild(const std::string& path, int fd, std::uint64_t ceiling, pid_t parent,
                                const std::string& where, const std::string& diagPath) noexcept {
  // the parent handles Ctrl-C; a crash is a plain death by its signal (no handler of the parent's, a
  // sanitizer's or a fuzzer's); the child dies with its parent and, failing that, after its time
  ::signal(SIGINT, SIG_IGN);
  for (const int sig : {SIGTERM, SIGHUP, SIGPIPE, SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGALRM})
    ::signal(sig, SIG_DFL);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(5);
  ::alarm(static_cast<unsigned>(std::min<std::size_t>(inputLimits().meshImportSeconds + 1, 1u << 30)));
  const rlimit memory{static_cast<rlim_t>(ceiling), static_cast<rlim_t>(ceiling)};
  ::setrlimit(RLIMIT_AS, &memory);
  static char outOfMemory[9] = {9, 0, 0, 0, 0, 0, 0, 0, kOutOfMemory};
  try {
    MeshImport m;
    Diagnostics d;
    const bool ok = importWithAssimp(path, m, d, where, diagPath);
    std::string answer(9, kAnswer);
    answer += encodeImport(ok, m, d);
    const std::uint64_t length = answer.size();
    std::memcpy(answer.data(), &length, sizeof length);
    ::_exit(writeAll(fd, answer.data(), answer.size()) ? 0 : 3);
  } catch (const std::bad_alloc&) {
    ::_exit(writeAll(fd, outOfMemory, sizeof outOfMemory) ? 0 : 3);
  } catch (...) {
    ::_exit(4);
  }
}

// the parent's side: the child's answer on `fd`, complete, within `seconds` (false when the time ran out)
bool readAnswer(int fd, std::size_t seconds, std::string& answer) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  std::uint64_t length = 0;
  for (char buffer[65536];;) {
    if (answer.size() >= 8) std::memcpy(&length, answer.data(), sizeof length);
    if (answer.size() >= 8 && answer.size() >= length) return true;
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready <= 0) continue;  // nothing yet, or EINTR
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return true;  // the child closed it: what came is all there is
    answer.append(buffer, static_cast<std::size_t>(n));
  }
}

// the child process and the read end of its pipe: closed, stopped and reaped however the parent leaves
struct Child {
  pid_t pid = -1;
  int fd = -1;
  int status = 0;
  bool reaped = false;
  void reap(bool stop) {
    if (fd >= 0) ::close(fd);
    fd = -1;
    if (pid <= 0 || reaped) return;
    if (stop) ::kill(pid, SIGKILL);
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    reaped = true;
  }
  ~Child() { reap(true); }
};

// what became of the child, as a diagnostic; true when its answer is there to decode
bool childOutcome(const Child& child, bool finished, const std::string& answer, const std::string& path,
                  Diagnostics& diag, const std::string& where, const std::string& diagPath) {
  const InputLimits& limits = inputLimits();
  const std::string head = "cannot import mesh file \"" + path + "\": ";
  if (!finished) {
    diag.error(where, diagPath,
               head + "the importer ran longer than " + std::to_string(limits.meshImportSeconds) +
                   " s and was stopped; the file is malformed or too large (--raise-limits allows " +
                   std::to_string(raisedInputLimits().meshImportSeconds) + " s)");
  } else if (answer.size() >= 9 && answer[8] == kOutOfMemory) {
    diag.error(where, diagPath,
               head + "the importer needs more than " + std::to_string(limits.meshImportMegabytes) +
                   " MiB of memory; simplify the mesh or pass --raise-limits");
  } else if (WIFSIGNALED(child.status)) {
    const int sig = WTERMSIG(child.status);
    diag.error(where, diagPath,
               head + "the importer crashed (signal " + std::to_string(sig) + ", " + ::strsignal(sig) +
                   "); the file is malformed or not a mesh format assimp reads");
  } else if (!WIFEXITED(child.status) || WEXITSTATUS(child.status) != 0 || answer.size() < 9) {
    diag.error(where, diagPath,
               head + "the importer failed (exit status " + std::to_string(WEXITSTATUS(child.status)) +
                   "); the file is malformed or too large");
  } else {
    return true;
  }
  return false;
}

// assimp in a child process, stopped after meshImportSeconds and limited to meshImportMegabytes more than
// this process maps now: a hostile mesh that hangs, aborts or exhausts the importer is an error, not a hung
// or killed Poise. Only the import runs in the child (glibc's allocator is fork-safe; assimp keeps no lock
// of the parent's threads)
bool importContained(const std::string& path, MeshImport& result, Diagnostics& diag, const std::string& where,
                     const std::string& diagPath) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return importWithAssimp(path, result, diag, where, diagPath);
  const std::uint64_t ceiling =
      virtualMemoryBytes() + (static_cast<std::uint64_t>(inputLimits().meshImportMegabytes) << 20);
  const pid_t parent = ::getpid();
  Child child;
  child.pid = ::fork();
  if (child.pid == 0) importInChild(path, fds[1], ceiling, parent, where, diagPath);
  ::close(fds[1]);
  child.fd = fds[0];
  if (child.pid < 0) {  // no process to spare: the import runs here, uncontained
    child.reap(false);
    return importWithAssimp(path, result, diag, where, diagPath);
  }
  std::string answer;
  const bool finished = readAnswer(child.fd, inputLimits().meshImportSeconds, answer);
  child.reap(!finished);
  if (!childOutcome(child, finished, answer, path, diag, where, diagPath)) return false;
  try {
    return decodeImport(answer.substr(9), result, diag);
  } catch (const std::exception&) {
    diag.error(where, diagPath,
               "cannot import mesh file \"" + path +
                   "\": the importer's answer was incomplete; "
                   "the file is malformed");
    return false;
  }
}

}  // namespace

std::optional<MeshImport> importMesh(const std::string& path, Diagnostics& diag, const std::string& diagFile,
                                     const std::string& diagPath) {
  const std::string where = diagFile.empty() ? path : diagFile;
  if (!probeMeshFile(path, diag, where, diagPath)) return std::nullopt;
  MeshImport result;
  if (!importContained(path, result, diag, where, diagPath)) return std::nullopt;
  if (result.mesh.triangles.empty()) {
    diag.error(where, diagPath, "mesh file \"" + path + "\" contains no triangles; a body needs a surface");
    return std::nullopt;
  }
  try {
    convexHull(result.mesh.vertices);
  } catch (const std::invalid_argument&) {
    diag.error(where, diagPath,
               "mesh file \"" + path + "\" is degenerate: its " + std::to_string(result.mesh.vertices.size()) +
                   " vertices span no volume (flat or collinear)");
    return std::nullopt;
  }
  // several meshes are a body's convex parts, each taken as the hull of its vertices: the merged surface's
  // closedness says nothing about them
  if (result.meshVertices.size() >= 2) return result;
  const MeshTopology topo = analyseTopology(result.mesh);
  result.closed = topo.closed() && result.mesh.signedVolume() != 0;
  if (!topo.closed()) {
    diag.warning(where, diagPath,
                 "mesh \"" + path + "\" is not closed (" + std::to_string(topo.boundaryEdges) + " open edges, " +
                     std::to_string(topo.nonManifoldEdges) +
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
