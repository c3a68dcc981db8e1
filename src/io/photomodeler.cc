#include "io/photomodeler.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <iomanip>
#include <sstream>

#include "io/read_error.h"
#include "models/registry.h"
#include "models/rotation.h"
#include "models/taking/frame_model.h"

namespace uniat::io {
namespace {

using FK = models::FrameKernel;
constexpr double kDeg = M_PI / 180.0;

// The file's lines (CR stripped) with a cursor; blank lines end blocks.
class Lines {
 public:
  explicit Lines(const std::string& path) : path_(path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ReadError(path, 0, "cannot open the PhotoModeler export");
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines_.push_back(line);
    }
  }
  bool AtEnd() const { return next_ >= lines_.size(); }
  bool AtBlank() const {
    return AtEnd() || lines_[next_].find_first_not_of(" \t") == std::string::npos;
  }
  int line() const { return static_cast<int>(next_) + 1; }  // of the next line
  const std::string& Take() { return lines_[next_++]; }
  void Skip() { ++next_; }
  [[noreturn]] void Fail(const std::string& message) const {
    throw ReadError(path_, std::min(line(), static_cast<int>(lines_.size())), message);
  }
  // The next line's numbers: exactly `n`, or at least `n` if `at_least`.
  std::vector<double> Numbers(size_t n, const std::string& what, bool at_least = false) {
    if (AtEnd()) Fail("the file ends where " + what + " was expected");
    const int at = line();
    std::istringstream in(Take());
    std::vector<double> v;
    std::string field;
    while (in >> field) {
      char* end = nullptr;
      const double x = std::strtod(field.c_str(), &end);
      if (end == field.c_str() || *end != '\0' || !std::isfinite(x)) {
        throw ReadError(path_, at, what + ": '" + field + "' is not a finite number");
      }
      v.push_back(x);
    }
    if (v.size() < n || (!at_least && v.size() > n)) {
      throw ReadError(path_, at, "expected " + what + " (" + std::to_string(n) +
                                     " numbers), found " + std::to_string(v.size()));
    }
    return v;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<std::string> lines_;
  size_t next_ = 0;
};

struct Header {
  double width_px = 0.0, height_px = 0.0;
  std::vector<double> camera, camera_sigma;  // c xp yp xs ys K1 K2 K3 P1 P2
};

struct Photo {
  std::string name;
  std::vector<double> outer;  // X Y Z kappa phi omega (m, deg)
};

struct Row {
  std::vector<double> v;
  int line = 0;
};

Header ReadHeader(Lines* in) {
  Header h;
  if (in->AtEnd()) in->Fail("empty file: expected a PhotoModeler export");
  in->Skip();  // the title
  const std::vector<double> tol = in->Numbers(2, "'tolerance max_iterations [width height]'", true);
  if (tol.size() != 4 || !(tol[2] > 0) || !(tol[3] > 0)) {
    throw ReadError(in->path(), in->line() - 1,
                    "expected the image size 'width height' (px, > 0) after the tolerance and "
                    "iterations on line 2");
  }
  h.width_px = tol[2];
  h.height_px = tol[3];
  in->Numbers(9, "the default standard deviations");
  h.camera = in->Numbers(10, "the default camera 'c xp yp xs ys K1 K2 K3 P1 P2'");
  h.camera_sigma = in->Numbers(10, "the default camera's standard deviations");
  if (!(h.camera[0] > 0 && h.camera[3] > 0 && h.camera[4] > 0)) {
    throw ReadError(in->path(), in->line() - 2, "the camera constant and format must be > 0");
  }
  return h;
}

std::vector<Photo> ReadPhotos(Lines* in) {
  std::vector<Photo> photos;
  while (!in->AtBlank()) {
    const int at = in->line();
    std::istringstream first(in->Take());
    long n = -1;
    std::string name;
    if (!(first >> n) || !(first >> std::ws, std::getline(first, name)) || name.empty()) {
      throw ReadError(in->path(), at, "expected a photo block 'N file_name'");
    }
    if (n != static_cast<long>(photos.size())) {
      throw ReadError(in->path(), at, "photo " + std::to_string(n) + " where photo " +
                                          std::to_string(photos.size()) + " was expected");
    }
    Photo p;
    p.name = name;
    std::vector<double> outer = in->Numbers(7, "photo " + std::to_string(n) + "'s 'N X Y Z kappa phi omega'");
    p.outer.assign(outer.begin() + 1, outer.end());
    in->Numbers(7, "photo " + std::to_string(n) + "'s standard deviations");
    if (in->AtBlank()) {
      in->Skip();  // no covariances
    } else {
      in->Numbers(4, "photo " + std::to_string(n) + "'s covariances 'N xy xz yz'");
    }
    in->Numbers(11, "photo " + std::to_string(n) + "'s camera 'N c xp yp xs ys K1 K2 K3 P1 P2'");
    in->Numbers(11, "photo " + std::to_string(n) + "'s camera standard deviations");
    photos.push_back(p);
  }
  if (photos.empty()) in->Fail("expected the photo blocks after the header");
  return photos;
}

// Rows of `n` numbers up to a blank line or the end; the `last` block
// must have rows.
std::vector<Row> ReadRows(Lines* in, size_t n, const std::string& what, bool last) {
  if (in->AtEnd()) in->Fail("the file ends before the " + what + " block");
  in->Skip();  // the blank line that ends the previous block
  if (in->AtEnd()) in->Fail("the file ends before the " + what + " block");
  std::vector<Row> rows;
  while (!in->AtBlank()) {
    Row r;
    r.line = in->line();
    r.v = in->Numbers(n, what);
    rows.push_back(r);
  }
  if (last && rows.empty()) in->Fail("no " + what + " rows");
  return rows;
}

std::string Basename(const std::string& name) {
  const size_t slash = name.find_last_of("/\\");
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

std::string IdOf(double v) {
  std::ostringstream s;
  s << std::setprecision(15) << v;
  return s.str();
}

// The camera: format, frame interior, lens model and what is free.
struct CameraSetup {
  double pixel_mm = 0.0;  // s: mm per px (the format height / image height)
  std::vector<double> interior;  // c xp_H yp_H
  models::Stage<models::ImageCorrection> G;
};

CameraSetup AddCamera(const Header& h, const PhotoModelerOptions& options, Project* project) {
  const std::string where = project->path + ":4";
  CameraSetup setup;
  const double psx = h.camera[3] / h.width_px, psy = h.camera[4] / h.height_px;
  setup.pixel_mm = psy;
  setup.interior = {h.camera[0], h.camera[1], -h.camera[2]};
  auto G = models::DefaultRegistry().MakeCorrection(options.lens_model);
  if (!G) throw ReadError(project->path, 0, "unknown lens model '" + options.lens_model + "'");
  std::vector<double> g = G->DefaultParams();
  auto set = [&](const char* name, double value) {
    const int q = G->ParamIndex(name);
    if (q >= 0) g[q] = value;
    return q >= 0;
  };
  set("xp_H", setup.interior[1]);
  set("yp_H", setup.interior[2]);
  // PhotoModeler's coefficients are those of a backward model with our
  // signs; a forward model starts from their first-order inverse, −K.
  const double sign = G->corrects_observation() ? 1.0 : -1.0;
  const char* lens_names[] = {"k1", "k2", "k3", "p1", "p2"};
  for (int i = 0; i < 5; ++i) {
    if (!set(lens_names[i], sign * h.camera[5 + i]) && h.camera[5 + i] != 0.0) {
      project->warnings.push_back(where + ": lens model '" + options.lens_model + "' has no " +
                                  lens_names[i] + "; the export's value is dropped");
    }
  }
  set("aspect", psx / psy - 1.0);
  setup.G = {std::shared_ptr<const models::ImageCorrection>(std::move(G)), g};

  adjust::Camera camera;
  camera.id = "camera";
  camera.unit = "mm";
  camera.extent = Eigen::Vector4d(0.0, -h.height_px * psy, h.width_px * psy, 0.0);
  const char* names[] = {"c", "xp_H", "yp_H", nullptr, nullptr, "k1", "k2", "k3", "p1", "p2"};
  using I = PhotoModelerOptions::Interior;
  for (int i = 0; i < 10; ++i) {
    if (names[i] == nullptr || options.interior == I::kFixed) continue;
    const bool is_lens = i >= 5;
    if (is_lens && setup.G.model->ParamIndex(names[i]) < 0) continue;
    if (options.interior == I::kExport && !(h.camera_sigma[i] > 0.0)) continue;
    camera.freedom.free.push_back(names[i]);
    if (options.interior == I::kExport && !is_lens) {
      project->block.param_priors.push_back({0, names[i], setup.interior[i], h.camera_sigma[i]});
    } else if (options.interior == I::kExport) {
      project->warnings.push_back(where + ": " + names[i] + " is free; its σ " +
                                  IdOf(h.camera_sigma[i]) +
                                  " is not a prior (priors observe taking-model parameters)");
    }
  }
  if (options.interior == I::kAll && setup.G.model->ParamIndex("aspect") >= 0) {
    camera.freedom.free.push_back("aspect");
  }
  project->block.cameras.push_back(camera);
  return setup;
}

void AddImages(const std::vector<Photo>& photos, const CameraSetup& setup, Project* project) {
  auto F = std::make_shared<models::FrameModel>();
  std::set<std::string> ids;
  for (const Photo& photo : photos) {
    std::vector<double> p(FK::kNumParams);
    for (int a = 0; a < 3; ++a) p[FK::kX0 + a] = photo.outer[a];
    // Exported as kappa phi omega.
    models::QuaternionFromOmegaPhiKappa(photo.outer[5] * kDeg, photo.outer[4] * kDeg,
                                        photo.outer[3] * kDeg, &p[FK::kQw]);
    p[FK::kC] = setup.interior[0];
    p[FK::kXpH] = setup.interior[1];
    p[FK::kYpH] = setup.interior[2];
    adjust::Image image;
    image.id = Basename(photo.name);
    if (image.id.empty() || !ids.insert(image.id).second) {
      image.id = std::to_string(project->block.images.size());
    }
    image.camera = 0;
    image.chain = models::ImageChain({}, {F, p}, {setup.G});
    project->block.images.push_back(std::move(image));
  }
}

// Object points, then control: the export's block, then the control file.
// A σ < 0 in the export's control block (PhotoModeler writes one for
// control it holds fixed) is taken as 0; in a control file it is an error.
void AddPoints(const std::vector<Row>& control, const std::vector<Row>& objects,
               const std::string& path, bool from_export, std::map<std::string, int>* index,
               Project* project) {
  adjust::Block* block = &project->block;
  int negative = 0;
  for (const Row& r : objects) {
    adjust::ObjectPoint p;
    p.id = IdOf(r.v[0]);
    p.Xbar = Eigen::Vector3d(r.v[1], r.v[2], r.v[3]);
    if (!index->emplace(p.id, static_cast<int>(block->points.size())).second) {
      throw ReadError(path, r.line, "duplicate object point '" + p.id + "'");
    }
    block->points.push_back(p);
  }
  for (const Row& r : control) {
    const std::string id = IdOf(r.v[0]);
    auto it = index->find(id);
    if (it == index->end()) {
      adjust::ObjectPoint p;
      p.id = id;
      p.Xbar = Eigen::Vector3d(r.v[1], r.v[2], r.v[3]);
      it = index->emplace(id, static_cast<int>(block->points.size())).first;
      block->points.push_back(p);
    }
    adjust::ObjectPoint& p = block->points[it->second];
    p.kind = adjust::PointKind::kControl;
    p.reference = Eigen::Vector3d(r.v[1], r.v[2], r.v[3]);
    p.sigma = Eigen::Vector3d(r.v[4], r.v[5], r.v[6]);
    if ((p.sigma.array() < 0.0).any()) {
      if (!from_export) throw ReadError(path, r.line, "a σ must be >= 0 (0: fixed)");
      p.sigma = p.sigma.cwiseMax(0.0);
      ++negative;
    }
  }
  if (negative > 0) {
    project->warnings.push_back(path + ": " + std::to_string(negative) +
                                " control point(s) with σ < 0 in the export: taken as fixed (σ = 0)");
  }
}

void AddObservations(const std::vector<Row>& marks, const CameraSetup& setup,
                     const std::string& path, const std::map<std::string, int>& index,
                     Project* project) {
  adjust::Block& block = project->block;
  std::set<std::pair<int, int>> seen;
  int unknown = 0;
  for (const Row& r : marks) {
    const double photo = r.v[0];
    if (!(photo >= 0 && photo < block.images.size() && photo == std::floor(photo))) {
      throw ReadError(path, r.line, "marked point in unknown photo " + IdOf(photo));
    }
    auto it = index.find(IdOf(r.v[1]));
    if (it == index.end()) {
      ++unknown;  // a mark of no object point (DBAT skips these too)
      continue;
    }
    adjust::Observation o;
    o.image = static_cast<int>(photo);
    o.point = it->second;
    o.line = r.line;
    if (!seen.insert({o.image, o.point}).second) {
      throw ReadError(path, r.line, "point " + block.points[o.point].id + " marked twice in photo " +
                                        IdOf(photo));
    }
    o.xp = Eigen::Vector2d(r.v[2] * setup.pixel_mm, -r.v[3] * setup.pixel_mm);
    o.sigma = Eigen::Vector2d(r.v[4], r.v[5]) * setup.pixel_mm;
    if (!(o.sigma.array() > 0.0).all()) throw ReadError(path, r.line, "the mark's σ must be > 0");
    block.observations.push_back(o);
  }
  if (unknown > 0) {
    project->warnings.push_back(path + ": " + std::to_string(unknown) +
                                " marked point(s) of no object point; dropped");
  }
  block.observation_file = path;
}

// DBAT's control file: `id, name, X, Y, Z[, σ | σX, σY, σZ]`; no σ: fixed.
std::vector<Row> ReadControlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ReadError(path, 0, "cannot open the control file");
  std::vector<Row> rows;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string x; fields >> x;) f.push_back(x);
    if (f.empty()) continue;
    if (f.size() != 5 && f.size() != 6 && f.size() != 8) {
      throw ReadError(path, n, "expected 'id, name, X, Y, Z[, sigma | sigmaX, sigmaY, sigmaZ]'");
    }
    Row r;
    r.line = n;
    for (size_t i = 0; i < f.size(); ++i) {
      if (i == 1) continue;  // the name
      char* end = nullptr;
      const double x = std::strtod(f[i].c_str(), &end);
      if (end == f[i].c_str() || *end != '\0' || !std::isfinite(x)) {
        throw ReadError(path, n, "'" + f[i] + "' is not a finite number");
      }
      r.v.push_back(x);
    }
    if (r.v.size() == 4) r.v.insert(r.v.end(), 3, 0.0);
    if (r.v.size() == 5) r.v.insert(r.v.end(), 2, r.v[4]);
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

bool ParseInterior(const std::string& text, PhotoModelerOptions::Interior* interior) {
  using I = PhotoModelerOptions::Interior;
  static const std::map<std::string, I> kNames = {
      {"export", I::kExport}, {"all", I::kAll}, {"fixed", I::kFixed}};
  auto it = kNames.find(text);
  if (it == kNames.end()) return false;
  *interior = it->second;
  return true;
}

Project ReadPhotoModeler(const std::string& path, const PhotoModelerOptions& options) {
  Project project;
  project.path = path;
  project.input_files = {path};
  Lines in(path);
  const Header header = ReadHeader(&in);
  const std::vector<Photo> photos = ReadPhotos(&in);
  const std::vector<Row> control = ReadRows(&in, 7, "control point 'id X Y Z sX sY sZ'", false);
  const std::vector<Row> objects = ReadRows(&in, 7, "object point 'id X Y Z sX sY sZ'", false);
  const std::vector<Row> marks = ReadRows(&in, 6, "marked point 'photo id x y sx sy'", true);

  const CameraSetup setup = AddCamera(header, options, &project);
  AddImages(photos, setup, &project);
  std::map<std::string, int> index;
  AddPoints(control, objects, path, /*from_export=*/true, &index, &project);
  if (!options.control_file.empty()) {
    project.input_files.push_back(options.control_file);
    AddPoints(ReadControlFile(options.control_file), {}, options.control_file,
              /*from_export=*/false, &index, &project);
  }
  AddObservations(marks, setup, path, index, &project);
  adjust::Block& block = project.block;
  block.height_min = block.height_max = block.points.empty() ? 0.0 : block.points[0].Xbar[2];
  for (const auto& p : block.points) {
    block.height_min = std::min(block.height_min, p.Xbar[2]);
    block.height_max = std::max(block.height_max, p.Xbar[2]);
  }
  block.table_options.tolerance = 0.0;  // the unit's default
  return project;
}

}  // namespace uniat::io
