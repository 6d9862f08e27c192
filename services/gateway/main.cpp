// pitsense-gateway [--config FILE] [--validate] [--dds cyclone|fastdds] [--domain N] [--dds-xml
// FILE] DDS clouds, pose, fix, scans and status -> Foxglove WebSocket (foxglove.websocket.v1,
// protobuf) and a browser view at http://<bind>/. See services/gateway/README.md.
// Ends cleanly on SIGINT/SIGTERM.
#include "pitsense/service/main.hpp"

#include <string>

#include "gateway_node.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  using Node = gateway::GatewayNode;
  using Config = gateway::NodeConfig;
  return service::run<Config, Node>(
      argc, argv,
      {.name = "pitsense-gateway",
       .default_config = "deploy/config/gateway.yaml",
       .load = [](const std::string& f) { return gateway::load_config(f); },
       .describe_valid =
           [](const Config& c) {
             return std::to_string(c.channels.size()) + " channels on " + c.server.address + ":" +
                    std::to_string(c.server.port);
           },
       .describe_stopped =
           [](Node& node) {
             const auto n = node.server_counters();
             return "clients " + std::to_string(n.clients_accepted) + ", messages sent " +
                    std::to_string(n.messages_sent) + ", dropped " +
                    std::to_string(n.messages_dropped) + ", clients rejected " +
                    std::to_string(n.rejected_garbage + n.rejected_oversize +
                                   n.rejected_handshake_timeout + n.rejected_idle_timeout +
                                   n.rejected_queue_overflow + n.rejected_too_many_clients);
           }});
}
