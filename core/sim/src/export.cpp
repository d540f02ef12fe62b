#include "poise/sim/export.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "poise/body_geometry.h"
#include "poise/file_io.h"
#include "poise/version.h"

namespace poise::sim {
namespace {

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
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
  for (unsigned char c : name) stem += (std::isalnum(c) || c == '_' || c == '-' || c == '.') ? static_cast<char>(c) : '_';
  if (stem.empty() || stem.front() == '.') stem = "body" + stem;
  std::string candidate = stem;
  for (int k = 2; !taken.insert(candidate).second; ++k) candidate = stem + "_" + std::to_string(k);
  return candidate;
}

struct Prepared {
  std::vector<BodyGeometry> geometry;
  std::vector<std::string> meshFile;  // per body: relative path of its STL, empty for a box
  std::vector<ExportedFile> files;
};

Prepared prepare(const SceneSpec& scene, const std::string& meshFolder) {
  Prepared p;
  p.geometry = makeSceneGeometry(scene);
  std::set<std::string> stems;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const BodySpec& b = scene.bodies[i];
    if (!b.fixed && !(p.geometry[i].mass.mass > 0)) {
      throw std::invalid_argument("body \"" + b.name + "\" is movable but has no mass or density: nothing to simulate");
    }
    if (b.shape.kind == ShapeSpec::Kind::Compound) {
      throw std::invalid_argument("body \"" + b.name + "\" is a compound body: the simulator export does not take "
                                  "compound bodies yet");
    }
    std::string file;
    if (b.shape.kind == ShapeSpec::Kind::Mesh) {
      file = (meshFolder.empty() ? "" : meshFolder + "/") + uniqueFileStem(b.name, stems) + ".stl";
      p.files.push_back({file, binaryStl(p.geometry[i].hull_B, "Poise: convex hull of " + b.name)});
    }
    p.meshFile.push_back(file);
  }
  return p;
}

