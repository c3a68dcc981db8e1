#include "io/colmap.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "io/atomic_file.h"
#include "io/read_error.h"
#include "models/corrections/brown_correction.h"
#include "models/taking/frame_model.h"
#include "models/rotation.h"

namespace uniat::io {
namespace {

namespace fs = std::filesystem;

using FK = models::FrameKernel;

// COLMAP's invalid ids (kInvalidCameraId, kInvalidImageId: uint32 max;
// kInvalidPoint3DId: uint64 max) are not valid ids.
constexpr uint64_t kMaxCameraOrImageId = std::numeric_limits<uint32_t>::max() - 1ull;
constexpr uint64_t kMaxPointId = std::numeric_limits<uint64_t>::max() - 1ull;
constexpr uint64_t kNoPoint = std::numeric_limits<uint64_t>::max();

std::string Join(const std::string& folder, const std::string& name) {
  if (folder.empty()) return name;
  return folder.back() == '/' ? folder + name : folder + "/" + name;
}

// One line of a file: its 1-based number and its whitespace-separated fields.
struct Line {
  int number = 0;
  std::vector<std::string> fields;
  bool comment = false;  // first non-blank character '#'
  bool blank = false;
};

std::vector<Line> ReadLines(const std::string& path) {
  RefuseFolder(path);
  std::ifstream in(path);
  if (!in) {
    std::string hint;
    std::string bin = path;
    if (bin.size() > 4 && bin.compare(bin.size() - 4, 4, ".txt") == 0) {
      bin.replace(bin.size() - 4, 4, ".bin");
      std::error_code ec;
      if (fs::exists(bin, ec)) {
        hint = " (the folder holds the binary model; convert it with `colmap model_converter "
               "--output_type TXT`)";
      }
    }
    throw ReadError(path, 0, "cannot open the file" + hint);
  }
  std::vector<Line> lines;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    Line line;
    line.number = number;
    std::istringstream s(text);
    for (std::string f; s >> f;) line.fields.push_back(f);
    line.blank = line.fields.empty();
    line.comment = !line.blank && line.fields[0][0] == '#';
    lines.push_back(std::move(line));
  }
  if (in.bad()) throw ReadError(path, number, "read error");
  return lines;
}

double Number(const std::string& path, int line, const std::string& text, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') {
    throw ReadError(path, line, what + ": '" + text + "' is not a number");
  }
  // ERANGE also flags subnormal results, which are finite and kept.
  if (!std::isfinite(v)) throw ReadError(path, line, what + ": '" + text + "' is not finite");
  return v;
}

// An unsigned decimal integer in [0, max].
bool ParseUnsigned(const std::string& text, uint64_t max, uint64_t* value) {
  if (text.empty() || text.size() > 20) return false;
  for (char ch : text) {
    if (ch < '0' || ch > '9') return false;
  }
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (errno == ERANGE || *end != '\0' || v > max) return false;
  *value = v;
  return true;
}

uint64_t Id(const std::string& path, int line, const std::string& text, const std::string& what,
            uint64_t max) {
  uint64_t v = 0;
  if (!ParseUnsigned(text, max, &v)) {
    throw ReadError(path, line, what + ": '" + text + "' is not an id (an integer in [0, " +
                                    std::to_string(max) + "])");
  }
  return v;
}

uint64_t Positive(const std::string& path, int line, const std::string& text, const std::string& what) {
  uint64_t v = 0;
  if (!ParseUnsigned(text, std::numeric_limits<int32_t>::max(), &v) || v == 0) {
    throw ReadError(path, line, what + ": '" + text + "' is not a positive integer");
  }
  return v;
}

// --- the camera models that are frame + Brown

struct ModelInfo {
  const char* name;
  int num_params;
  const char* params;
  bool two_focals;  // fx fy
  int radial;       // number of radial terms
  bool tangential;
};

constexpr ModelInfo kModels[] = {
    {"SIMPLE_PINHOLE", 3, "f cx cy", false, 0, false},
    {"PINHOLE", 4, "fx fy cx cy", true, 0, false},
    {"SIMPLE_RADIAL", 4, "f cx cy k", false, 1, false},
    {"RADIAL", 5, "f cx cy k1 k2", false, 2, false},
    {"OPENCV", 8, "fx fy cx cy k1 k2 p1 p2", true, 2, true},
};

