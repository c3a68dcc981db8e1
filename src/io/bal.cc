#include "io/bal.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <ceres/rotation.h>

#include "io/atomic_file.h"
#include "io/read_error.h"
#include "models/corrections/brown_correction.h"
#include "models/taking/frame_model.h"
#include "models/rotation.h"

namespace uniat::io {
namespace {

// Whitespace tokens with their line numbers.
class Tokens {
 public:
  explicit Tokens(const std::string& path) : path_(path) {
    RefuseFolder(path);
    in_.open(path);
    if (!in_) throw ReadError(path, 0, "cannot open the file");
  }
  std::string Next(const std::string& what) {
    while (fields_.empty() || pos_ >= fields_.size()) {
      std::string line;
      if (!std::getline(in_, line)) throw ReadError(path_, line_, "unexpected end of file: expected " + what);
      ++line_;
      std::istringstream s(line);
      fields_.clear();
      pos_ = 0;
      for (std::string f; s >> f;) fields_.push_back(f);
    }
    return fields_[pos_++];
  }
  double Number(const std::string& what) {
    const std::string t = Next(what);
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0') throw ReadError(path_, line_, what + ": '" + t + "' is not a number");
    if (!std::isfinite(v)) throw ReadError(path_, line_, what + ": '" + t + "' is not finite");
    return v;
  }
  int Integer(const std::string& what, int min, int max) {
    const std::string t = Next(what);
    char* end = nullptr;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0') throw ReadError(path_, line_, what + ": '" + t + "' is not an integer");
    if (v < min || v > max) {
      throw ReadError(path_, line_, what + " " + t + " out of range [" + std::to_string(min) + ", " +
                                        std::to_string(max) + "]");
    }
    return static_cast<int>(v);
  }
  int line() const { return line_; }
  bool AtEnd() {
    while (pos_ >= fields_.size()) {
      std::string line;
      if (!std::getline(in_, line)) return true;
      ++line_;
      std::istringstream s(line);
      fields_.clear();
      pos_ = 0;
      for (std::string f; s >> f;) fields_.push_back(f);
    }
    return false;
  }

