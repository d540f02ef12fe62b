#include "poise/cloud/cloud_io.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "poise/base/diagnostics.h"
#include "poise/base/file_io.h"

namespace poise {
namespace {

// --- writing -------------------------------------------------------------------------------------------

template <typename T>
void appendBinary(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // x86-64 and aarch64 are little-endian, as the headers say
  out.append(bytes, sizeof(T));
}

bool hasNormals(const PointCloud& c) { return c.normals.size() == c.size() && !c.normals.empty(); }
bool hasBodies(const PointCloud& c) { return c.bodyIds.size() == c.size() && !c.bodyIds.empty(); }

void checkConsistent(const PointCloud& c, const std::string& path) {
  auto bad = [&](std::size_t n, const char* what) {
    if (n != 0 && n != c.size()) {
      throw InputError(path, std::string("cannot write cloud: ") + what + " has " + std::to_string(n) +
                                 " entries for " + std::to_string(c.size()) + " points");
    }
  };
  bad(c.normals.size(), "normals");
  bad(c.bodyIds.size(), "body ids");
  for (const auto& s : c.scalars) bad(s.values.size(), s.name.c_str());
}

// the points in the column order of the headers: x y z [nx ny nz] [body] scalars...
void appendRows(std::string& out, const PointCloud& c, CloudEncoding encoding) {
  const bool normals = hasNormals(c), bodies = hasBodies(c);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (encoding == CloudEncoding::Binary) {
      for (int k = 0; k < 3; ++k) appendBinary(out, c.points[i][k]);
      if (normals)
        for (int k = 0; k < 3; ++k) appendBinary(out, c.normals[i][k]);
      if (bodies) appendBinary(out, static_cast<std::int32_t>(c.bodyIds[i]));
      for (const auto& s : c.scalars) appendBinary(out, s.values[i]);
    } else {
      std::string row;
      for (int k = 0; k < 3; ++k) row += exactText(c.points[i][k]) + " ";
      if (normals)
        for (int k = 0; k < 3; ++k) row += exactText(c.normals[i][k]) + " ";
      if (bodies) row += std::to_string(c.bodyIds[i]) + " ";
      for (const auto& s : c.scalars) row += exactText(s.values[i]) + " ";
      row.back() = '\n';
      out += row;
    }
  }
}

// --- reading -------------------------------------------------------------------------------------------

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };

std::size_t typeSize(Type t) {
  switch (t) {
    case Type::I8:
    case Type::U8:
      return 1;
    case Type::I16:
    case Type::U16:
      return 2;
    case Type::I32:
    case Type::U32:
    case Type::F32:
      return 4;
    case Type::F64:
      return 8;
  }
  return 0;
}

double readValue(const char* p, Type t) {
  switch (t) {
    case Type::I8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case Type::U8: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case Type::I16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case Type::U16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case Type::I32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Type::U32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Type::F32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Type::F64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
  }
  return 0;
}

struct Column {
  std::string name;
  Type type;
};

// maps named columns into a PointCloud; unknown columns become scalar fields
PointCloud assemble(const std::vector<Column>& columns, const std::vector<std::vector<double>>& data, std::size_t n,
                    const std::string& path) {
  auto find = [&](std::initializer_list<const char*> names) -> int {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      for (const char* nm : names) {
        if (columns[c].name == nm) return static_cast<int>(c);
      }
    }
    return -1;
  };
  const int x = find({"x"}), y = find({"y"}), z = find({"z"});
  if (x < 0 || y < 0 || z < 0) throw InputError(path, "point cloud has no x, y, z columns");
  const int nx = find({"nx", "normal_x"}), ny = find({"ny", "normal_y"}), nz = find({"nz", "normal_z"});
  const int body = find({"body"});
  PointCloud cloud;
  cloud.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) cloud.points[i] = {data[x][i], data[y][i], data[z][i]};
  if (nx >= 0 && ny >= 0 && nz >= 0) {
    cloud.normals.resize(n);
    for (std::size_t i = 0; i < n; ++i) cloud.normals[i] = {data[nx][i], data[ny][i], data[nz][i]};
  }
  if (body >= 0) {
    cloud.bodyIds.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double b = data[body][i];
      if (!(b >= -1 && b <= 1e9) || b != std::floor(b)) {
        throw InputError(
            path, "point " + std::to_string(i) + ": body " + exactText(b) + " is not a body index (an integer >= -1)");
      }
      cloud.bodyIds[i] = static_cast<int>(b);
    }
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const int ci = static_cast<int>(c);
    if (ci == x || ci == y || ci == z || ci == nx || ci == ny || ci == nz || ci == body) continue;
    cloud.scalars.push_back({columns[c].name, data[c]});
  }
  return cloud;
}