const ModelInfo* FindModel(const std::string& name) {
  for (const ModelInfo& m : kModels) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

// A COLMAP camera in COLMAP's terms (normalised distortion coefficients).
struct ColmapCamera {
  uint64_t id = 0;
  int line = 0;
  const ModelInfo* model = nullptr;
  uint64_t width = 0, height = 0;
  double f = 0.0, cx = 0.0, cy = 0.0, k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;
  int block_index = -1;
};

struct ColmapImage {
  uint64_t id = 0;
  int line = 0;
  double q[4] = {1, 0, 0, 0};
  double t[3] = {0, 0, 0};
  int camera = -1;  // index into the cameras read
  std::string name;
  int points_line = 0;
  std::vector<Eigen::Vector2d> xy;
  std::vector<uint64_t> point_ids;  // kNoPoint: none
};

struct ColmapPoint {
  uint64_t id = 0;
  int line = 0;
  Eigen::Vector3d X = Eigen::Vector3d::Zero();
  std::vector<std::pair<uint64_t, uint64_t>> track;  // (IMAGE_ID, POINT2D_IDX)
};

std::vector<ColmapCamera> ReadCameras(const std::string& path) {
  std::vector<ColmapCamera> cameras;
  std::set<uint64_t> ids;
  for (const Line& line : ReadLines(path)) {
    if (line.blank || line.comment) continue;
    const auto& f = line.fields;
    const int n = line.number;
    if (f.size() < 4) {
      throw ReadError(path, n, "expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]', got " +
                                   std::to_string(f.size()) + " field(s)");
    }
    ColmapCamera c;
    c.line = n;
    c.id = Id(path, n, f[0], "CAMERA_ID", kMaxCameraOrImageId);
    if (!ids.insert(c.id).second) throw ReadError(path, n, "duplicate camera id " + std::to_string(c.id));
    c.model = FindModel(f[1]);
    if (c.model == nullptr) {
      throw ReadError(path, n, "camera model " + f[1] +
                                   " does not map onto frame + Brown (supported: SIMPLE_PINHOLE, "
                                   "PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)");
    }
    c.width = Positive(path, n, f[2], "WIDTH");
    c.height = Positive(path, n, f[3], "HEIGHT");
    const int got = static_cast<int>(f.size()) - 4;
    if (got != c.model->num_params) {
      throw ReadError(path, n, std::string("camera model ") + c.model->name + " takes " +
                                   std::to_string(c.model->num_params) + " parameters (" +
                                   c.model->params + "), got " + std::to_string(got));
    }
    std::vector<double> p;
    std::istringstream names(c.model->params);
    for (int i = 0; i < got; ++i) {
      std::string name;
      names >> name;
      p.push_back(Number(path, n, f[4 + i], name));
    }
    int k = 0;
    if (c.model->two_focals) {
      const double fx = p[0], fy = p[1];
      if (!(std::abs(fx - fy) <= 1e-9 * std::max(std::abs(fx), std::abs(fy)))) {
        std::ostringstream m;
        m << std::setprecision(17) << "camera model " << c.model->name << ": fx = " << fx
          << " and fy = " << fy
          << " differ (more than 1e-9 relative); a frame camera has one principal distance";
        throw ReadError(path, n, m.str());
      }
      c.f = 0.5 * (fx + fy);
      k = 2;
    } else {
      c.f = p[0];
      k = 1;
    }
    if (!(c.f > 0.0)) throw ReadError(path, n, "the focal length must be > 0");
    c.cx = p[k];
    c.cy = p[k + 1];
    k += 2;
    if (c.model->radial >= 1) c.k1 = p[k++];
    if (c.model->radial >= 2) c.k2 = p[k++];
    if (c.model->tangential) {
      c.p1 = p[k++];
      c.p2 = p[k++];
    }
    cameras.push_back(c);
  }
  return cameras;
}

std::vector<ColmapImage> ReadImages(const std::string& path, const std::vector<ColmapCamera>& cameras,
                                    std::vector<std::string>* warnings) {
  std::map<uint64_t, int> camera_index;
  for (int i = 0; i < static_cast<int>(cameras.size()); ++i) camera_index[cameras[i].id] = i;
  const std::vector<Line> lines = ReadLines(path);
  std::vector<ColmapImage> images;
  std::set<uint64_t> ids;
  std::map<std::string, int> names;  // name -> line
  int not_unit = 0;
  for (size_t l = 0; l < lines.size(); ++l) {
    const Line& line = lines[l];
    if (line.blank || line.comment) continue;
    const auto& f = line.fields;
    const int n = line.number;
    if (f.size() != 10) {
      throw ReadError(path, n,
                      "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME', got " +
                          std::to_string(f.size()) + " field(s)" +
                          (f.size() > 10 ? " (an image NAME cannot contain blanks)" : ""));
    }
    ColmapImage im;
    im.line = n;
    im.id = Id(path, n, f[0], "IMAGE_ID", kMaxCameraOrImageId);
    if (!ids.insert(im.id).second) throw ReadError(path, n, "duplicate image id " + std::to_string(im.id));
    const char* qn[4] = {"QW", "QX", "QY", "QZ"};
    const char* tn[3] = {"TX", "TY", "TZ"};
    for (int i = 0; i < 4; ++i) im.q[i] = Number(path, n, f[1 + i], qn[i]);
    for (int i = 0; i < 3; ++i) im.t[i] = Number(path, n, f[5 + i], tn[i]);
    const double norm = std::sqrt(im.q[0] * im.q[0] + im.q[1] * im.q[1] + im.q[2] * im.q[2] + im.q[3] * im.q[3]);
    if (!(norm > 0.0) || !std::isfinite(norm)) {
      throw ReadError(path, n, "image " + std::to_string(im.id) + ": the quaternion QW QX QY QZ must have a non-zero, finite norm");
    }
    if (std::abs(norm - 1.0) > 1e-6) ++not_unit;
    for (double& v : im.q) v /= norm;
    const uint64_t camera_id = Id(path, n, f[8], "CAMERA_ID", kMaxCameraOrImageId);
    const auto c = camera_index.find(camera_id);
    if (c == camera_index.end()) {
      throw ReadError(path, n, "image " + std::to_string(im.id) + " refers to camera " +
                                   std::to_string(camera_id) + ", which cameras.txt does not have");
    }
    im.camera = c->second;
    im.name = f[9];
    const auto seen = names.emplace(im.name, n);
    if (!seen.second) {
      throw ReadError(path, n, "duplicate image name '" + im.name + "' (also on line " +
                                   std::to_string(seen.first->second) + ")");
    }
    // The POINTS2D line is the next line, whatever it holds (as COLMAP reads it).
    if (l + 1 >= lines.size()) {
      throw ReadError(path, n, "image " + std::to_string(im.id) +
                                   ": the POINTS2D line is missing (end of file)");
    }
    const Line& points = lines[++l];
    im.points_line = points.number;
    const int pn = points.number;
    if (points.comment) {
      throw ReadError(path, pn, "expected the POINTS2D line of image " + std::to_string(im.id) +
                                    " (line " + std::to_string(n) + "), got a comment");
    }
    const auto& pf = points.fields;
    if (pf.size() % 3 != 0) {
      throw ReadError(path, pn, "POINTS2D of image " + std::to_string(im.id) +
                                    ": expected (X Y POINT3D_ID) triples, got " +
                                    std::to_string(pf.size()) + " field(s)");
    }
    const size_t count = pf.size() / 3;
    im.xy.reserve(count);
    im.point_ids.reserve(count);
    for (size_t i = 0; i < count; ++i) {
      const std::string where = "POINTS2D entry " + std::to_string(i) + " of image " + std::to_string(im.id);
      const double x = Number(path, pn, pf[3 * i], where + ": X");
      const double y = Number(path, pn, pf[3 * i + 1], where + ": Y");
      im.xy.emplace_back(x, y);
      const std::string& id = pf[3 * i + 2];
      im.point_ids.push_back(id == "-1" ? kNoPoint : Id(path, pn, id, where + ": POINT3D_ID (or -1)", kMaxPointId));
    }
    images.push_back(std::move(im));
  }
  if (not_unit > 0) {
    warnings->push_back(path + ": " + std::to_string(not_unit) +
                        " image quaternion(s) are not of unit norm (more than 1e-6); normalised");
  }
  return images;
}

std::vector<ColmapPoint> ReadPoints(const std::string& path) {
  std::vector<ColmapPoint> points;
  std::set<uint64_t> ids;
  for (const Line& line : ReadLines(path)) {
    if (line.blank || line.comment) continue;
    const auto& f = line.fields;
    const int n = line.number;
    if (f.size() < 8 || (f.size() - 8) % 2 != 0) {
      throw ReadError(path, n, "expected 'POINT3D_ID X Y Z R G B ERROR TRACK[]' with (IMAGE_ID "
                               "POINT2D_IDX) pairs, got " + std::to_string(f.size()) + " field(s)");
    }
    ColmapPoint p;
    p.line = n;
    p.id = Id(path, n, f[0], "POINT3D_ID", kMaxPointId);
    if (!ids.insert(p.id).second) throw ReadError(path, n, "duplicate point id " + std::to_string(p.id));
    p.X = Eigen::Vector3d(Number(path, n, f[1], "X"), Number(path, n, f[2], "Y"), Number(path, n, f[3], "Z"));
    const char* rgb[3] = {"R", "G", "B"};
    for (int i = 0; i < 3; ++i) {
      uint64_t v = 0;
      if (!ParseUnsigned(f[4 + i], 255, &v)) {
        throw ReadError(path, n, std::string(rgb[i]) + ": '" + f[4 + i] + "' is not a colour value (0 to 255)");
      }
    }
    Number(path, n, f[7], "ERROR");  // not used, but it must be a number
    for (size_t i = 8; i < f.size(); i += 2) {
      const std::string where = "track element " + std::to_string((i - 8) / 2);
      const uint64_t image = Id(path, n, f[i], where + ": IMAGE_ID", kMaxCameraOrImageId);
      const uint64_t idx = Id(path, n, f[i + 1], where + ": POINT2D_IDX", std::numeric_limits<uint32_t>::max());
      p.track.emplace_back(image, idx);
    }
    points.push_back(std::move(p));
  }
  return points;
}

// Tracks and POINTS2D entries must describe the same observations.
void CrossCheck(const std::string& images_path, const std::string& points_path,
                const std::vector<ColmapImage>& images, const std::vector<ColmapPoint>& points,
                const std::unordered_map<uint64_t, int>& point_index) {
  std::unordered_map<uint64_t, int> image_index;
  for (int j = 0; j < static_cast<int>(images.size()); ++j) image_index[images[j].id] = j;
  std::vector<int> refs(points.size(), 0);
  for (const ColmapImage& im : images) {
    for (size_t i = 0; i < im.point_ids.size(); ++i) {
      if (im.point_ids[i] == kNoPoint) continue;
      const auto p = point_index.find(im.point_ids[i]);
      if (p == point_index.end()) {
        throw ReadError(images_path, im.points_line,
                        "image " + std::to_string(im.id) + " POINT2D_IDX " + std::to_string(i) +
                            " refers to 3-D point " + std::to_string(im.point_ids[i]) +
                            ", which points3D.txt does not have");
      }
      ++refs[p->second];
    }
  }
  for (size_t k = 0; k < points.size(); ++k) {
    const ColmapPoint& p = points[k];
    const std::string who = "track of point " + std::to_string(p.id);
    std::set<std::pair<uint64_t, uint64_t>> seen;
    for (const auto& [image_id, idx] : p.track) {
      const auto j = image_index.find(image_id);
      if (j == image_index.end()) {
        throw ReadError(points_path, p.line, who + ": image " + std::to_string(image_id) +
                                                 " is not in images.txt");
      }
      const ColmapImage& im = images[j->second];
      if (idx >= im.point_ids.size()) {
        throw ReadError(points_path, p.line,
                        who + ": image " + std::to_string(image_id) + " has no POINT2D_IDX " +
                            std::to_string(idx) + " (its POINTS2D, images.txt:" +
                            std::to_string(im.points_line) + ", has " +
                            std::to_string(im.point_ids.size()) + " entries)");
      }
      if (im.point_ids[idx] != p.id) {
        throw ReadError(points_path, p.line,
                        who + ": image " + std::to_string(image_id) + " POINT2D_IDX " +
                            std::to_string(idx) + " belongs to " +
                            (im.point_ids[idx] == kNoPoint ? std::string("no 3-D point (-1)")
                                                           : "3-D point " + std::to_string(im.point_ids[idx])) +
                            " in images.txt:" + std::to_string(im.points_line));
      }
      if (!seen.emplace(image_id, idx).second) {
        throw ReadError(points_path, p.line, who + " lists image " + std::to_string(image_id) +
                                                 " POINT2D_IDX " + std::to_string(idx) + " twice");
      }
    }
    // Every element is a distinct entry pointing back at p; p's entries
    // outnumber them if one is missing from the track.
    if (static_cast<int>(p.track.size()) != refs[k]) {
      for (const ColmapImage& im : images) {
        for (size_t i = 0; i < im.point_ids.size(); ++i) {
          if (im.point_ids[i] == p.id && seen.count({im.id, i}) == 0) {
            throw ReadError(images_path, im.points_line,
                            "image " + std::to_string(im.id) + " POINT2D_IDX " + std::to_string(i) +
                                " refers to 3-D point " + std::to_string(p.id) +
                                ", whose track (points3D.txt:" + std::to_string(p.line) +
                                ") does not list it");
          }
        }
      }
    }
  }
}

// R(q) row-major, as models::RotationFromQuaternion (Hamilton, w first).
void Rotation(const double* q, double* R) { models::RotationFromQuaternion(q, R); }

// --- writing

// The ids of one kind as COLMAP ids: the uniat ids if all are distinct
// unsigned integers in [0, max], else 1, 2, 3 ...
std::vector<uint64_t> ColmapIds(const std::vector<std::string>& ids, uint64_t max) {
  std::vector<uint64_t> out(ids.size());
  std::set<uint64_t> seen;
  bool ok = true;
  for (size_t i = 0; i < ids.size() && ok; ++i) {
    ok = ParseUnsigned(ids[i], max, &out[i]) && seen.insert(out[i]).second;
  }
  if (!ok) {
    for (size_t i = 0; i < ids.size(); ++i) out[i] = i + 1;
  }
  return out;
}

bool Close(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }

// An extent side as an integer number of pixels: the integer if it is one to
// 1e-9 relative, else rounded up.
uint64_t Pixels(double size) {
  const double r = std::round(size);
  if (std::abs(size - r) <= 1e-9 * std::max(1.0, size)) return static_cast<uint64_t>(std::max(1.0, r));
  return static_cast<uint64_t>(std::max(1.0, std::ceil(size)));
}

struct CameraOut {
  bool used = false;
  int first_image = -1;
  double xmin = 0.0, ymax = 0.0;  // COLMAP's origin in observed coordinates
  uint64_t width = 1, height = 1;
  double umin = 0, umax = 0, vmin = 0, vmax = 0;
  bool any_observation = false;
};

}  // namespace

