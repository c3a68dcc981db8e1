// uniat: the command line. Thin: parse flags, call the libraries, print.
//
//   uniat project PROJECT --image=ID --points=FILE [--rigorous] [--time]
//   uniat compare PROJECT [--grid=N] [--json=FILE]
//   uniat models [--plugin=PATH]
//   uniat adjust PROJECT --out=DIR [solver flags]
//   uniat simulate frame-block|utm-block|two-media|cylinder|pushbroom-pair|rpc-pair --out=DIR [--seed=N]
//   uniat segments PROJECT [--image=ID] [--evaluation=...] [--json=FILE]

#include <algorithm>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <nlohmann/json.hpp>

#include "adjust/adjustment.h"
#include "adjust/block.h"
#include "adjust/compare.h"
#include "adjust/segments.h"
#include "sim/simulate.h"
#include "sim/simulate_object_systems.h"
#include "sim/simulate_rpc.h"
#include "sim/simulate_satellite.h"
#include "io/atomic_file.h"
#include "io/bal.h"
#include "io/colmap.h"
#include "io/colmap_binary.h"
#include "io/model_data.h"
#include "io/output_set.h"
#include "io/photomodeler.h"
#include "io/project.h"
#include "io/project_writer.h"
#include "io/report.h"
#include "io/rpc_writer.h"
#include "io/text_table.h"
#include "models/plugin.h"
#include "models/corrections/observation_correction.h"
#include "models/registry.h"

DEFINE_string(image, "", "project: id of the image to project into.");
DEFINE_string(points, "", "project: table of object points 'id X Y Z'.");
DEFINE_bool(rigorous, false, "project: evaluate the chain directly instead of the segment table.");
DEFINE_bool(time, false, "project: also print projections per second.");
DEFINE_int32(grid, 11, "compare: grid points per image axis (per height level).");
DEFINE_string(json, "", "compare: also write the comparison as JSON to this file.");
DEFINE_string(out, "", "adjust, simulate: output folder.");
DEFINE_string(residual, "universal", "adjust: universal (segment tables) or rigorous.");
DEFINE_string(linear_solver, "sparse_schur",
              "adjust: sparse_schur, dense_schur, iterative_schur, sparse_normal_cholesky, dense_qr.");
DEFINE_string(preconditioner, "schur_jacobi", "adjust: preconditioner of iterative_schur.");
DEFINE_int32(num_iterations, 50, "adjust: maximum solver iterations.");
DEFINE_int32(num_threads, 0, "adjust: threads (0: all cores).");
DEFINE_string(robustify, "none", "adjust: robust loss none, huber or cauchy.");
DEFINE_double(robust_scale, 3.0, "adjust: robust loss scale in units of sigma.");
DEFINE_double(flag_threshold, 3.0, "adjust: flag observations with |v/sigma| above this.");
DEFINE_bool(covariance, true,
            "adjust: compute the precision (sigma of every unknown, from the normal equations with "
            "the points eliminated) and the reliability (redundancy numbers, normalized residuals, "
            "MDB).");
DEFINE_string(snooping, "flag",
              "adjust: data snooping: flag (report observations whose |w| exceeds the critical "
              "value of alpha0) or iterate (remove the largest, re-adjust, repeat).");
DEFINE_int32(seed, 1, "simulate: random seed.");
DEFINE_int32(strips, 3, "simulate frame-block: flight strips.");
DEFINE_int32(images_per_strip, 8, "simulate frame-block: images per strip.");
DEFINE_double(forward_overlap, 0.6, "simulate frame-block: forward overlap in (0, 0.95].");
DEFINE_double(side_overlap, 0.3, "simulate frame-block: side overlap in [0, 0.95].");
DEFINE_int32(points_per_image, 0,
             "simulate frame-block: tie points per image (about; 0: the simulator's 600 over the "
             "block); tie points = points_per_image * images * (1 - forward) * (1 - side).");
DEFINE_string(evaluation, "",
              "adjust, segments: table, direct or auto per image (default: the project's, auto).");
DEFINE_string(input_format, "project",
              "adjust, convert: project, bal, colmap (a text model folder), colmap-binary (a folder "
              "with cameras.bin, images.bin, points3D.bin) or photomodeler (a "
              "PhotoModeler export text file, as DBAT reads it).");
DEFINE_string(control, "", "photomodeler input: a separate control file (DBAT's 'id, name, X, Y, Z[, sigma]').");
DEFINE_string(lens_model, "brown-backward",
              "photomodeler input: the camera's image correction (backward or forward Brown).");
DEFINE_string(interior, "export",
              "photomodeler input: free interior orientation: export (sigma > 0 free, priors), "
              "all (self-calibration) or fixed.");
