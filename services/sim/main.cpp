// pitsense-sim --scene FILE [--validate] ... | --random-scene SEED --out FILE
// (services/sim/README.md)
#include <iostream>

#include "pitsense/sim/scene.hpp"
#include "sim_node.hpp"

int main(int argc, char** argv) {
  using namespace pitsense;
  std::vector<std::string> args(argv + 1, argv + argc);
  auto opt = sim_service::parse_args(args);
  if (!opt) {
    std::cerr << opt.error().message << "\n";
    return 2;
  }
  if (opt->random_scene_seed) return sim_service::write_random_scene(opt.value());
  auto scene = sim::load_scene(opt->scene_file);
  if (!scene) {
    std::cerr << scene.error().message << "\n";
    return 1;
  }
  if (opt->seed) scene->seed = *opt->seed;
  if (opt->duration_s) scene->duration_s = *opt->duration_s;
  if (opt->validate) {
    std::cout << opt->scene_file << ": valid (" << scene->objects.size() << " objects, "
              << scene->lidars.size() << " LiDARs)\n";
    return 0;
  }
  return sim_service::run(opt.value(), std::move(scene.value()));
}