std::string mjcf(const SceneSpec& scene, const Prepared& p, const MujocoSettings& s) {
  std::ostringstream x;
  x << "<mujoco model=\"" << xmlEscape(scene.name) << "\">\n";
  x << "  <!-- " << commentText("written by Poise " + std::string(kVersion) + " from scene \"" + scene.name + "\"") << " -->\n";
  x << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>\n";
  x << "  <option timestep=\"" << num(s.timestep) << "\" gravity=\"" << vec(scene.settings.gravity)
    << "\" cone=\"elliptic\" impratio=\"" << num(s.impratio) << "\" solver=\"Newton\" iterations=\"" << s.iterations
    << "\" tolerance=\"" << num(s.tolerance) << "\" noslip_iterations=\"" << s.noslipIterations << "\"/>\n";
  // every movable body may touch every other body; a box pair makes at most 8 contacts, 3 rows each
  std::size_t pairs = 0;
  const std::size_t n = scene.bodies.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (!scene.bodies[i].fixed || !scene.bodies[j].fixed) ++pairs;
  const std::size_t contacts = std::max<std::size_t>(100, 8 * pairs);
  x << "  <size nconmax=\"" << contacts << "\" njmax=\"" << 3 * contacts << "\"/>\n";
  bool anyMesh = false;
  for (const auto& f : p.meshFile) anyMesh |= !f.empty();
  if (anyMesh) {
    x << "  <asset>\n";
    for (std::size_t i = 0; i < n; ++i)
      if (!p.meshFile[i].empty())
        x << "    <mesh name=\"" << xmlEscape(scene.bodies[i].name) << "\" file=\"" << xmlEscape(p.meshFile[i]) << "\"/>\n";
    x << "  </asset>\n";
  }
  // contacts come only from the explicit pairs below (contype = conaffinity = 0), each with its own friction
  const auto geom = [&](std::size_t i, const std::string& pose, const std::string& indent) {
    const BodySpec& b = scene.bodies[i];
    x << indent << "<geom name=\"" << xmlEscape(b.name) << "\"";
    if (b.shape.kind == ShapeSpec::Kind::Box) {
      x << " type=\"box\" size=\"" << vec(0.5 * b.shape.size) << "\"";
    } else {
      x << " type=\"mesh\" mesh=\"" << xmlEscape(b.name) << "\"";
    }
    x << pose << " rgba=\"" << rgba(b.color) << "\" contype=\"0\" conaffinity=\"0\"/>\n";
  };
  x << "  <worldbody>\n";
  for (std::size_t i = 0; i < n; ++i) {
    const BodySpec& b = scene.bodies[i];
    const std::string pose = " pos=\"" + vec(b.X_WB.position) + "\" quat=\"" + wxyz(b.X_WB.orientation) + "\"";
    if (b.fixed) {
      geom(i, pose, "    ");
      continue;
    }
    const MassProperties& m = p.geometry[i].mass;
    const Eigen::Matrix3d& I = m.inertia;
    x << "    <body name=\"" << xmlEscape(b.name) << "\"" << pose << ">\n";
    x << "      <freejoint name=\"" << xmlEscape(b.name) << "\"/>\n";
    x << "      <inertial pos=\"" << vec(m.centerOfMass) << "\" mass=\"" << num(m.mass) << "\" fullinertia=\""
      << num(I(0, 0)) << " " << num(I(1, 1)) << " " << num(I(2, 2)) << " " << num(I(0, 1)) << " " << num(I(0, 2))
      << " " << num(I(1, 2)) << "\"/>\n";
    geom(i, "", "      ");
    x << "    </body>\n";
  }
  x << "  </worldbody>\n";
  if (pairs > 0) {
    x << "  <contact>\n";
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        const BodySpec& a = scene.bodies[i];
        const BodySpec& b = scene.bodies[j];
        if (a.fixed && b.fixed) continue;
        const double mu = scene.settings.friction(a.material, b.material);
        x << "    <pair geom1=\"" << xmlEscape(a.name) << "\" geom2=\"" << xmlEscape(b.name)
          << "\" condim=\"3\" friction=\"" << num(mu) << " " << num(mu) << " " << num(s.spin) << " 0 0\" solref=\""
          << num(s.timeConstant()) << " 1\" solimp=\"" << num(s.impedanceLow) << " " << num(s.impedanceHigh) << " "
          << num(s.impedanceWidth) << "\"/>\n";
      }
    }
    x << "  </contact>\n";
  }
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
  x << "  <!-- " << commentText("written by Poise " + std::string(kVersion) + " from scene \"" + scene.name +
                                "\"; SI units, z up; fixed bodies are welded to \"" + root +
                                "\", movable ones float") << " -->\n";
  if (!scene.settings.frictionPairs.empty()) {
    x << "  <!-- " << commentText("URDF has no friction per material pair; each link's <gazebo> mu is its material "
                                  "against itself. The scene's pairs:");
    for (const auto& f : scene.settings.frictionPairs)
      x << commentText(" " + f.materialA + "/" + f.materialB + " " + num(f.mu) + ";");
    x << commentText(" any other pair " + num(scene.settings.defaultFriction)) << " -->\n";
  }
  x << "  <link name=\"" << xmlEscape(root) << "\"/>\n";
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const BodySpec& b = scene.bodies[i];
    const std::string name = xmlEscape(b.name);
    std::string shape;
    if (b.shape.kind == ShapeSpec::Kind::Box) {
      shape = "<box size=\"" + vec(b.shape.size) + "\"/>";
    } else {
      shape = "<mesh filename=\"" + xmlEscape(p.meshFile[i]) + "\"/>";
    }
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
    x << "    <visual>\n      <geometry>" << shape << "</geometry>\n      <material name=\"" << name
      << "_colour\"><color rgba=\"" << rgba(b.color) << "\"/></material>\n    </visual>\n";
    x << "    <collision>\n      <geometry>" << shape << "</geometry>\n    </collision>\n";
    x << "  </link>\n";
    x << "  <joint name=\"" << name << (b.fixed ? "_weld" : "_free") << "\" type=\"" << (b.fixed ? "fixed" : "floating")
      << "\">\n    <parent link=\"" << xmlEscape(root) << "\"/>\n    <child link=\"" << name << "\"/>\n"
      << "    <origin xyz=\"" << vec(b.X_WB.position) << "\" rpy=\"" << rpy(b.X_WB.orientation) << "\"/>\n  </joint>\n";
    const double mu = scene.settings.friction(b.material, b.material);
    x << "  <gazebo reference=\"" << name << "\"><mu1>" << num(mu) << "</mu1><mu2>" << num(mu)
      << "</mu2></gazebo>\n";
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
  for (int k = 2; out.findBody(name) >= 0; ++k) name = (placed.name.empty() ? "object" : placed.name) + "_" + std::to_string(k);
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

std::string meshFolderFor(const std::string& path) {
  return std::filesystem::path(path).stem().string() + "_meshes";
}

void writeExport(const Export& e, const std::string& path) {
  const std::filesystem::path folder = std::filesystem::path(parentDirectory(path));
  for (const auto& f : e.files) {
    const std::filesystem::path target = folder / f.relativePath;
    std::error_code ec;
    std::filesystem::create_directories(target.parent_path(), ec);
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