DEFINE_string(output_format, "project", "convert: project, bal, colmap or colmap-binary.");
DEFINE_string(fit_lens_model, "",
              "convert: replace each camera's lens correction by this one (brown, brown-backward), "
              "fitted by least squares over the format; prints the fit's RMS.");

namespace {

constexpr const char* kUsage =
    "uniat — photogrammetric computations by Mark & Bauer's universal algorithm\n"
    "\n"
    "usage:\n"
    "  uniat project PROJECT --image=ID --points=FILE [--rigorous] [--time]\n"
    "      object -> image coordinates of the points (id x y), through the image's\n"
    "      segment table (or the rigorous chain)\n"
    "  uniat compare PROJECT [--grid=N] [--json=FILE]\n"
    "      universal form (segment tables) against the rigorous chain for every image;\n"
    "      exits 1 if any image exceeds the table tolerance\n"
    "  uniat models [--plugin=PATH]\n"
    "      the registered models and their parameters\n"
    "  uniat adjust PROJECT --out=DIR [--input_format=project|bal|colmap] [--residual=universal|rigorous]\n"
    "               [--linear_solver=...]\n"
    "               [--preconditioner=...] [--num_iterations=N] [--num_threads=N]\n"
    "               [--robustify=none|huber|cauchy] [--robust_scale=S] [--flag_threshold=T]\n"
    "               [--evaluation=auto|table|direct]\n"
    "      block adjustment; writes DIR/report.md, report.json, images.txt, points.txt,\n"
    "      residuals.txt\n"
    "  uniat convert INPUT --input_format=project|bal|colmap|colmap-binary|photomodeler\n"
    "                --output_format=project|bal|colmap|colmap-binary --out=PATH\n"
    "      between uniat projects, BAL problems and COLMAP text and binary models;\n"
    "      PhotoModeler exports (DBAT's layout: [--control=FILE] [--lens_model=...]\n"
    "      [--interior=export|all|fixed]) are read\n"
    "  uniat simulate frame-block|utm-block|two-media|cylinder|pushbroom-pair|rpc-pair --out=DIR [--seed=N]\n"
    "      a synthetic block with its truth (data/synthetic/<kind> are seed defaults)\n"
    "  uniat segments PROJECT [--image=ID] [--evaluation=auto|table|direct] [--json=FILE]\n"
    "      per image: the segment table (count, sizes, error at unsampled points) and\n"
    "      whether the adjustment tabulates the chain or evaluates it directly\n"
    "\n"
    "Flags are gflags: --name=value. docs/FORMATS.md describes the project file.\n"
    "Every command takes --plugin=PATH (repeatable) and loads each *.so in the\n"
    "directories of UNIAT_PLUGIN_PATH (colon-separated): docs/PLUGINS.md.\n";

int Fail(const std::string& message) {
  std::cerr << "uniat: " << message << "\n";
  return EXIT_FAILURE;
}

// compare: at most this many grid points per image axis (per height level);
// the work grows with its square (--grid=1000 took 297 s on the demo).
constexpr int kMaxGrid = 201;

// What a command read: the file or folder named on the command line and every
// file the reader opened. No output may be, contain or lie inside one.
std::vector<std::string> InputsOf(const std::string& input, const uniat::io::Project& project) {
  std::vector<std::string> inputs = project.input_files;
  inputs.push_back(input);
  return inputs;
}

// Writes one output set (output_set.h) into `target` through write(folder):
// the old set stays until the new one is complete. Throws on failure.
void WriteOutputSet(const std::string& target, const std::vector<std::string>& inputs,
                    const std::function<void(const std::string&)>& write) {
  uniat::io::OutputSet set;
  std::string error;
  if (!set.Begin(target, inputs, &error)) throw std::runtime_error(error);
  write(set.staging());
  if (!set.Commit(&error)) throw std::runtime_error(error);
}

// A single-file output (--json, a BAL file): refused where it would overwrite
// or lie inside an input; the file itself is written atomically.
void CheckSingleOutput(const std::string& output, const std::vector<std::string>& inputs) {
  std::string error;
  if (!uniat::io::CheckOutputPath(output, inputs, &error)) throw std::runtime_error(error);
}

int RunProject(const std::string& project_path) {
  if (FLAGS_image.empty()) return Fail("project: --image=ID is required");
  if (FLAGS_points.empty()) return Fail("project: --points=FILE is required");
  const uniat::io::Project project = uniat::io::ReadProject(project_path);
  const uniat::adjust::Block& block = project.block;
  const int image = block.FindImage(FLAGS_image);
  if (image < 0) return Fail("project: no image '" + FLAGS_image + "' in " + project_path);
  const std::vector<uniat::adjust::ObjectPoint> points = uniat::io::ReadPointTable(FLAGS_points);

  uniat::adjust::ImageProjector projector;
  std::string error;
  if (!uniat::adjust::ImageProjector::Create(block, image, FLAGS_rigorous, &projector, &error)) {
    return Fail(error);
  }
  if (!FLAGS_rigorous) {
    const auto& stats = projector.table().stats();
    std::cerr << "image " << FLAGS_image << ": " << stats.num_segments
              << " segment(s), max sampled error " << stats.max_error << " "
              << block.cameras[block.images[image].camera].unit << "\n";
  }
  for (const auto& stage : block.images[image].chain.G()) {
    if (stage.model->corrects_observation()) {
      std::cerr << "image " << FLAGS_image << ": correction '" << stage.model->name()
                << "' corrects the observation (backward); projecting inverts it by Newton to "
                << uniat::models::ObservationCorrection::kInverseTolerance << " "
                << block.cameras[block.images[image].camera].unit << "\n";
    }
  }
  std::ostringstream out;
  out << std::setprecision(12);
  int failed = 0;
  for (const auto& p : points) {
    Eigen::Vector2d xpk;
    if (!projector.Project(p.Xbar, &xpk)) {
      std::cerr << "uniat: point " << p.id << " does not project into image " << FLAGS_image
                << "\n";
      ++failed;
      continue;
    }
    out << p.id << " " << xpk[0] << " " << xpk[1] << "\n";
  }
  std::cout << out.str();
  if (projector.outside_count() > 0) {
    std::cerr << projector.outside_count()
              << " point(s) outside the table's box were projected rigorously\n";
  }
  if (FLAGS_time && !points.empty()) {
    long n = 0;
    const auto start = std::chrono::steady_clock::now();
    double seconds = 0.0;
    Eigen::Vector2d sink = Eigen::Vector2d::Zero();
    while (seconds < 0.3) {
      for (const auto& p : points) {
        Eigen::Vector2d xpk;
        if (projector.Project(p.Xbar, &xpk)) sink += xpk;
        ++n;
      }
      seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    std::cerr << (FLAGS_rigorous ? "rigorous" : "universal") << ": " << n << " projections in "
              << seconds << " s = " << std::setprecision(4) << n / seconds
              << " projections per second" << (sink.allFinite() ? "" : " (non-finite)") << "\n";
  }
  return failed > 0 ? 3 : EXIT_SUCCESS;
}

int RunCompare(const std::string& project_path) {
  if (FLAGS_grid < 2 || FLAGS_grid > kMaxGrid) {
    return Fail("compare: --grid must be >= 2 and <= " + std::to_string(kMaxGrid) + ", not " +
                std::to_string(FLAGS_grid));
  }
  const uniat::io::Project project = uniat::io::ReadProject(project_path);
  if (!FLAGS_json.empty()) CheckSingleOutput(FLAGS_json, InputsOf(project_path, project));
  uniat::adjust::CompareOptions options;
  options.grid_per_axis = FLAGS_grid;
  std::cout << "| image | segments | points | grid | max diff | rms diff | tolerance | unit | |\n"
               "|---|---:|---:|---:|---:|---:|---:|---|---|\n";
  const auto results = uniat::adjust::CompareUniversalRigorous(
      project.block, options, [](const uniat::adjust::ImageComparison& c) {
        std::ostringstream row;
        row << std::setprecision(3);
        if (!c.error.empty()) {
          row << "| " << c.image_id << " | | | | | | | | " << c.error << " |";
        } else {
          row << "| " << c.image_id << " | " << c.segments << " | " << c.num_points << " | "
              << c.num_grid << " | " << c.max_diff << " | " << c.rms_diff << " | "
              << c.tolerance << " | " << c.unit << " | " << (c.ok() ? "ok" : "ABOVE TOLERANCE")
              << " |";
        }
        std::cout << row.str() << std::endl;
      });
  int bad = 0, segments = 0;
  double worst = 0.0;
  nlohmann::json json = nlohmann::json::array();
  for (const auto& c : results) {
    if (!c.ok()) ++bad;
    segments += c.segments;
    worst = std::max(worst, c.error.empty() ? c.max_diff / c.tolerance : 0.0);
    json.push_back({{"image", c.image_id},
                    {"segments", c.segments},
                    {"build_max_error", c.build_max_error},
                    {"met_tolerance", c.met_tolerance},
                    {"points", c.num_points},
                    {"grid_points", c.num_grid},
                    {"max_diff", c.max_diff},
                    {"rms_diff", c.rms_diff},
                    {"tolerance", c.tolerance},
                    {"unit", c.unit},
                    {"ok", c.ok()},
                    {"error", c.error}});
  }
  std::cout << "\n" << results.size() << " image(s), " << segments << " segment(s); worst "
            << std::setprecision(3) << worst << " of the tolerance; "
            << (bad == 0 ? "all within tolerance" : std::to_string(bad) + " image(s) not ok")
            << "\n";
  if (!FLAGS_json.empty()) {
    uniat::io::WriteFileAtomically(FLAGS_json,
                                   nlohmann::json{{"images", json}, {"ok", bad == 0}}.dump(1) + "\n");
  }
  return bad == 0 ? EXIT_SUCCESS : 1;
}

// --evaluation overrides the project's "segments": {"evaluation": ...}.
bool ApplyEvaluationFlag(uniat::adjust::Block* block, std::string* error) {
  if (FLAGS_evaluation.empty()) return true;
  if (!uniat::models::ParseEvaluationMode(FLAGS_evaluation, &block->evaluation_mode)) {
    *error = "--evaluation must be auto, table or direct, not '" + FLAGS_evaluation + "'";
    return false;
  }
  return true;
}

std::string Vector3Text(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out << std::setprecision(3) << v[0] << " × " << v[1] << " × " << v[2];
  return out.str();
}

int RunSegments(const std::string& project_path) {
  uniat::io::Project project = uniat::io::ReadProject(project_path);
  if (!FLAGS_json.empty()) CheckSingleOutput(FLAGS_json, InputsOf(project_path, project));
  std::string bad_mode;
  if (!ApplyEvaluationFlag(&project.block, &bad_mode)) return Fail(bad_mode);
  uniat::adjust::SegmentsOptions options;
  options.image_id = FLAGS_image;
  std::cout << "| image | evaluation | segments | smallest segment | largest segment | KiB | "
               "max error (build) | max error (unsampled) | tolerance | unit | table ns | chain ns | why |\n"
               "|---|---|---:|---|---|---:|---:|---:|---:|---|---:|---:|---|\n";
  std::vector<uniat::adjust::ImageSegments> results;
  std::string error;
  const bool found = uniat::adjust::DescribeSegments(
      project.block, options,
      [](const uniat::adjust::ImageSegments& s) {
        std::ostringstream row;
        row << std::setprecision(3);
        if (!s.ok()) {
          row << "| " << s.image_id << " | | | | | | | | | | | | " << s.error << " |";
        } else {
          row << "| " << s.image_id << " | "
              << (s.choice.table ? (s.choice.exact ? "table (exact)" : "table") : "direct") << " | "
              << s.segments << " | " << (s.segments > 0 ? Vector3Text(s.smallest_segment) : "")
              << " | " << (s.segments > 0 ? Vector3Text(s.largest_segment) : "") << " | "
              << s.memory_bytes / 1024.0 << " | " << s.choice.max_error << " | "
              << s.unsampled.max_error << " | " << s.tolerance << " | " << s.unit << " | "
              << s.choice.table_ns << " | " << s.choice.direct_ns << " | " << s.choice.reason
              << (s.box_from_points ? " (box: the observed points; the format misses the heights)"
                                    : "")
              << " |";
        }
        std::cout << row.str() << std::endl;
      },
      &results, &error);
  if (!found) return Fail("segments: " + error + " in " + project_path);
  int bad = 0, tables = 0, segments = 0;
  nlohmann::json json = nlohmann::json::array();
  for (const auto& s : results) {
    const bool within = s.ok() && (!s.choice.table || s.unsampled.max_error <= s.tolerance);
    if (!within) ++bad;
    if (s.choice.table) ++tables;
    segments += s.segments;
    json.push_back({{"image", s.image_id},
                    {"evaluation", s.choice.table ? "table" : "direct"},
                    {"exact", s.choice.exact},
                    {"reason", s.choice.reason},
                    {"box_from_points", s.box_from_points},
                    {"segments", s.segments},
                    {"smallest_segment", {s.smallest_segment[0], s.smallest_segment[1], s.smallest_segment[2]}},
                    {"largest_segment", {s.largest_segment[0], s.largest_segment[1], s.largest_segment[2]}},
                    {"memory_bytes", s.memory_bytes},
                    {"met_tolerance", s.choice.met_tolerance},
                    {"build_max_error", s.choice.max_error},
                    {"unsampled_max_error", s.unsampled.max_error},
                    {"unsampled_rms_error", s.unsampled.rms_error},
                    {"unsampled_points", s.unsampled.count},
                    {"build_seconds", s.choice.build_seconds},
                    {"table_ns", s.choice.table_ns},
                    {"chain_ns", s.choice.direct_ns},
                    {"tolerance", s.tolerance},
                    {"unit", s.unit},
                    {"error", s.error}});
  }
  std::cout << "\n" << results.size() << " image(s): " << tables << " tabulated, "
            << results.size() - tables << " evaluated directly; " << segments
            << " segment(s) in the candidate tables; "
            << (bad == 0 ? "every table within tolerance" : std::to_string(bad) + " image(s) not ok")
            << "\n";
  if (!FLAGS_json.empty()) {
    uniat::io::WriteFileAtomically(FLAGS_json,
                                   nlohmann::json{{"images", json}, {"ok", bad == 0}}.dump(1) + "\n");
  }
  return bad == 0 ? EXIT_SUCCESS : 1;
}

bool IsSet(const char* flag) { return !gflags::GetCommandLineFlagInfoOrDie(flag).is_default; }

uniat::io::Project ReadInput(const std::string& path) {
  if (FLAGS_input_format == "bal") return uniat::io::ReadBal(path);
  if (FLAGS_input_format == "colmap") return uniat::io::ReadColmap(path);
  if (FLAGS_input_format == "colmap-binary") return uniat::io::ReadColmapBinary(path);
  if (FLAGS_input_format == "photomodeler") {
    uniat::io::PhotoModelerOptions options;
    options.control_file = FLAGS_control;
    options.lens_model = FLAGS_lens_model;
    if (!uniat::io::ParseInterior(FLAGS_interior, &options.interior)) {
      throw std::invalid_argument("--interior must be export, all or fixed, not '" +
                                  FLAGS_interior + "'");
    }
    return uniat::io::ReadPhotoModeler(path, options);
  }
  if (FLAGS_input_format != "project") {
    throw std::invalid_argument(
        "--input_format must be project, bal, colmap, colmap-binary or photomodeler, not '" +
        FLAGS_input_format + "'");
  }
  return uniat::io::ReadProject(path);
}

int RunConvert(const std::string& input) {
  if (FLAGS_out.empty()) return Fail("convert: --out is required (a folder for project, a file for bal)");
  if (FLAGS_output_format != "bal" && FLAGS_output_format != "colmap" &&
      FLAGS_output_format != "colmap-binary" && FLAGS_output_format != "project") {
    return Fail("convert: --output_format must be project, bal, colmap or colmap-binary");
  }
  CheckSingleOutput(FLAGS_out, {input});  // before the reader's warnings
  uniat::io::Project project = ReadInput(input);
  for (const std::string& w : project.warnings) std::cerr << "uniat: warning: " << w << "\n";
  const std::vector<std::string> inputs = InputsOf(input, project);
  if (!FLAGS_fit_lens_model.empty()) {
    std::shared_ptr<const uniat::models::ImageCorrection> target =
        uniat::models::DefaultRegistry().MakeCorrection(FLAGS_fit_lens_model);
    if (!target) return Fail("convert: --fit_lens_model: no image correction '" + FLAGS_fit_lens_model + "'");
    std::vector<std::string> fits;
    std::string error;
    if (!uniat::adjust::RefitLensModels(&project.block, target, &fits, &error)) {
      return Fail("convert: " + error);
    }
    for (const std::string& f : fits) std::cout << f << "\n";
  }
  if (FLAGS_output_format == "bal") {
    CheckSingleOutput(FLAGS_out, inputs);
    uniat::io::WriteBal(FLAGS_out, project.block);
  } else if (FLAGS_output_format == "colmap" && FLAGS_input_format == "colmap-binary") {
    // Between COLMAP's own layouts: transcoded exactly, not through the block.
    WriteOutputSet(FLAGS_out, inputs, [&](const std::string& dir) {
      uniat::io::ColmapBinaryToText(input, dir);
    });
  } else if (FLAGS_output_format == "colmap-binary" && FLAGS_input_format == "colmap") {
    WriteOutputSet(FLAGS_out, inputs, [&](const std::string& dir) {
      uniat::io::ColmapTextToBinary(input, dir);
    });
  } else if (FLAGS_output_format == "colmap") {
    WriteOutputSet(FLAGS_out, inputs, [&](const std::string& dir) {
      uniat::io::WriteColmap(dir, project.block);
    });
  } else if (FLAGS_output_format == "colmap-binary") {
    WriteOutputSet(FLAGS_out, inputs, [&](const std::string& dir) {
      uniat::io::WriteColmapBinary(dir, project.block);
    });
  } else {
    WriteOutputSet(FLAGS_out, inputs, [&](const std::string& dir) {
      uniat::io::WriteProject(dir, project.block, "converted from " + input, project.rotation);
    });
  }
  std::cout << "wrote " << FLAGS_out << "\n";
  return EXIT_SUCCESS;
}

int RunAdjust(const std::string& project_path) {
  if (FLAGS_out.empty()) return Fail("adjust: --out=DIR is required");
  if (std::string error; !uniat::io::CheckOutputPath(FLAGS_out, {project_path}, &error)) {
    return Fail("adjust: " + error);
  }
  const auto read_start = std::chrono::steady_clock::now();
  uniat::io::Project project = ReadInput(project_path);
  const double read_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
  for (const std::string& w : project.warnings) std::cerr << "uniat: warning: " << w << "\n";
  uniat::adjust::AdjustOptions options = project.adjust_options;
  if (IsSet("residual") && !uniat::adjust::ParseResidualKind(FLAGS_residual, &options.residual)) {
    return Fail("adjust: --residual must be universal or rigorous");
  }
  if (IsSet("robustify") && !uniat::adjust::ParseLossKind(FLAGS_robustify, &options.loss)) {
    return Fail("adjust: --robustify must be none, huber or cauchy");
  }
  if (IsSet("linear_solver")) options.linear_solver = FLAGS_linear_solver;
  if (IsSet("preconditioner")) options.preconditioner = FLAGS_preconditioner;
  if (IsSet("num_iterations")) options.num_iterations = FLAGS_num_iterations;
  if (IsSet("num_threads")) options.num_threads = FLAGS_num_threads;
  if (IsSet("robust_scale")) options.loss_scale = FLAGS_robust_scale;
  if (IsSet("flag_threshold")) options.flag_threshold = FLAGS_flag_threshold;
  if (IsSet("covariance")) options.compute_covariance = FLAGS_covariance;
  if (FLAGS_snooping != "flag" && FLAGS_snooping != "iterate") {
    return Fail("adjust: --snooping must be flag or iterate");
  }
  options.snooping_iterate = FLAGS_snooping == "iterate";
  std::string error;
  if (!ApplyEvaluationFlag(&project.block, &error)) return Fail("adjust: " + error);
  if (!options.Check(&error)) return Fail("adjust: " + error);
  // The output set is staged before the solve: a refused --out costs nothing,
  // and a failed solve leaves the old set as it was.
  uniat::io::OutputSet output;
  if (!output.Begin(FLAGS_out, InputsOf(project_path, project), &error)) {
    return Fail("adjust: " + error);
  }
  std::cout << "uniat adjust: " << project.block.images.size() << " images, "
            << project.block.points.size() << " points, " << project.block.observations.size()
            << " observations; " << uniat::adjust::ToString(options.residual) << " residual"
            << std::endl;
  uniat::adjust::AdjustResult result;
  if (!uniat::adjust::AdjustWithSnooping(options, &project.block, &result, &error)) return Fail(error);
  for (const std::string& w : result.warnings) std::cerr << "uniat: warning: " << w << "\n";
  const std::vector<std::string> written =
      uniat::io::WriteAdjustmentOutputs(output.staging(), project, options, result, read_seconds);
  if (!output.Commit(&error)) return Fail("adjust: " + error);
  std::cout << "\n" << result.summary.BriefReport() << "\n"
            << "sigma0 " << std::setprecision(4) << result.sigma0 << ", redundancy "
            << result.redundancy << ", RMS image residual " << result.rms_image_residual << " "
            << (project.block.cameras.empty() ? "" : project.block.cameras[0].unit) << ", "
            << result.flagged.size() << " flagged\n"
            << "datum: " << result.datum << "\n";
  if (result.check_points.count > 0) {
    std::cout << "check points: " << result.check_points.count << ", RMSE X " << result.check_points.rmse_x
              << " Y " << result.check_points.rmse_y << " Z " << result.check_points.rmse_z << "\n";
  }
  std::string names;
  for (const std::string& name : written) names += (names.empty() ? "" : ",") + name;
  std::cout << "wrote " << FLAGS_out << "/{" << names << "}\n";
  return result.IsSolutionUsable() ? EXIT_SUCCESS : 2;
}

// The frame block's size from --strips, --images_per_strip, the overlaps and
// --points_per_image, within bounds a block can have.
bool FrameBlockSizeFromFlags(uniat::adjust::FrameBlockOptions* o, std::string* error) {
  if (FLAGS_strips < 1 || FLAGS_strips > 1000 || FLAGS_images_per_strip < 2 ||
      FLAGS_images_per_strip > 10000 || FLAGS_strips * FLAGS_images_per_strip > 100000) {
    *error = "--strips must be in [1, 1000], --images_per_strip in [2, 10000], at most 100000 images";
    return false;
  }
  if (!(FLAGS_forward_overlap > 0.0 && FLAGS_forward_overlap <= 0.95) ||
      !(FLAGS_side_overlap >= 0.0 && FLAGS_side_overlap <= 0.95)) {
    *error = "--forward_overlap must be in (0, 0.95] and --side_overlap in [0, 0.95]";
    return false;
  }
  if (FLAGS_points_per_image < 0 || FLAGS_points_per_image > 100000) {
    *error = "--points_per_image must be in [0, 100000]";
    return false;
  }
  o->strips = FLAGS_strips;
  o->images_per_strip = FLAGS_images_per_strip;
  o->forward_overlap = FLAGS_forward_overlap;
  o->side_overlap = FLAGS_side_overlap;
  if (FLAGS_points_per_image > 0) {
    o->tie_points = std::max(1, static_cast<int>(FLAGS_points_per_image * o->strips * o->images_per_strip *
                                                 (1.0 - o->forward_overlap) * (1.0 - o->side_overlap)));
  }
  return true;
}

constexpr const char* kSimulateKinds = "frame-block, utm-block, two-media, cylinder, pushbroom-pair, rpc-pair";

int RunSimulate(const std::string& kind) {
  if (FLAGS_out.empty()) return Fail("simulate: --out=DIR is required");
  if (FLAGS_seed < 0) return Fail("simulate: --seed must be >= 0, not " + std::to_string(FLAGS_seed));
  uniat::adjust::SimulatedBlock sim;
  const uint32_t seed = static_cast<uint32_t>(FLAGS_seed);
  if (kind == "frame-block") {
    uniat::adjust::FrameBlockOptions options;
    options.seed = seed;
    if (std::string error; !FrameBlockSizeFromFlags(&options, &error)) return Fail("simulate: " + error);
    sim = uniat::adjust::SimulateFrameBlock(options);
  } else if (kind == "utm-block") {
    uniat::adjust::UtmBlockOptions options;
    if (IsSet("seed")) options.frame.seed = seed;
    sim = uniat::adjust::SimulateUtmBlock(options);
  } else if (kind == "two-media") {
    uniat::adjust::TwoMediaBlockOptions options;
    if (IsSet("seed")) options.frame.seed = seed;
    sim = uniat::adjust::SimulateTwoMediaBlock(options);
  } else if (kind == "cylinder") {
    uniat::adjust::CylinderBlockOptions options;
    if (IsSet("seed")) options.seed = seed;
    sim = uniat::adjust::SimulateCylinderBlock(options);
  } else if (kind == "pushbroom-pair") {
    // The simulator's defaults: the ephemeris and attitude as weighted
    // observations (priors.txt), all of them adjusted.
    uniat::adjust::PushbroomPairOptions options;
    if (IsSet("seed")) options.seed = seed;
    sim = uniat::adjust::SimulatePushbroomPair(options);
  } else if (kind == "rpc-pair") {
    // The pushbroom pair as RPC files (<image>_RPC.TXT beside project.json)
    // with a known affine bias; the truth's 96 RPC parameters in
    // truth_images.json (truth_images.txt has no row for an RPC).
    uniat::adjust::RpcPairOptions options;
    if (IsSet("seed")) options.pushbroom.seed = seed;
    const uniat::adjust::SimulatedRpcPair pair = uniat::adjust::SimulateRpcPair(options);
    WriteOutputSet(FLAGS_out, {}, [&](const std::string& dir) {
      uniat::io::WriteRpcProject(dir, pair.sim.block, pair.sim.description);
      uniat::io::WriteTruth(dir, pair.sim.truth);
    });
    std::cout << pair.sim.description << ": " << pair.sim.block.images.size() << " images, "
              << pair.sim.block.points.size() << " points, " << pair.sim.block.observations.size()
              << " observations; RPC fit error " << pair.fits[0].max_error_px << ", "
              << pair.fits[1].max_error_px << " px (max at " << pair.fits[0].check_points
              << " check nodes) -> " << FLAGS_out << "/project.json\n";
    return EXIT_SUCCESS;
  } else {
    return Fail("simulate: unknown block '" + kind + "' (" + kSimulateKinds + ")");
  }
  WriteOutputSet(FLAGS_out, {}, [&](const std::string& dir) {
    uniat::io::WriteProject(dir, sim.block, sim.description);
    uniat::io::WriteTruth(dir, sim.truth);
  });
  std::cout << sim.description << ": " << sim.block.images.size() << " images, "
            << sim.block.points.size() << " points, " << sim.block.observations.size()
            << " observations -> " << FLAGS_out << "/project.json\n";
  return EXIT_SUCCESS;
}

int RunModels() {
  const auto& registry = uniat::models::DefaultRegistry();
  auto print = [](const char* kind, const uniat::models::Model& m) {
    std::cout << kind << " " << m.name() << ": " << m.description() << "\n";
    for (const auto& p : m.params_info()) {
      std::cout << "  " << kind << " " << m.name() << " " << p.name << " [" << p.unit
                << "] default " << p.default_value << (p.adjustable ? " adjustable" : " fixed")
                << " — " << p.description << "\n";
    }
  };
  for (const auto& n : registry.TransformNames()) print("U", *registry.MakeTransform(n));
  for (const auto& n : registry.TakingModelNames()) print("F", *registry.MakeTakingModel(n));
  // Models whose images bring a data file ("model_data").
  for (const auto& n : uniat::io::DataTakingModelNames()) {
    print("F", *uniat::io::DataTakingModelDescription(n));
  }
  for (const auto& n : registry.CorrectionNames()) {
    const auto G = registry.MakeCorrection(n);
    print("G", *G);
    std::cout << "  G " << G->name() << " is "
              << (G->corrects_observation()
                      ? "backward: corrects the observation, x'_c = x'_k + D(x'_k); the "
                        "residual is formed in corrected coordinates; object -> image inverts "
                        "it by Newton to 1e-10 camera units"
                      : "forward: evaluated at the ideal point, x'_k = G(x')")
              << "\n";
  }
  return EXIT_SUCCESS;
}

// Sensor-model plugins (docs/PLUGINS.md): --plugin=PATH or --plugin PATH,
// for any command and repeatable, taken out of argv before gflags (which
// keeps only a flag's last value); loaded after the libraries in
// UNIAT_PLUGIN_PATH, into the registry, before the command runs.
std::vector<std::string> TakePluginFlags(int* argc, char** argv) {
  std::vector<std::string> paths;
  int kept = 1;
  for (int i = 1; i < *argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") {
      while (i < *argc) argv[kept++] = argv[i++];
      break;
    }
    if (arg.rfind("--plugin=", 0) == 0) {
      paths.push_back(arg.substr(9));
    } else if (arg.rfind("-plugin=", 0) == 0) {
      paths.push_back(arg.substr(8));
    } else if (arg == "--plugin" || arg == "-plugin") {
      paths.push_back(i + 1 < *argc ? argv[++i] : "");
    } else {
      argv[kept++] = argv[i];
    }
  }
  *argc = kept;
  argv[kept] = nullptr;
  return paths;
}

bool LoadPlugins(const std::vector<std::string>& paths, std::string* error) {
  uniat::models::ModelRegistry& registry = uniat::models::DefaultRegistry();
  const char* dirs = std::getenv("UNIAT_PLUGIN_PATH");
  if (dirs != nullptr && !uniat::models::LoadPluginDirectories(dirs, &registry, error)) return false;
  for (const std::string& path : paths) {
    if (path.empty()) {
      *error = "--plugin needs a PATH (--plugin=PATH)";
      return false;
    }
    if (!uniat::models::LoadPlugin(path, &registry, error)) return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage(kUsage);
  const std::vector<std::string> plugin_paths = TakePluginFlags(&argc, argv);
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  google::InitGoogleLogging(argv[0]);
  if (std::string plugin_error; !LoadPlugins(plugin_paths, &plugin_error)) return Fail(plugin_error);
  if (argc < 2) {
    std::cerr << kUsage;
    return EXIT_FAILURE;
  }
  const std::string command = argv[1];
  try {
    if (command == "models") return RunModels();
    if (command == "help" || command == "--help") {
      std::cout << kUsage;
      return EXIT_SUCCESS;
    }
    if (command != "project" && command != "compare" && command != "adjust" &&
        command != "simulate" && command != "convert" && command != "segments") {
      return Fail("unknown command '" + command +
                  "' (project, compare, adjust, simulate, convert, segments, models)");
    }
    if (argc != 3) {
      return Fail(command + (command == "simulate" ? ": expected exactly one block kind (" + std::string(kSimulateKinds) + ")"
                                                   : ": expected exactly one PROJECT file"));
    }
    if (command == "project") return RunProject(argv[2]);
    if (command == "adjust") return RunAdjust(argv[2]);
    if (command == "simulate") return RunSimulate(argv[2]);
    if (command == "convert") return RunConvert(argv[2]);
    if (command == "segments") return RunSegments(argv[2]);
    return RunCompare(argv[2]);
  } catch (const std::exception& e) {
    return Fail(e.what());
  }
}