Project ReadColmap(const std::string& folder, std::vector<std::string>* image_names) {
  const std::string cameras_path = Join(folder, "cameras.txt");
  const std::string images_path = Join(folder, "images.txt");
  const std::string points_path = Join(folder, "points3D.txt");
  Project project;
  project.path = folder;
  project.input_files = {cameras_path, images_path, points_path};
  project.block.observation_file = images_path;
  std::vector<ColmapCamera> cameras = ReadCameras(cameras_path);
  const std::vector<ColmapImage> images = ReadImages(images_path, cameras, &project.warnings);
  const std::vector<ColmapPoint> points = ReadPoints(points_path);
  std::unordered_map<uint64_t, int> point_index;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) point_index[points[i].id] = i;
  CrossCheck(images_path, points_path, images, points, point_index);

  for (const char* rig_file : {"rigs.txt", "frames.txt"}) {
    std::error_code ec;
    if (fs::exists(Join(folder, rig_file), ec)) {
      project.warnings.push_back(Join(folder, rig_file) +
                                 ": not read; rig constraints are dropped and every image is adjusted on its own");
      break;
    }
  }

  adjust::Block& block = project.block;
  // Cameras: those an image uses, in cameras.txt order.
  std::vector<bool> used(cameras.size(), false);
  for (const ColmapImage& im : images) used[im.camera] = true;
  for (size_t i = 0; i < cameras.size(); ++i) {
    ColmapCamera& c = cameras[i];
    if (!used[i]) {
      project.warnings.push_back(cameras_path + ":" + std::to_string(c.line) + ": camera " +
                                 std::to_string(c.id) + " is used by no image; dropped");
      continue;
    }
    c.block_index = static_cast<int>(block.cameras.size());
    adjust::Camera camera;
    camera.id = std::to_string(c.id);
    camera.unit = "px";
    camera.has_extent = true;
    camera.extent = Eigen::Vector4d(0.0, -static_cast<double>(c.height), static_cast<double>(c.width), 0.0);
    // COLMAP's bundle adjuster refines the focal length and the distortion
    // ("extra") parameters by default, not the principal point.
    camera.freedom.free = {"c"};
    if (c.model->radial >= 1) camera.freedom.free.push_back("k1");
    if (c.model->radial >= 2) camera.freedom.free.push_back("k2");
    if (c.model->tangential) {
      camera.freedom.free.push_back("p1");
      camera.freedom.free.push_back("p2");
    }
    block.cameras.push_back(camera);
  }

  auto F = std::make_shared<models::FrameModel>();
  std::shared_ptr<const models::ImageCorrection> brown = models::MakeBrownCorrection();
  if (image_names != nullptr) image_names->clear();
  for (int j = 0; j < static_cast<int>(images.size()); ++j) {
    const ColmapImage& im = images[j];
    const ColmapCamera& c = cameras[im.camera];
    double Rc[9];
    Rotation(im.q, Rc);
    std::vector<double> p(FK::kNumParams);
    // X0 = −R_cᵀ t.
    for (int i = 0; i < 3; ++i) p[FK::kX0 + i] = -(Rc[i] * im.t[0] + Rc[3 + i] * im.t[1] + Rc[6 + i] * im.t[2]);
    // R_object_from_image = R_cᵀ·diag(1, −1, −1): q_ours = q_c⁻¹ ⊗ (0, 1, 0, 0)
    // (a half turn about x) = (qx, qw, −qz, qy).
    p[FK::kQw] = im.q[1];
    p[FK::kQx] = im.q[0];
    p[FK::kQy] = -im.q[3];
    p[FK::kQz] = im.q[2];
    p[FK::kC] = c.f;
    p[FK::kXpH] = c.cx;
    p[FK::kYpH] = -c.cy;
    std::vector<models::Stage<models::ImageCorrection>> G;
    if (c.model->radial > 0 || c.model->tangential) {
      const double f2 = c.f * c.f;
      G.push_back({brown, {c.cx, -c.cy, c.k1 / f2, c.k2 / (f2 * f2), 0.0, c.p2 / c.f, -c.p1 / c.f}});
      // Finite numbers can still make no camera (f = 1e-300: k1/f² = inf).
      for (const double x : G[0].params) {
        if (!std::isfinite(x)) {
          std::ostringstream m;
          m << "camera " << c.id << ": its distortion divided by f (k1/f², k2/f⁴, p/f) is not finite (f = "
            << c.f << ")";
          throw ReadError(cameras_path, c.line, m.str());
        }
      }
    }
    for (const double x : p) {
      if (!std::isfinite(x)) {
        throw ReadError(images_path, im.line, "image " + std::to_string(im.id) +
                                                  ": its pose gives no finite projection centre");
      }
    }
    adjust::Image image;
    image.id = std::to_string(im.id);
    image.camera = c.block_index;
    image.chain = models::ImageChain({}, {F, p}, std::move(G));
    block.images.push_back(std::move(image));
    if (image_names != nullptr) image_names->push_back(im.name);
    bool any = false;
    for (size_t i = 0; i < im.point_ids.size(); ++i) {
      if (im.point_ids[i] == kNoPoint) continue;
      any = true;
      adjust::Observation o;
      o.image = j;
      o.point = point_index.at(im.point_ids[i]);
      o.xp = Eigen::Vector2d(im.xy[i].x(), -im.xy[i].y());
      o.sigma = Eigen::Vector2d::Ones();
      o.line = im.points_line;
      block.observations.push_back(o);
    }
    // As the project reader: an image without observations has nothing to
    // determine it (redundancy < 0, σ NaN) and would reach the adjustment
    // without a table to build. Refused at its line.
    if (!any) {
      throw ReadError(images_path, im.line,
                      "image '" + std::to_string(im.id) + "' has no observations (its POINTS2D line, " +
                          std::to_string(im.points_line) + ", has no entry with a 3-D point)");
    }
  }

  block.points.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    block.points[i].id = std::to_string(points[i].id);
    block.points[i].Xbar = points[i].X;
  }
  if (!block.points.empty()) {
    block.height_min = block.height_max = block.points[0].Xbar[2];
    for (const auto& pt : block.points) {
      block.height_min = std::min(block.height_min, pt.Xbar[2]);
      block.height_max = std::max(block.height_max, pt.Xbar[2]);
    }
  }
  block.table_options.tolerance = 0.0;  // the unit's default (0.001 px)

  int behind = 0;
  for (const auto& o : block.observations) {
    if (!block.images[o.image].chain.InFront(block.points[o.point].Xbar)) ++behind;
  }
  if (behind > 0) {
    project.warnings.push_back(points_path + ": " + std::to_string(behind) +
                               " observation(s) have their point behind the camera (z_cam <= 0); kept");
  }
  return project;
}

