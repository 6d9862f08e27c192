#include <iostream>

#include "demo.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  auto opts = pitsense::demo::parse_args(args);
  if (!opts.ok()) {
    std::cerr << opts.error().message << "\n";
    return 2;
  }
  return pitsense::demo::run(opts.value());
}