std::vector<std::vector<double>> readBody(const std::string& content, std::size_t offset, bool binary,
                                          const std::vector<Column>& columns, std::size_t n, const std::string& path) {
  // the point count is checked against the bytes there before anything is allocated for it
  if (columns.empty()) throw InputError(path, "point cloud has no x, y, z columns");
  const std::size_t available = content.size() > offset ? content.size() - offset : 0;
  std::size_t rowSize = 0;
  for (const auto& c : columns) rowSize += typeSize(c.type);
  if (binary && n > available / rowSize) {
    throw InputError(path, "file is truncated: expected " + std::to_string(n) + " points of " +
                               std::to_string(rowSize) + " bytes after the header, found " + std::to_string(available) +
                               " bytes");
  }
  // an ASCII value takes at least two bytes (a digit and a separator; none after the last)
  if (!binary && n > (available + 1) / (2 * columns.size())) {
    throw InputError(path, "file is truncated: the header announces " + std::to_string(n) + " points of " +
                               std::to_string(columns.size()) + " values, the " + std::to_string(available) +
                               " bytes after it cannot hold them");
  }
  std::vector<std::vector<double>> data(columns.size(), std::vector<double>(n));
  if (binary) {
    const char* p = content.data() + offset;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        data[c][i] = readValue(p, columns[c].type);
        p += typeSize(columns[c].type);
      }
    }
  } else {
    const char* p = content.c_str() + offset;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        char* end = nullptr;
        const double v = std::strtod(p, &end);  // accepts inf, -inf, nan
        if (end == p) {
          throw InputError(path, "point " + std::to_string(i) + ", column " + columns[c].name +
                                     ": expected a number (file truncated or malformed)");
        }
        data[c][i] = v;
        p = end;
      }
    }
  }
  return data;
}

bool parseType(const std::string& s, Type& t) {
  static const std::pair<const char*, Type> names[] = {
      {"char", Type::I8},   {"int8", Type::I8},     {"uchar", Type::U8},   {"uint8", Type::U8},
      {"short", Type::I16}, {"int16", Type::I16},   {"ushort", Type::U16}, {"uint16", Type::U16},
      {"int", Type::I32},   {"int32", Type::I32},   {"uint", Type::U32},   {"uint32", Type::U32},
      {"float", Type::F32}, {"float32", Type::F32}, {"double", Type::F64}, {"float64", Type::F64}};
  for (const auto& [n, ty] : names) {
    if (s == n) {
      t = ty;
      return true;
    }
  }
  return false;
}

std::string extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return {};
  std::string e = path.substr(dot + 1);
  for (auto& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return e;
}

}  // namespace

void writePly(const PointCloud& cloud, const std::string& path, CloudEncoding encoding) {
  checkConsistent(cloud, path);
  const bool normals = hasNormals(cloud), bodies = hasBodies(cloud);
  std::string out = "ply\nformat ";
  out += encoding == CloudEncoding::Binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  out += "comment Poise surface cloud: world frame, metres; normals outward; +inf is stored as IEEE inf\n";
  out += "element vertex " + std::to_string(cloud.size()) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  if (normals) out += "property double nx\nproperty double ny\nproperty double nz\n";
  if (bodies) out += "property int body\n";
  for (const auto& s : cloud.scalars) out += "property double " + s.name + "\n";
  out += "end_header\n";
  appendRows(out, cloud, encoding);
  writeFileAtomically(path, out);
}

void writePcd(const PointCloud& cloud, const std::string& path, CloudEncoding encoding) {
  checkConsistent(cloud, path);
  const bool normals = hasNormals(cloud), bodies = hasBodies(cloud);
  std::string fields = "x y z", sizes = "8 8 8", types = "F F F", counts = "1 1 1";
  if (normals) {
    fields += " normal_x normal_y normal_z";
    sizes += " 8 8 8";
    types += " F F F";
    counts += " 1 1 1";
  }
  if (bodies) {
    fields += " body";
    sizes += " 4";
    types += " I";
    counts += " 1";
  }
  for (const auto& s : cloud.scalars) {
    fields += " " + s.name;
    sizes += " 8";
    types += " F";
    counts += " 1";
  }
  const std::string n = std::to_string(cloud.size());
  std::string out = "# .PCD v0.7 - Point Cloud Data file format (written by Poise)\nVERSION 0.7\nFIELDS " + fields +
                    "\nSIZE " + sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + n +
                    "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA " +
                    (encoding == CloudEncoding::Binary ? "binary" : "ascii") + "\n";
  appendRows(out, cloud, encoding);
  writeFileAtomically(path, out);
}

void writeCloud(const PointCloud& cloud, const std::string& path, CloudEncoding encoding) {
  const std::string ext = extension(path);
  if (ext == "ply") return writePly(cloud, path, encoding);
  if (ext == "pcd") return writePcd(cloud, path, encoding);
  throw InputError(path, "unknown point cloud extension \"." + ext + "\"; use .ply or .pcd");
}

