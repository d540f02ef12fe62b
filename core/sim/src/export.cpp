#include "poise/sim/export.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "poise/base/file_io.h"
#include "poise/scene/body_geometry.h"
#include "poise/version.h"

namespace poise::sim {
namespace {

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// "--" may not appear inside an XML comment
std::string commentText(std::string s) {
  for (std::size_t i; (i = s.find("--")) != std::string::npos;) s.replace(i, 2, "- -");
  return s;
}

std::string num(double v) { return exactText(v); }
std::string vec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }
std::string wxyz(Eigen::Quaterniond q) {
  q.normalize();
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
std::string rgba(const Eigen::Vector3d& c) { return vec(c) + " 1"; }

// URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll), fixed axes
std::string rpy(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d ypr = q.normalized().toRotationMatrix().eulerAngles(2, 1, 0);
  return num(ypr[2]) + " " + num(ypr[1]) + " " + num(ypr[0]);
}

// a file-name-safe form of a body name, unique among those already taken
std::string uniqueFileStem(const std::string& name, std::set<std::string>& taken) {
  std::string stem;
  for (unsigned char c : name)
    stem += (std::isalnum(c) || c == '_' || c == '-' || c == '.') ? static_cast<char>(c) : '_';
  if (stem.empty() || stem.front() == '.') stem = "body" + stem;
  std::string candidate = stem;
  for (int k = 2; !taken.insert(candidate).second; ++k) candidate = stem + "_" + std::to_string(k);
  return candidate;
}

// one collision shape of a body: the body's own shape, or one part of a compound body
struct Geom {
  std::string name;  // unique in the document (a one-shape body's: the body's name)
  bool box = true;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: full size
  std::string meshFile;                            // mesh: relative path of its STL (the part's convex hull in frame B)
  bool posed = false;  // a box part's pose in the body frame (a mesh part's STL is in frame B)
  Pose X_BG;
};

struct Prepared {
  std::vector<BodyGeometry> geometry;
  std::vector<std::vector<Geom>> geoms;  // per body
  std::vector<ExportedFile> files;
};

Prepared prepare(const SceneSpec& scene, const std::string& meshFolder) {
  Prepared p;
  p.geometry = makeSceneGeometry(scene);
  std::set<std::string> stems, names;
  for (const BodySpec& b : scene.bodies) names.insert(b.name);
  const auto stl = [&](const std::string& name, const TriangleMesh& mesh, const std::string& what) {
    std::string file = (meshFolder.empty() ? "" : meshFolder + "/") + uniqueFileStem(name, stems) + ".stl";
    p.files.push_back({file, binaryStl(mesh, "Poise: " + what)});
    return file;
  };
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const BodySpec& b = scene.bodies[i];
    if (!b.fixed && !(p.geometry[i].mass.mass > 0)) {
      throw std::invalid_argument("body \"" + b.name + "\" is movable but has no mass or density: nothing to simulate");
    }
    // a body of convex parts (a compound shape, or a mesh file of several meshes): one geom per part, a box
    // part as a box at its pose, any other as its convex hull's STL in the body frame
    const std::vector<TriangleMesh>& parts = p.geometry[i].parts_B;
    std::vector<Geom> geoms;
    if (parts.empty()) {
      Geom g{b.name, b.shape.kind == ShapeSpec::Kind::Box, b.shape.size, "", false, {}};
      if (!g.box) g.meshFile = stl(b.name, p.geometry[i].hull_B, "convex hull of " + b.name);
      geoms.push_back(g);
    }
    for (std::size_t k = 0; k < parts.size(); ++k) {
      const bool boxPart = b.shape.kind == ShapeSpec::Kind::Compound && !b.shape.parts[k].mesh;
      std::string name = b.name + "_part" + std::to_string(k + 1);
      while (!names.insert(name).second) name += "_";
      Geom g{name, boxPart, boxPart ? b.shape.parts[k].size : Eigen::Vector3d::Zero(),
             "",   boxPart, boxPart ? b.shape.parts[k].X_BP : Pose{}};
      if (!boxPart) g.meshFile = stl(name, parts[k], "convex hull of part " + std::to_string(k + 1) + " of " + b.name);
      geoms.push_back(g);
    }
    p.geoms.push_back(std::move(geoms));
  }
  return p;
}

// every two geoms of different bodies that can touch (not both fixed), each pair with its materials' friction
void contactPairs(std::ostringstream& x, const SceneSpec& scene, const Prepared& p, const MujocoSettings& s) {
  x << "  <contact>\n";
  const std::size_t n = scene.bodies.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const BodySpec& a = scene.bodies[i];
      const BodySpec& b = scene.bodies[j];
      if (a.fixed && b.fixed) continue;
      const double mu = scene.settings.friction(a.material, b.material);
      for (const Geom& ga : p.geoms[i]) {
        for (const Geom& gb : p.geoms[j]) {
          x << "    <pair geom1=\"" << xmlEscape(ga.name) << "\" geom2=\"" << xmlEscape(gb.name)
            << "\" condim=\"3\" friction=\"" << num(mu) << " " << num(mu) << " " << num(s.spin) << " 0 0\" solref=\""
            << num(s.timeConstant()) << " 1\" solimp=\"" << num(s.impedanceLow) << " " << num(s.impedanceHigh) << " "
            << num(s.impedanceWidth) << "\"/>\n";
        }
      }
    }
  }
  x << "  </contact>\n";
}

