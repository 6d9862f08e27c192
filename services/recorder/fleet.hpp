// The fleet recorder (fleet.cpp): one RecorderNode per machine of Options::machines and the
// lost / duplicate watch of their pose streams, until shutdown. Returns the exit code.
#pragma once

#include "pitsense/bus/bus.hpp"
#include "recorder_node.hpp"

namespace pitsense::recorder {

int run_fleet(bus::Participant& p, Options options);

}  // namespace pitsense::recorder
