// Sampled-ephemeris pushbroom taking model F: the rigorous model of a
// satellite linear-array image as the vendor delivers it (positions,
// velocities and attitude quaternions at listed times, a detector line in a
// camera frame), e.g. DigitalGlobe/Maxar Basic (1B) metadata
// (io/dg_metadata.h reads it). Object coordinates x are ECEF (WGS84, m), or
// a local east-north-up frame (SetObjectFrame; the formulas below take X =
// P0 + R0·x);
// output (line ℓ, sample s) in px, 0-based, the centre of the first pixel at
// (0, 0), as the polynomial pushbroom and the RPC.
//
// Time τ (s) is counted from an origin the data chooses (the DG reader: the
// IMD's FIRSTLINETIME). At scan time τ:
//   P(τ)   sensor position (ECEF, m): cubic Hermite on the samples' positions
//          and velocities (C¹, its derivative V(τ) is the velocity),
//   q(τ)   body → ECEF attitude: Catmull-Rom cubic on the quaternion
//          components (signs aligned; C¹, the Hermite cubic with central-
//          difference tangents), R_b(τ) = R(q)/|q|² (rotation.h),
//   ℓ(τ)   piecewise linear through the (line, time) knots (DG's TLC list).
// Camera: camera → body rotation R_cb and perspective-centre offset c_b (body
// frame, m); detector line in the focal plane (mm): origin O = (O_x, O_y),
// direction a = (sin θ, −cos θ), normal n = (cos θ, sin θ), pitch p; the
// camera looks along +z_c with principal distance f (mm): detector sample s
// sits at ξ = O + s·p·a and sees the camera-frame direction (ξ_x, ξ_y, f).
// Corrections (the parameters): position offset ΔP (ECEF, m) and attitude
// offsets φ_k = θ_k + ρ_k·(τ − τ_ref) about the body axes (roll x, pitch y,
// yaw z; R_c = R_x(φ1)·R_y(φ2)·R_z(φ3), rotation.h's ω φ κ product), τ_ref
// the scan time of the centre line:
//   M(τ) = R_b(τ)·R_c(τ)·R_cb                        camera → ECEF
//   C(τ) = P(τ) + R_b(τ)·c_b + ΔP                     perspective centre
//   x_a = x + Δ(x, C)·ê  refraction: the apparent ground point, moved away from
//               the nadir along ê (the horizontal part of x − C) by Δ of
//               SampledEphemeris (h from |x| and the ellipsoid; optional)
//   r = x_a − C,  a_r = r + (|r|/c_light)·(V − ω_E × r) apparent direction
//               (light-time and velocity aberration, first order; optional)
//   d = Mᵀ·a_r,  ξ(τ) = f·(d1, d2)/d3                (focal-plane point, mm)
//   ground → image: τ* solves g(τ) = n·(ξ(τ) − O)/p = 0 (Newton on τ),
//                   ℓ = ℓ(τ*),  s = a·(ξ(τ*) − O)/p.
// d3 > 0 in front. τ* is searched within the samples' time span; Newton
// starts from τ linearised in x at the image centre (a few lines off anywhere
// in the image: 2-3 steps), a bracketing search takes over where it fails;
// ScanTimeStatus (pushbroom_model.h) says why a point does not project.
//
// Derivatives: Evaluate (kFirst) analytic at fixed τ* with the implicit-time
// term (∂τ*/∂z = −g_z/g_τ), the τ-partials by a one-variable Jet and the
// refraction's by a 6-variable one; F_xx (kSecond) and EvaluateAutodiff by
// Jets through everything (the reference), τ* carried by chord steps from the
// converged double τ* (one for first, two for second derivatives).
// has_ratio = false, R_F = F_xx. Project and Evaluate share the arithmetic
// (bit-identical x'). Measured on rpc_WV3.xml (2 loaded cores): Project
// ~0.8 µs, Evaluate kFirst ~1.4 µs, Jets kFirst ~10 µs, kSecond ~20 µs.
//
// On DigitalGlobe's rpc_WV3.xml (tests/io/dg_metadata_test.cc) the model
// puts the IMD corners on the corner pixels to 0.04 px and agrees with the
// file's RPB to 0.08 px (max), 0.06 px RMS; without the aberration term the
// corners miss by ~24 px, without refraction by ~2 px.
//
// Parameters (this order, 9, one per image):
//   dX dY dZ (m, ECEF position offset)                     adjustable
//   roll pitch yaw (rad, attitude offsets about body x y z) adjustable
//   roll_rate pitch_rate yaw_rate (rad/s, drift)            fixed by default
// Everything else (ephemeris, attitude, camera) is data of the instance.

