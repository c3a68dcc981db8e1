// The block: cameras, images (each with its universal chain), object points.
// This is what the project file describes and what `uniat project`,
// `uniat compare` and the adjustment work on.

#ifndef UNIAT_ADJUST_BLOCK_H_
#define UNIAT_ADJUST_BLOCK_H_

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "universal/chain.h"
#include "universal/evaluation_choice.h"
#include "universal/segment_table.h"

namespace uniat::adjust {

// Which parameters an adjustment frees, beyond the models' defaults
// (ParamInfo::adjustable): names of the parameters of the stage's model
// ("c", "k1"; "rotation" for a quaternion run qw qx qy qz).
struct ParamFreedom {
  std::vector<std::string> free;
  std::vector<std::string> fixed;
  // Whether parameter `name` of a model whose default is `adjustable` is free.
  bool IsFree(const std::string& name, bool adjustable) const;
};

struct Camera {
  std::string id;
  // Unit of the observed image coordinates x'_k: "px", "mm" or "um".
  std::string unit = "px";
  // The image format in observed coordinates: [xmin, ymin, xmax, ymax];
  // unknown (has_extent false) for BAL/COLMAP problems.
  Eigen::Vector4d extent = Eigen::Vector4d::Zero();
  bool has_extent = true;
  // Freedom of the camera-level parameters (F's interior, G's).
  ParamFreedom freedom;
};

struct Image {
  std::string id;
  int camera = -1;  // index into Block::cameras
  models::ImageChain chain;
  // Freedom of the image-level parameters (F's exterior).
  ParamFreedom freedom;
};

enum class PointKind {
  kTie,      // unknown, from image observations only
  kControl,  // reference coordinates observed with σ
  kCheck,    // reference coordinates NOT used; compared after the adjustment
};

struct ObjectPoint {
  std::string id;
  Eigen::Vector3d Xbar = Eigen::Vector3d::Zero();  // object coordinates X̄ (user's system)
  PointKind kind = PointKind::kTie;
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();  // control/check coordinates
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();      // control σ per axis (object units)
};

// One image measurement x'_k of an object point, with its σ (observed units).
struct Observation {
  int image = -1;
  int point = -1;
  Eigen::Vector2d xp = Eigen::Vector2d::Zero();
  Eigen::Vector2d sigma = Eigen::Vector2d::Ones();
  int line = 0;  // line in its table file, for messages
};

// A prior on a taking-model parameter of one image, e.g. a GNSS projection
// centre (X0, Y0, Z0) with σ.
struct ParamPrior {
  int image = -1;
  std::string param;
  double value = 0.0;
  double sigma = 0.0;
};

// A prior on the rotation of one image (an IMU attitude): the quaternion
// R_object_from_image and σ of the rotation angles (rad) about the object
// axes.
struct AttitudePrior {
  int image = -1;
  Eigen::Vector4d q = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
};

// A measured distance between two object points (a scale bar), object
// units, with its σ.
struct DistanceObservation {
  int point1 = -1, point2 = -1;
  double distance = 0.0;
  double sigma = 0.0;
  int line = 0;  // in Block::distance_file
};

struct Block {
  std::vector<Camera> cameras;
  std::vector<Image> images;
  std::vector<ObjectPoint> points;
  std::vector<Observation> observations;
  // The file Observation::line refers to (for messages; empty if none).
  std::string observation_file;
  std::vector<ParamPrior> param_priors;
  // Distances between object points (scale bars) and their table file.
  std::vector<DistanceObservation> distances;
  std::string distance_file;
  std::vector<AttitudePrior> attitude_priors;
  // Freedom of the object-system (U) parameters, one per U stage.
  std::vector<ParamFreedom> object_system_freedom;
  // Range of the third object coordinate X̄3 (heights) the block covers.
  double height_min = 0.0;
  double height_max = 0.0;
  // Segment table options; tolerance <= 0 means the camera unit's default.
  models::SegmentTableOptions table_options;
  // Table or direct evaluation per image in the adjustment
  // (universal/evaluation_choice.h): auto chooses the faster.
  models::EvaluationMode evaluation_mode = models::EvaluationMode::kAuto;