Project ReadColmap(const std::string& folder) { return ReadColmap(folder, nullptr); }

void WriteColmap(const std::string& folder, const adjust::Block& block,
                 const std::vector<std::string>& image_names) {
  auto fail = [&](const std::string& message) { throw std::runtime_error(folder + ": " + message); };
  const int num_images = static_cast<int>(block.images.size());
  const int num_points = static_cast<int>(block.points.size());
  if (!image_names.empty() && static_cast<int>(image_names.size()) != num_images) {
    fail(std::to_string(image_names.size()) + " image name(s) for " + std::to_string(num_images) + " image(s)");
  }
  std::vector<std::string> names(num_images);
  {
    std::set<std::string> seen;
    for (int j = 0; j < num_images; ++j) {
      names[j] = image_names.empty() ? block.images[j].id : image_names[j];
      const bool blank = std::any_of(names[j].begin(), names[j].end(),
                                     [](char ch) { return std::isspace(static_cast<unsigned char>(ch)) != 0; });
      if (names[j].empty() || blank) fail("image " + block.images[j].id + ": the NAME '" + names[j] + "' is empty or has blanks");
      if (!seen.insert(names[j]).second) fail("image " + block.images[j].id + ": duplicate NAME '" + names[j] + "'");
    }
  }

  // Check the chains, and that the images of a camera agree.
  std::vector<CameraOut> cams(block.cameras.size());
  for (int j = 0; j < num_images; ++j) {
    const adjust::Image& image = block.images[j];
    const std::string who = "image " + image.id;
    const auto& chain = image.chain;
    if (!chain.U().empty()) fail(who + ": COLMAP has no object-system transform (U must be empty)");
    if (chain.F().model == nullptr || chain.F().model->name() != FK::kName) fail(who + ": the taking model is not frame");
    if (chain.G().size() > 1 || (chain.G().size() == 1 && chain.G()[0].model->name() != "brown")) {
      fail(who + ": the image corrections are not (at most) one brown");
    }
    if (image.camera < 0 || image.camera >= static_cast<int>(block.cameras.size())) fail(who + ": no camera");
    const adjust::Camera& camera = block.cameras[image.camera];
    if (camera.unit != "px") fail(who + ": camera " + camera.id + " has unit " + camera.unit + "; COLMAP needs px");
    const auto& p = chain.F().params;
    if (!chain.G().empty()) {
      const auto& g = chain.G()[0].params;
      if (g[4] != 0.0) fail(who + ": COLMAP's models have no k3 (brown k3 = " + std::to_string(g[4]) + ")");
      if (!Close(g[0], p[FK::kXpH]) || !Close(g[1], p[FK::kYpH])) {
        fail(who + ": the brown distortion centre is not the principal point");
      }
    }
    CameraOut& out = cams[image.camera];
    if (!out.used) {
      out.used = true;
      out.first_image = j;
      continue;
    }
    const auto& first = block.images[out.first_image].chain;
    const auto& q = first.F().params;
    bool same = Close(p[FK::kC], q[FK::kC]) && Close(p[FK::kXpH], q[FK::kXpH]) && Close(p[FK::kYpH], q[FK::kYpH]);
    const std::vector<double> zero(models::BrownKernel::kNumParams, 0.0);
    const auto& g = chain.G().empty() ? zero : chain.G()[0].params;
    const auto& h = first.G().empty() ? zero : first.G()[0].params;
    for (int i = 2; i < models::BrownKernel::kNumParams; ++i) same = same && Close(g[i], h[i]);
    if (!same) {
      fail(who + ": its interior orientation or distortion differs from image " +
           block.images[out.first_image].id + " of the same camera " + camera.id);
    }
  }
  for (const auto& o : block.observations) {
    if (o.image < 0 || o.image >= num_images || o.point < 0 || o.point >= num_points) {
      fail("an observation refers to an image or point that does not exist");
    }
    CameraOut& out = cams[block.images[o.image].camera];
    const double u = o.xp[0], v = -o.xp[1];
    if (!out.any_observation) {
      out.umin = out.umax = u;
      out.vmin = out.vmax = v;
      out.any_observation = true;
    }
    out.umin = std::min(out.umin, u);
    out.umax = std::max(out.umax, u);
    out.vmin = std::min(out.vmin, v);
    out.vmax = std::max(out.vmax, v);
  }
  for (size_t k = 0; k < cams.size(); ++k) {
    CameraOut& out = cams[k];
    const adjust::Camera& camera = block.cameras[k];
    if (!out.used) continue;
    if (camera.has_extent) {
      const Eigen::Vector4d& e = camera.extent;
      if (!(e[2] > e[0]) || !(e[3] > e[1])) fail("camera " + camera.id + ": its extent is empty");
      out.xmin = e[0];
      out.ymax = e[3];
      out.width = Pixels(e[2] - e[0]);
      out.height = Pixels(e[3] - e[1]);
    } else {
      // No format (BAL): COLMAP's coordinates are the observed ones, the size
      // that of the observations' bounding box.
      out.xmin = 0.0;
      out.ymax = 0.0;
      out.width = out.any_observation ? Pixels(out.umax - out.umin) : 1;
      out.height = out.any_observation ? Pixels(out.vmax - out.vmin) : 1;
    }
  }

  std::vector<std::string> ids;
  for (const auto& c : block.cameras) ids.push_back(c.id);
  const std::vector<uint64_t> camera_ids = ColmapIds(ids, kMaxCameraOrImageId);
  ids.clear();
  for (const auto& im : block.images) ids.push_back(im.id);
  const std::vector<uint64_t> image_ids = ColmapIds(ids, kMaxCameraOrImageId);
  ids.clear();
  for (const auto& pt : block.points) ids.push_back(pt.id);
  const std::vector<uint64_t> point_ids = ColmapIds(ids, kMaxPointId);

  // cameras.txt
  std::ostringstream cameras;
  cameras << std::setprecision(17);
  int num_cameras = 0;
  for (const auto& c : cams) num_cameras += c.used ? 1 : 0;
  cameras << "# Camera list with one line of data per camera:\n"
             "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
             "# Number of cameras: "
          << num_cameras << "\n";
  for (size_t k = 0; k < cams.size(); ++k) {
    const CameraOut& out = cams[k];
    if (!out.used) continue;
    const auto& chain = block.images[out.first_image].chain;
    const auto& p = chain.F().params;
    const double f = p[FK::kC];
    const double cx = p[FK::kXpH] - out.xmin;
    const double cy = out.ymax - p[FK::kYpH];
    double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;  // COLMAP's (normalised)
    if (!chain.G().empty()) {
      const auto& g = chain.G()[0].params;
      k1 = g[2] * f * f;
      k2 = g[3] * f * f * f * f;
      p1 = -f * g[6];  // p2_ours = −p1/f
      p2 = f * g[5];   // p1_ours = p2/f
    }
    cameras << camera_ids[k] << " ";
    if (p1 != 0.0 || p2 != 0.0) {
      cameras << "OPENCV " << out.width << " " << out.height << " " << f << " " << f << " " << cx << " " << cy
              << " " << k1 << " " << k2 << " " << p1 << " " << p2;
    } else if (k2 != 0.0) {
      cameras << "RADIAL " << out.width << " " << out.height << " " << f << " " << cx << " " << cy << " " << k1
              << " " << k2;
    } else if (k1 != 0.0) {
      cameras << "SIMPLE_RADIAL " << out.width << " " << out.height << " " << f << " " << cx << " " << cy << " "
              << k1;
    } else {
      cameras << "SIMPLE_PINHOLE " << out.width << " " << out.height << " " << f << " " << cx << " " << cy;
    }
    cameras << "\n";
  }

  // images.txt, with each image's POINTS2D in observation order.
  std::vector<std::vector<int>> image_observations(num_images);
  for (int k = 0; k < static_cast<int>(block.observations.size()); ++k) {
    image_observations[block.observations[k].image].push_back(k);
  }
  std::vector<std::vector<std::pair<int, int>>> tracks(num_points);  // (image, POINT2D_IDX)
  std::vector<double> error_sum(num_points, 0.0);
  std::vector<bool> error_ok(num_points, true);
  std::ostringstream images;
  images << std::setprecision(17);
  images << "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
            "# Number of images: "
         << num_images << ", mean observations per image: "
         << (num_images > 0 ? static_cast<double>(block.observations.size()) / num_images : 0.0) << "\n";
  for (int j = 0; j < num_images; ++j) {
    const adjust::Image& image = block.images[j];
    const CameraOut& out = cams[image.camera];
    const auto& p = image.chain.F().params;
    // q_c = (b, a, d, −c) of q_ours = (a, b, c, d), the inverse of the reader's map.
    const double qn = std::sqrt(p[FK::kQw] * p[FK::kQw] + p[FK::kQx] * p[FK::kQx] + p[FK::kQy] * p[FK::kQy] +
                                p[FK::kQz] * p[FK::kQz]);
    const double qc[4] = {p[FK::kQx] / qn, p[FK::kQw] / qn, p[FK::kQz] / qn, -p[FK::kQy] / qn};
    double Rc[9];
    Rotation(qc, Rc);
    double t[3];
    for (int i = 0; i < 3; ++i) {
      t[i] = -(Rc[3 * i] * p[FK::kX0] + Rc[3 * i + 1] * p[FK::kY0] + Rc[3 * i + 2] * p[FK::kZ0]);
    }
    images << image_ids[j] << " " << qc[0] << " " << qc[1] << " " << qc[2] << " " << qc[3] << " " << t[0] << " "
           << t[1] << " " << t[2] << " " << camera_ids[image.camera] << " " << names[j] << "\n";
    const auto& list = image_observations[j];
    for (size_t i = 0; i < list.size(); ++i) {
      const adjust::Observation& o = block.observations[list[i]];
      if (i > 0) images << " ";
      images << o.xp[0] - out.xmin << " " << out.ymax - o.xp[1] << " " << point_ids[o.point];
      tracks[o.point].emplace_back(j, static_cast<int>(i));
      Eigen::Vector2d xpk;
      if (image.chain.Project(block.points[o.point].Xbar, &xpk)) {
        error_sum[o.point] += (xpk - o.xp).norm();
      } else {
        error_ok[o.point] = false;
      }
    }
    images << "\n";
  }

  // points3D.txt
  std::ostringstream points;
  points << std::setprecision(17);
  double mean_track = 0.0;
  for (const auto& t : tracks) mean_track += static_cast<double>(t.size());
  if (num_points > 0) mean_track /= num_points;
  points << "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: "
         << num_points << ", mean track length: " << mean_track << "\n";
  for (int i = 0; i < num_points; ++i) {
    const auto& X = block.points[i].Xbar;
    const double error = tracks[i].empty() || !error_ok[i] ? -1.0 : error_sum[i] / tracks[i].size();
    points << point_ids[i] << " " << X[0] << " " << X[1] << " " << X[2] << " 0 0 0 " << error;
    for (const auto& [j, idx] : tracks[i]) points << " " << image_ids[j] << " " << idx;
    points << "\n";
  }

  std::error_code ec;
  fs::create_directories(folder, ec);
  WriteFileAtomically(Join(folder, "cameras.txt"), cameras.str());
  WriteFileAtomically(Join(folder, "images.txt"), images.str());
  WriteFileAtomically(Join(folder, "points3D.txt"), points.str());
}

void WriteColmap(const std::string& folder, const adjust::Block& block) {
  WriteColmap(folder, block, {});
}

}  // namespace uniat::io