std::string mjcf(const SceneSpec& scene, const Prepared& p, const MujocoSettings& s) {
  std::ostringstream x;
  x << "<mujoco model=\"" << xmlEscape(scene.name) << "\">\n";
  x << "  <!-- " << commentText("written by Poise " + std::string(kVersion) + " from scene \"" + scene.name + "\"")
    << " -->\n";
  x << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>\n";
  x << "  <option timestep=\"" << num(s.timestep) << "\" gravity=\"" << vec(scene.settings.gravity)
    << "\" cone=\"elliptic\" impratio=\"" << num(s.impratio) << "\" solver=\"Newton\" iterations=\"" << s.iterations
    << "\" tolerance=\"" << num(s.tolerance) << "\" noslip_iterations=\"" << s.noslipIterations << "\"/>\n";
  // every movable body may touch every other body, each of its geoms each of the other's; a box pair makes at
  // most 8 contacts, 3 rows each
  std::size_t pairs = 0;
  const std::size_t n = scene.bodies.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (!scene.bodies[i].fixed || !scene.bodies[j].fixed) pairs += p.geoms[i].size() * p.geoms[j].size();
  const std::size_t contacts = std::max<std::size_t>(100, 8 * pairs);
  x << "  <size nconmax=\"" << contacts << "\" njmax=\"" << 3 * contacts << "\"/>\n";
  bool anyMesh = false;
  for (const auto& body : p.geoms)
    for (const Geom& g : body) anyMesh |= !g.box;
  if (anyMesh) {
    x << "  <asset>\n";
    for (const auto& body : p.geoms)
      for (const Geom& g : body)
        if (!g.box) x << "    <mesh name=\"" << xmlEscape(g.name) << "\" file=\"" << xmlEscape(g.meshFile) << "\"/>\n";
    x << "  </asset>\n";
  }
  const auto poseText = [](const Pose& X) {
    return " pos=\"" + vec(X.position) + "\" quat=\"" + wxyz(X.orientation) + "\"";
  };
  // contacts come only from the explicit pairs below (contype = conaffinity = 0), each with its own friction;
  // a fixed body's geoms sit in the world (X_W = X_WB X_BG), a movable body's in its body
  const auto geoms = [&](std::size_t i, const Pose* X_WB, const std::string& indent) {
    const BodySpec& b = scene.bodies[i];
    for (const Geom& g : p.geoms[i]) {
      x << indent << "<geom name=\"" << xmlEscape(g.name) << "\"";
      if (g.box) {
        x << " type=\"box\" size=\"" << vec(0.5 * g.size) << "\"";
      } else {
        x << " type=\"mesh\" mesh=\"" << xmlEscape(g.name) << "\"";
      }
      if (X_WB)
        x << poseText(g.posed ? *X_WB * g.X_BG : *X_WB);
      else if (g.posed)
        x << poseText(g.X_BG);
      x << " rgba=\"" << rgba(b.color) << "\" contype=\"0\" conaffinity=\"0\"/>\n";
    }
  };
  x << "  <worldbody>\n";
  for (std::size_t i = 0; i < n; ++i) {
    const BodySpec& b = scene.bodies[i];
    if (b.fixed) {
      geoms(i, &b.X_WB, "    ");
      continue;
    }
    const MassProperties& m = p.geometry[i].mass;
    const Eigen::Matrix3d& I = m.inertia;
    x << "    <body name=\"" << xmlEscape(b.name) << "\"" << poseText(b.X_WB) << ">\n";
    x << "      <freejoint name=\"" << xmlEscape(b.name) << "\"/>\n";
    x << "      <inertial pos=\"" << vec(m.centerOfMass) << "\" mass=\"" << num(m.mass) << "\" fullinertia=\""
      << num(I(0, 0)) << " " << num(I(1, 1)) << " " << num(I(2, 2)) << " " << num(I(0, 1)) << " " << num(I(0, 2)) << " "
      << num(I(1, 2)) << "\"/>\n";
    geoms(i, nullptr, "      ");
    x << "    </body>\n";
  }
  x << "  </worldbody>\n";
  if (pairs > 0) contactPairs(x, scene, p, s);
  x << "</mujoco>\n";
  return x.str();
}