#ifndef UNIAT_MODELS_PUSHBROOM_EPHEMERIS_MODEL_H_
#define UNIAT_MODELS_PUSHBROOM_EPHEMERIS_MODEL_H_

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "models/model.h"
#include "models/taking/line_scanner/pushbroom_model.h"  // ScanTimeStatus, ScanTimeMessage

namespace uniat::models {

// The data of one image (times τ in s from the data's origin).
struct SampledEphemeris {
  // Positions and velocities (ECEF, m, m/s) at τ = position_start_s + k·position_interval_s.
  double position_start_s = 0.0, position_interval_s = 1.0;
  std::vector<Eigen::Vector3d> positions_m, velocities_m_s;
  // Attitudes body → ECEF at τ = attitude_start_s + k·attitude_interval_s.
  double attitude_start_s = 0.0, attitude_interval_s = 1.0;
  std::vector<Eigen::Quaterniond> body_to_ecef;
  // (line px, τ s) knots, increasing in both; at least two.
  std::vector<Eigen::Vector2d> line_times;
  int num_rows = 0, num_columns = 0;  // image size (px)
  // Camera.
  double principal_distance_mm = 0.0;
  double detector_origin_x_mm = 0.0, detector_origin_y_mm = 0.0;
  double detector_rotation_rad = 0.0, detector_pitch_mm = 0.0;
  Eigen::Vector3d perspective_centre_body_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond camera_to_body = Eigen::Quaterniond::Identity();
  // Light-time / velocity-aberration term (on for real images).
  bool velocity_aberration = true;
  // Atmospheric refraction (flat stratified atmosphere): the ground point x
  // appears displaced away from the sensor's nadir by
  //   Δ = K0·exp(−h/H)·tan z·sec² z   (z zenith angle of the line of sight at x)
  // with K0 = ∫(n − 1)dh at sea level (m; (n0 − 1) = 2.77e-4 for 0.6 µm
  // at 1013.25 hPa, 15 °C, times H) and H the pressure scale height (m).
  bool atmospheric_refraction = true;
  double refraction_integral_m = 2.77e-4 * 8434.5;
  double pressure_scale_height_m = 8434.5;
};

class PushbroomEphemerisModel final : public TakingModel {
 public:
  static constexpr const char* kName = "pushbroom-ephemeris";
  static constexpr int kNumParams = 9;
  enum Param { kDX = 0, kDY, kDZ, kRoll, kPitch, kYaw, kRollRate, kPitchRate, kYawRate };
  static constexpr double kLightSpeed = 299792458.0;      // m/s
  static constexpr double kEarthRotation = 7.2921150e-5;  // rad/s (WGS84 ω_E)

  // Checks the data (sizes, positive intervals and camera constants,
  // increasing line knots); nullptr and *error if it is unusable.
  static std::unique_ptr<PushbroomEphemerisModel> Create(const SampledEphemeris& data,
                                                         std::string* error);
  // The parameters (the same for every instance).
  static std::vector<ParamInfo> Params();

  std::string name() const override { return kName; }
  std::string description() const override {
    return "pushbroom with sampled ephemeris and attitude (Hermite, Catmull-Rom), ECEF";
  }
  const std::vector<ParamInfo>& params_info() const override { return info_; }