  int FindImage(const std::string& id) const;   // -1 if absent
  int FindPoint(const std::string& id) const;   // -1 if absent (linear)
  int FindCamera(const std::string& id) const;  // -1 if absent
  // The table tolerance for an image (observed units).
  double ToleranceFor(const Image& image) const;
};

// The projection centre of an image in the object system X̄ (as files give
// it; universal/chain.h CentreToObject): NaN where F has no centre or U no
// inverse there.
Eigen::Vector3d ObjectCentre(const Image& image);
// The same for a position in x (a GNSS prior's value).
Eigen::Vector3d ObjectCentre(const Image& image, const Eigen::Vector3d& x);

// What the costs of evaluating image `j` depend on (its camera, the models
// of its chain, whether the residual's U shortcut applies): images of one
// kind share the table choice's timings (universal/evaluation_choice.h).
std::string EvaluationKind(const Block& block, int j, bool u_fixed);

// One observation's residual (rigorous chain) in the residual space
// (universal/chain.h), v = B(x'_k,obs) − G_f(F(U(X̄))) — what the adjustment
// minimises — and in observed space, v_observed = x'_k,obs − G(F(U(X̄))),
// with an observation-side correction B inverted by Newton. Both are the
// same where G has no observation-side correction. False where the chain
// is undefined.
bool ObservationResiduals(const models::ImageChain& chain, const Eigen::Vector3d& Xbar,
                          const Eigen::Vector2d& xp_obs, Eigen::Vector2d* v,
                          Eigen::Vector2d* v_observed);

// Replaces each camera's lens correction (its images' G stage with a
// parameter "k1") by `target`, fitted over the camera's extent
// (models/corrections/lens_fit.h): the distortion centre (xp_H, yp_H) is
// kept, every other target parameter fitted, starting from the source's
// values of the same names (negated where one model is forward and the
// other backward). One line per camera in *report ("camera c: brown ->
// brown-backward, fit RMS … max … unit"). False with *error for a camera
// without extent or lens correction, or a failed fit.
bool RefitLensModels(Block* block, std::shared_ptr<const models::ImageCorrection> target,
                     std::vector<std::string>* report, std::string* error);

// The default table tolerance of a unit: 0.001 px, 1e-4 mm (0.1 µm), 0.1 µm.
double DefaultTolerance(const std::string& unit);

// The object-space box image `i` sees: its format over the block's height
// range, from the inverse chain. Newton starts at the centroid of the block's
// points that project into the image (or of all points).
bool ImageFootprint(const Block& block, int i, models::Box* box, std::string* error);

// The object-space box image `i` is tabulated over: its footprint, or —
// where the format's edge rays miss the height planes (fisheye, convergent
// close range) — the box of its observed points (at least 4), enlarged by
// 5 %, as the adjustment takes it; *from_points says which.
bool ImageObjectBox(const Block& block, int i, models::Box* box, bool* from_points,
                    std::string* error);

// The segment table of image `i` over its footprint.
bool BuildImageTable(const Block& block, int i, models::SegmentTable* table, models::Box* box,
                     std::string* error);

// Object-to-image projection of one image for the analytical-plotter job:
// through its segment table inside the table's box, rigorously outside it
// (where the table's tolerance is not verified).
class ImageProjector {
 public:
  // Builds the table (universal) or nothing (rigorous).
  static bool Create(const Block& block, int image, bool rigorous, ImageProjector* projector,
                     std::string* error);
  // x'_k of X̄ (observed units); false where the chain is undefined.
  bool Project(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xpk) const;
  bool rigorous() const { return rigorous_; }
  const models::SegmentTable& table() const { return table_; }
  // Points projected rigorously because they were outside the table's box.
  long outside_count() const { return outside_count_; }

 private:
  const models::ImageChain* chain_ = nullptr;
  models::SegmentTable table_;
  models::Box box_;  // the table's verified box (its box × verify_scale)
  bool rigorous_ = true;
  mutable long outside_count_ = 0;
};

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_BLOCK_H_