std::string urdf(const SceneSpec& scene, const Prepared& p) {
  std::ostringstream x;
  std::set<std::string> names;
  for (const auto& b : scene.bodies) names.insert(b.name);
  std::string root = "world";
  while (names.count(root)) root += "_";
  x << "<?xml version=\"1.0\"?>\n";
  x << "<robot name=\"" << xmlEscape(scene.name) << "\">\n";
  x << "  <!-- "
    << commentText("written by Poise " + std::string(kVersion) + " from scene \"" + scene.name +
                   "\"; SI units, z up; fixed bodies are welded to \"" + root + "\", movable ones float")
    << " -->\n";
  if (!scene.settings.frictionPairs.empty()) {
    x << "  <!-- "
      << commentText(
             "URDF has no friction per material pair; each link's <gazebo> mu is its material "
             "against itself. The scene's pairs:");
    for (const auto& f : scene.settings.frictionPairs)
      x << commentText(" " + f.materialA + "/" + f.materialB + " " + num(f.mu) + ";");
    x << commentText(" any other pair " + num(scene.settings.defaultFriction)) << " -->\n";
  }
  x << "  <link name=\"" << xmlEscape(root) << "\"/>\n";
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const BodySpec& b = scene.bodies[i];
    const std::string name = xmlEscape(b.name);
    x << "  <link name=\"" << name << "\">\n";
    if (!b.fixed) {
      const MassProperties& m = p.geometry[i].mass;
      const Eigen::Matrix3d& I = m.inertia;
      x << "    <inertial>\n      <origin xyz=\"" << vec(m.centerOfMass) << "\" rpy=\"0 0 0\"/>\n"
        << "      <mass value=\"" << num(m.mass) << "\"/>\n"
        << "      <inertia ixx=\"" << num(I(0, 0)) << "\" ixy=\"" << num(I(0, 1)) << "\" ixz=\"" << num(I(0, 2))
        << "\" iyy=\"" << num(I(1, 1)) << "\" iyz=\"" << num(I(1, 2)) << "\" izz=\"" << num(I(2, 2)) << "\"/>\n"
        << "    </inertial>\n";
    }
    // one visual and one collision element per geom (a compound body's parts, each at its pose in the link)
    for (const Geom& g : p.geoms[i]) {
      const std::string shape =
          g.box ? "<box size=\"" + vec(g.size) + "\"/>" : "<mesh filename=\"" + xmlEscape(g.meshFile) + "\"/>";
      const std::string origin =
          g.posed ? "      <origin xyz=\"" + vec(g.X_BG.position) + "\" rpy=\"" + rpy(g.X_BG.orientation) + "\"/>\n"
                  : "";
      x << "    <visual>\n"
        << origin << "      <geometry>" << shape << "</geometry>\n      <material name=\"" << name
        << "_colour\"><color rgba=\"" << rgba(b.color) << "\"/></material>\n    </visual>\n";
      x << "    <collision>\n" << origin << "      <geometry>" << shape << "</geometry>\n    </collision>\n";
    }
    x << "  </link>\n";
    x << "  <joint name=\"" << name << (b.fixed ? "_weld" : "_free") << "\" type=\"" << (b.fixed ? "fixed" : "floating")
      << "\">\n    <parent link=\"" << xmlEscape(root) << "\"/>\n    <child link=\"" << name << "\"/>\n"
      << "    <origin xyz=\"" << vec(b.X_WB.position) << "\" rpy=\"" << rpy(b.X_WB.orientation) << "\"/>\n  </joint>\n";
    const double mu = scene.settings.friction(b.material, b.material);
    x << "  <gazebo reference=\"" << name << "\"><mu1>" << num(mu) << "</mu1><mu2>" << num(mu) << "</mu2></gazebo>\n";
  }
  x << "</robot>\n";
  return x.str();
}