 private:
  std::string path_;
  std::ifstream in_;
  std::vector<std::string> fields_;
  size_t pos_ = 0;
  int line_ = 0;
};

// The fewest bytes the body announced by a BAL header can take: an
// observation "c p x y" 4 one-character tokens and their separators (8), a
// camera 9 numbers (18), a point 3 (6), less the last separator. A header
// is a count the reader has not seen: nothing is allocated for it before
// the file is known to be that long.
uint64_t MinimumBodyBytes(uint64_t cameras, uint64_t points, uint64_t observations) {
  return 8 * observations + 18 * cameras + 6 * points - 1;
}

}  // namespace

Project ReadBal(const std::string& path) {
  Tokens t(path);
  const int num_cameras = t.Integer("number of cameras", 1, 10000000);
  const int num_points = t.Integer("number of points", 1, 100000000);
  const int num_observations = t.Integer("number of observations", 1, 1000000000);
  const int header_line = t.line();
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  const uint64_t need = MinimumBodyBytes(num_cameras, num_points, num_observations);
  if (!ec && need > size) {
    throw ReadError(path, header_line,
                    "the header announces " + std::to_string(num_cameras) + " cameras, " +
                        std::to_string(num_points) + " points and " +
                        std::to_string(num_observations) + " observations, which take at least " +
                        std::to_string(need) + " bytes; the file has " + std::to_string(size));
  }
  // Without a size (a pipe), memory grows with what is actually read.
  const size_t reserve = ec ? 0 : static_cast<size_t>(num_observations);
  Project project;
  project.path = path;
  project.angle_unit = AngleUnit::kRad;
  project.input_files.push_back(path);
  adjust::Block& block = project.block;
  block.observation_file = path;
  block.observations.reserve(reserve);
  std::vector<int> camera_observations(ec ? 0 : num_cameras, 0);
  for (int k = 0; k < num_observations; ++k) {
    adjust::Observation o;
    o.image = t.Integer("camera index", 0, num_cameras - 1);
    o.line = t.line();
    o.point = t.Integer("point index", 0, num_points - 1);
    o.xp[0] = t.Number("x");
    o.xp[1] = t.Number("y");
    o.sigma = Eigen::Vector2d::Ones();
    block.observations.push_back(o);
    if (static_cast<size_t>(o.image) >= camera_observations.size()) {
      camera_observations.resize(o.image + 1, 0);
    }
    ++camera_observations[o.image];
  }
  auto F = std::make_shared<models::FrameModel>();
  std::shared_ptr<const models::ImageCorrection> G = models::MakeBrownCorrection();
  for (int c = 0; c < num_cameras; ++c) {
    double v[9];
    int camera_line = 0;
    for (int i = 0; i < 9; ++i) {
      v[i] = t.Number("camera " + std::to_string(c) + " parameter " + std::to_string(i + 1));
      if (i == 0) camera_line = t.line();
      if (i == 6 && !(v[6] > 0.0)) {
        throw ReadError(path, t.line(), "camera " + std::to_string(c) + ": focal length must be > 0");
      }
    }
    const double f = v[6];
    double R_bal[9];  // column-major from Ceres
    ceres::AngleAxisToRotationMatrix(v, ceres::ColumnMajorAdapter3x3(R_bal));
    // R_object_from_image = R_balᵀ: row-major R_ours[3i+j] = R_bal(j, i) = R_bal_colmajor[3i + j].
    double R_ours[9];
    for (int i = 0; i < 9; ++i) R_ours[i] = R_bal[i];
    std::vector<double> p(models::FrameKernel::kNumParams);
    // X0 = −R_balᵀ t.
    for (int i = 0; i < 3; ++i) {
      p[i] = -(R_ours[3 * i] * v[3] + R_ours[3 * i + 1] * v[4] + R_ours[3 * i + 2] * v[5]);
    }
    models::QuaternionFromRotation(R_ours, &p[3]);
    p[7] = f;
    p[8] = 0.0;
    p[9] = 0.0;
    const std::vector<double> g = {0.0, 0.0, v[7] / (f * f), v[8] / (f * f * f * f), 0.0, 0.0, 0.0};
    // Finite numbers can still make no camera: f = 1e-300 gives k1/f² = inf,
    // a rotation of 1e300 rad a NaN matrix.
    for (const double x : p) {
      if (!std::isfinite(x)) {
        throw ReadError(path, t.line(), "camera " + std::to_string(c) +
                                            ": its rotation or translation gives no finite pose");
      }
    }
    if (!(std::isfinite(g[2]) && std::isfinite(g[3]))) {
      throw ReadError(path, t.line(), "camera " + std::to_string(c) + ": k1/f² or k2/f⁴ is not finite (f = " +
                                          std::to_string(f) + ")");
    }
    // An image nothing observes has nothing to adjust it, and no format a
    // table could cover: refused here, where the file can be named.
    if (static_cast<size_t>(c) >= camera_observations.size() || camera_observations[c] == 0) {
      throw ReadError(path, camera_line, "image '" + std::to_string(c) + "' (camera " +
                                             std::to_string(c) + ") has no observations");
    }
    adjust::Camera camera;
    camera.id = "c" + std::to_string(c);
    camera.unit = "px";
    camera.has_extent = false;
    camera.freedom.free = {"c", "k1", "k2"};
    block.cameras.push_back(camera);
    adjust::Image image;
    image.id = std::to_string(c);
    image.camera = c;
    image.chain = models::ImageChain({}, {F, p}, {{G, g}});
    block.images.push_back(std::move(image));
  }
  block.points.resize(num_points);
  for (int i = 0; i < num_points; ++i) {
    block.points[i].id = std::to_string(i);
    for (int a = 0; a < 3; ++a) block.points[i].Xbar[a] = t.Number("point " + std::to_string(i) + " coordinate");
  }
  if (!t.AtEnd()) throw ReadError(path, t.line(), "unexpected data after the last point");
  // Heights: the points' range (BAL has no image format; tables cover the points).
  block.height_min = block.height_max = block.points[0].Xbar[2];
  for (const auto& pt : block.points) {
    block.height_min = std::min(block.height_min, pt.Xbar[2]);
    block.height_max = std::max(block.height_max, pt.Xbar[2]);
  }
  block.table_options.tolerance = 0.0;
  int behind = 0;
  for (const auto& o : block.observations) {
    const auto& chain = block.images[o.image].chain;
    double d[3];
    models::FrameKernel::ImageVector(chain.F().params.data(), block.points[o.point].Xbar.data(), d);
    if (d[2] >= 0.0) ++behind;  // P_z >= 0
  }
  if (behind > 0) {
    project.warnings.push_back(path + ": " + std::to_string(behind) +
                               " observation(s) have their point behind the camera (P_z >= 0); kept, as BAL's cost includes them");
  }
  adjust::AdjustOptions& o = project.adjust_options;
  o.automatic_datum = false;  // BAL problems are solved with their gauge freedom, as bundle_adjuster does
  return project;
}

void WriteBal(const std::string& path, const adjust::Block& block) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << block.images.size() << " " << block.points.size() << " " << block.observations.size() << "\n";
  for (const auto& o : block.observations) {
    out << o.image << " " << o.point << " " << o.xp[0] << " " << o.xp[1] << "\n";
  }
  for (const auto& image : block.images) {
    const auto& chain = image.chain;
    if (!chain.U().empty() || chain.F().model->name() != "frame" || chain.G().size() > 1 ||
        (chain.G().size() == 1 && chain.G()[0].model->name() != "brown")) {
      throw std::runtime_error(path + ": image " + image.id + " is not frame (+ brown) in a cartesian system");
    }
    const auto& p = chain.F().params;
    const double f = p[7];
    if (p[8] != 0.0 || p[9] != 0.0) throw std::runtime_error(path + ": image " + image.id + ": BAL has no principal point");
    double k1 = 0.0, k2 = 0.0;
    if (!chain.G().empty()) {
      const auto& g = chain.G()[0].params;
      if (g[0] != 0.0 || g[1] != 0.0 || g[4] != 0.0 || g[5] != 0.0 || g[6] != 0.0) {
        throw std::runtime_error(path + ": image " + image.id + ": BAL has only k1 and k2");
      }
      k1 = g[2] * f * f;
      k2 = g[3] * f * f * f * f;
    }
    double R_ours[9];
    models::RotationFromQuaternion(&p[3], R_ours);
    // R_bal = R_oursᵀ; as column-major, R_bal(i, j) = R_ours(j, i) = R_ours[3j + i] = colmajor[3j + i].
    double aa[3];
    ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(static_cast<const double*>(R_ours)), aa);
    // t = −R_bal X0.
    double t[3];
    for (int i = 0; i < 3; ++i) t[i] = -(R_ours[i] * p[0] + R_ours[3 + i] * p[1] + R_ours[6 + i] * p[2]);
    for (double v : {aa[0], aa[1], aa[2], t[0], t[1], t[2], f, k1, k2}) out << v << "\n";
  }
  for (const auto& pt : block.points) {
    out << pt.Xbar[0] << "\n" << pt.Xbar[1] << "\n" << pt.Xbar[2] << "\n";
  }
  WriteFileAtomically(path, out.str());
}

}  // namespace uniat::io
