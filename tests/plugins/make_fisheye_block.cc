// Generates data/synthetic/fisheye-block: the convergent close-range block
// of the fisheye plugin, with its truth (sim/simulate_convergent.h).
//
//   make_fisheye_block PLUGIN OUT_DIR
//
// PLUGIN is the fisheye library (<build>/plugins/fisheye/libuniat_fisheye.so).
// The block is fixed by kSeed and the options below; the test
// plugins.fisheye_block_regenerates checks that the shipped files are what
// this writes.

#include <cstdlib>
#include <iostream>
#include <string>

#include "sim/simulate_convergent.h"
#include "io/project_writer.h"
#include "models/plugin.h"
#include "models/registry.h"

namespace {
constexpr uint32_t kSeed = 6;
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_fisheye_block PLUGIN OUT_DIR\n";
    return EXIT_FAILURE;
  }
  uniat::models::ModelRegistry& registry = uniat::models::DefaultRegistry();
  std::string error;
  if (!uniat::models::LoadPlugin(argv[1], &registry, &error)) {
    std::cerr << "make_fisheye_block: " << error << "\n";
    return EXIT_FAILURE;
  }
  uniat::adjust::ConvergentBlockOptions o;
  o.seed = kSeed;
  // 1600 x 1200 px, c = 450 px/rad: 102° off the axis at the format's side,
  // 127° in its corners.
  o.extent = Eigen::Vector4d(-800.0, -600.0, 800.0, 600.0);
  o.camera_truth = {{"c", 450.0}, {"xp_H", 6.5}, {"yp_H", -4.0}};
  o.camera_start = {{"c", 455.0}, {"xp_H", 0.0}, {"yp_H", 0.0}};
  o.free_camera_params = {"c", "xp_H", "yp_H"};
  o.image_sigma = 0.3;
  uniat::adjust::SimulatedBlock sim;
  if (!uniat::adjust::SimulateConvergentBlock(o, registry.MakeTakingModel("fisheye"), &sim,
                                              &error)) {
    std::cerr << "make_fisheye_block: " << error << "\n";
    return EXIT_FAILURE;
  }
  try {
    uniat::io::WriteProject(argv[2], sim.block, sim.description);
    uniat::io::WriteTruth(argv[2], sim.truth);
  } catch (const std::exception& e) {
    std::cerr << "make_fisheye_block: " << e.what() << "\n";
    return EXIT_FAILURE;
  }
  std::cout << sim.description << ": " << sim.block.images.size() << " images, "
            << sim.block.points.size() << " points, " << sim.block.observations.size()
            << " observations -> " << argv[2] << "\n";
  return EXIT_SUCCESS;
}