void appendLe32(std::string& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out += static_cast<char>((v >> (8 * k)) & 0xff);
}
void appendFloat(std::string& out, double v) {
  const float f = static_cast<float>(v);
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  appendLe32(out, bits);
}

}  // namespace

ExportFormat exportFormatFromName(const std::string& name) {
  if (name == "mjcf") return ExportFormat::Mjcf;
  if (name == "urdf") return ExportFormat::Urdf;
  throw std::invalid_argument("unknown export format \"" + name + "\"; expected mjcf or urdf");
}

SceneSpec withPlacedObject(const SceneSpec& scene, const BodySpec& object, const std::string& objectBaseDirectory,
                           const Pose& X_WO) {
  SceneSpec out = scene;
  BodySpec placed = object;
  placed.fixed = false;
  placed.X_WB = X_WO;
  if (placed.shape.kind == ShapeSpec::Kind::Mesh) {
    const std::string resolved = resolvePath(objectBaseDirectory, placed.shape.meshFile);
    placed.shape.meshFile = std::filesystem::absolute(resolved).lexically_normal().string();
  }
  std::string name = placed.name.empty() ? "object" : placed.name;
  for (int k = 2; out.findBody(name) >= 0; ++k)
    name = (placed.name.empty() ? "object" : placed.name) + "_" + std::to_string(k);
  placed.name = name;
  out.bodies.push_back(placed);
  return out;
}

Export exportScene(const SceneSpec& scene, ExportFormat format, const std::string& meshFolder,
                   const MujocoSettings& settings) {
  Prepared p = prepare(scene, meshFolder);
  Export e;
  e.document = format == ExportFormat::Mjcf ? mjcf(scene, p, settings) : urdf(scene, p);
  e.files = std::move(p.files);
  return e;
}

std::string meshFolderFor(const std::string& path) { return std::filesystem::path(path).stem().string() + "_meshes"; }

void writeExport(const Export& e, const std::string& path) {
  const std::filesystem::path folder = std::filesystem::path(parentDirectory(path));
  // every refusal (an input mesh among the targets, a folder, a broken link) before the first file is written
  const auto targetOf = [&](const std::string& relative) {
    return folder == "." ? std::filesystem::path(relative) : folder / relative;  // named as the user would
  };
  checkWritable(path);
  for (const auto& f : e.files) checkWritable(targetOf(f.relativePath).string());
  for (const auto& f : e.files) {
    const std::filesystem::path target = targetOf(f.relativePath);
    std::error_code ec;
    if (!target.parent_path().empty()) std::filesystem::create_directories(target.parent_path(), ec);
    if (ec) throw InputError(target.parent_path().string(), "cannot create the mesh folder: " + ec.message());
    writeFileAtomically(target.string(), f.content);
  }
  writeFileAtomically(path, e.document);
}

std::string binaryStl(const TriangleMesh& mesh, const std::string& header) {
  std::string out(80, '\0');
  std::memcpy(out.data(), header.data(), std::min<std::size_t>(header.size(), 80));
  // an ASCII STL starts with "solid": a binary header must not
  if (out.compare(0, 5, "solid") == 0) out[0] = 'S';
  appendLe32(out, static_cast<std::uint32_t>(mesh.triangles.size()));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3d nrm = mesh.triangleNormal(t);
    for (int k = 0; k < 3; ++k) appendFloat(out, nrm[k]);
    for (int v : mesh.triangles[t])
      for (int k = 0; k < 3; ++k) appendFloat(out, mesh.vertices[static_cast<std::size_t>(v)][k]);
    out += std::string(2, '\0');
  }
  return out;
}

}  // namespace poise::sim