  bool Project(const double* params, const Eigen::Vector3d& x,
               Eigen::Vector2d* line_sample) const override;
  bool Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                TakingDerivatives* d) const override;
  bool EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) const override;
  // The implicit variable τ is the scan time (s): Evaluate reports it (τ_xx
  // = ℓ_xx/ℓ_τ, ℓ(τ) being linear between TLC knots), and this evaluates
  // at a given τ without Newton (kValue, kFirst).
  bool EvaluateAtTau(const double* params, const Eigen::Vector3d& x, double tau, Order order,
                     TakingDerivatives* d) const override;
  // C(τ_ref) (centre line), ∂/∂ΔP = I.
  bool ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                        ParamJacobian<3>* eye_p) const override;
  // Sets ΔP so that C(τ_ref) = eye.
  bool SetProjectionCentre(double* params, const Eigen::Vector3d& eye) const override;
  bool InFront(const double* params, const Eigen::Vector3d& x) const override;
  bool CheckParams(const double* params, std::string* error) const override;

  // Object coordinates: ECEF by default. After SetObjectFrame, x is the
  // local east-north-up system with origin at the tangent point (lat0, lon0
  // in rad, h0 in m, WGS84), x = R0ᵀ·(X_ecef − P0) — the cartesian system of
  // the map-projection U's (map_projection_transform.h: "geocentric", "utm",
  // "geodetic"); give it their tangent point. Every x in and out of this
  // class (Project, Evaluate and its F_x/F_xx, ProjectionCentre,
  // ImageToGround) is then in that frame.
  void SetObjectFrame(double lat0_rad, double lon0_rad, double h0_m);
  bool has_object_frame() const { return local_frame_; }
  Eigen::Vector3d ToEcef(const Eigen::Vector3d& x) const;
  Eigen::Vector3d FromEcef(const Eigen::Vector3d& X_ecef) const;

  // The scan time τ* (s) at which the detector line sees x.
  ScanTimeStatus SolveScanTime(const double* params, const Eigen::Vector3d& x,
                               double* tau) const;
  // Image → ground: the point (object frame) of ellipsoidal height h (m, WGS84) that
  // projects to (line, sample): the ray meets the ellipsoid raised by h, then
  // Newton on (east, north) makes Project(x) = (line, sample) to 1e-7 px (so
  // it is the exact inverse, aberration included). False if the ray misses.
  bool ImageToGround(const double* params, double line, double sample, double h_m,
                     Eigen::Vector3d* x) const;

  // Scan time of a line (s) and its inverse.
  double TimeOfLine(double line) const;
  double LineOfTime(double tau) const;
  // The time span τ* is searched in (s).
  double min_time() const { return tau_min_; }
  double max_time() const { return tau_max_; }
  double reference_time() const { return tau_ref_; }
  const SampledEphemeris& data() const { return data_; }

  // Internal state shared with the .cc's templated kernel.
  struct Camera {
    double f_mm, ox_mm, oy_mm, cos_theta, sin_theta, pitch_mm;
    double R_cb[9];  // camera → body, row-major
    double c_b[3];
  };

 private:
  friend struct EphemerisKernel;  // the .cc's templated kernel
  explicit PushbroomEphemerisModel(const SampledEphemeris& data);
  void ToObjectFrame(Order order, TakingDerivatives* d) const;

  SampledEphemeris data_;
  std::vector<Eigen::Vector4d> q_;  // (w, x, y, z), signs aligned
  Camera camera_;
  double tau_min_ = 0.0, tau_max_ = 0.0, tau_ref_ = 0.0;
  // Newton's start: τ ≈ τ0 + τ_x·(x − x0), linearised at the image centre
  // on the ellipsoid (Create), else τ_ref.
  bool has_predictor_ = false;
  Eigen::Vector3d predictor_x0_ = Eigen::Vector3d::Zero();
  Eigen::RowVector3d predictor_tau_x_ = Eigen::RowVector3d::Zero();
  double predictor_tau0_ = 0.0;
  // The object frame (SetObjectFrame): X_ecef = P0 + R0·x.
  bool local_frame_ = false;
  Eigen::Vector3d P0_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R0_ = Eigen::Matrix3d::Identity();
  std::vector<ParamInfo> info_;
};

}  // namespace uniat::models

#endif  // UNIAT_MODELS_PUSHBROOM_EPHEMERIS_MODEL_H_