PointCloud readPly(const std::string& path) {
  const std::string content = readFile(path);
  const auto headerEnd = content.find("end_header");
  if (content.compare(0, 3, "ply") != 0 || headerEnd == std::string::npos) {
    throw InputError(path, "not a PLY file (expected \"ply\" ... \"end_header\")");
  }
  std::size_t offset = content.find('\n', headerEnd);
  if (offset == std::string::npos) throw InputError(path, "PLY header has no line end after end_header");
  ++offset;
  std::istringstream header(content.substr(0, headerEnd));
  std::string line, format;
  std::size_t n = 0;
  bool inVertex = false, vertexSeen = false;
  std::vector<Column> columns;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      ls >> format;
    } else if (word == "element") {
      std::string name;
      std::size_t count = 0;
      ls >> name >> count;
      if (name == "vertex") {
        if (vertexSeen) throw InputError(path, "PLY file has two vertex elements");
        inVertex = vertexSeen = true;
        n = count;
      } else {
        if (!vertexSeen && count > 0) {
          throw InputError(path, "PLY element \"" + name + "\" precedes the vertices; Poise reads vertex-first files");
        }
        inVertex = false;
      }
    } else if (word == "property" && inVertex) {
      std::string type, name;
      ls >> type >> name;
      Type t;
      if (type == "list") throw InputError(path, "PLY vertex list properties are not supported");
      if (!parseType(type, t)) throw InputError(path, "unknown PLY property type \"" + type + "\"");
      columns.push_back({name, t});
    }
  }
  if (!vertexSeen) throw InputError(path, "PLY file has no vertex element");
  bool binary;
  if (format == "ascii")
    binary = false;
  else if (format == "binary_little_endian")
    binary = true;
  else
    throw InputError(path, "unsupported PLY format \"" + format + "\"; use ascii or binary_little_endian");
  return assemble(columns, readBody(content, offset, binary, columns, n, path), n, path);
}

PointCloud readPcd(const std::string& path) {
  const std::string content = readFile(path);
  std::size_t pos = 0;
  std::vector<std::string> fields, sizes, types, counts;
  std::size_t n = 0;
  bool binary = false, dataSeen = false;
  while (pos < content.size()) {
    const auto eol = content.find('\n', pos);
    const std::string line = content.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos);
    pos = eol == std::string::npos ? content.size() : eol + 1;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key, v;
    ls >> key;
    auto rest = [&] {
      std::vector<std::string> out;
      while (ls >> v) out.push_back(v);
      return out;
    };
    if (key == "FIELDS")
      fields = rest();
    else if (key == "SIZE")
      sizes = rest();
    else if (key == "TYPE")
      types = rest();
    else if (key == "COUNT")
      counts = rest();
    else if (key == "POINTS")
      ls >> n;
    else if (key == "DATA") {
      ls >> v;
      if (v == "binary")
        binary = true;
      else if (v != "ascii")
        throw InputError(path, "unsupported PCD DATA \"" + v + "\"; use ascii or binary");
      dataSeen = true;
      break;
    }
  }
  if (!dataSeen || fields.empty()) throw InputError(path, "not a PCD file (no FIELDS or DATA line)");
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      (!counts.empty() && counts.size() != fields.size())) {
    throw InputError(path, "PCD header: FIELDS, SIZE, TYPE and COUNT have different lengths");
  }
  std::vector<Column> columns;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (!counts.empty() && counts[i] != "1") throw InputError(path, "PCD field " + fields[i] + " has COUNT != 1");
    const std::string& sz = sizes[i];
    const int size = sz == "1" ? 1 : sz == "2" ? 2 : sz == "4" ? 4 : sz == "8" ? 8 : 0;
    Type t;
    if (types[i] == "F" && size == 4)
      t = Type::F32;
    else if (types[i] == "F" && size == 8)
      t = Type::F64;
    else if (types[i] == "I" && size == 1)
      t = Type::I8;
    else if (types[i] == "I" && size == 2)
      t = Type::I16;
    else if (types[i] == "I" && size == 4)
      t = Type::I32;
    else if (types[i] == "U" && size == 1)
      t = Type::U8;
    else if (types[i] == "U" && size == 2)
      t = Type::U16;
    else if (types[i] == "U" && size == 4)
      t = Type::U32;
    else
      throw InputError(path, "PCD field " + fields[i] + ": unsupported TYPE " + types[i] + " SIZE " + sizes[i]);
    columns.push_back({fields[i], t});
  }
  return assemble(columns, readBody(content, pos, binary, columns, n, path), n, path);
}

PointCloud readCloud(const std::string& path) {
  const std::string ext = extension(path);
  if (ext == "ply") return readPly(path);
  if (ext == "pcd") return readPcd(path);
  throw InputError(path, "unknown point cloud extension \"." + ext + "\"; use .ply or .pcd");
}

}  // namespace poise
