// pitsense-recorder --out DIR [--lidars left,right] [--no-pcd] [--clouds assembled,conditioned]
//                   [--machines a,b,c]
//                   [--lost-after S] [--machine NAME] [--dds cyclone|fastdds] [--domain N]
//                   [--dds-xml FILE] [--dds-security DIR] [--dds-identity NAME]
// Subscribes to the clouds, frames, pose and diagnostics and writes them to DIR (see
// recorder_node.hpp). Ends on SIGINT/SIGTERM, flushing every file.
//
// Fleet (--machines a,b,c): one recorder per machine into DIR/<machine>/, under that machine's
// topic names (/a/pitsense/...); raw frames only with an explicit --lidars (they stay on the
// shovel otherwise). Every second it checks each machine: "lost" when its pose stopped for
// --lost-after seconds (default 2), "duplicate" when its pose topic has more than one publisher
// (two hosts with one machine name); events go to stdout and DIR/fleet.csv, the state to the
// recorder's diagnostics ("pitsense-recorder: fleet"); on exit it prints the CDR bytes per
// machine and topic class ("FLEET bytes ...").
#include <chrono>
#include <cinttypes>
#include <filesystem>
#include <cstdio>
#include <cstring>
#include <map>
#include <iostream>
#include <sstream>

#include "pitsense/io/signals.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/service/bus.hpp"
#include "recorder_node.hpp"

using namespace pitsense;

namespace {
int64_t utc_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The fleet recorder: one RecorderNode per machine, each into out/<machine>/, and a watch of
// every machine's pose stream (lost / duplicate) reported on stdout, out/fleet.csv and the
// recorder's diagnostics.
int run_fleet(bus::Participant& p, recorder::Options base, const std::vector<bus::Names>& machines,
              bool lidars_given, double lost_after_s) {
  if (!lidars_given) base.lidar_ids.clear();  // raw frames stay on the shovel
  std::error_code ec;
  std::filesystem::create_directories(base.out_dir, ec);
  std::FILE* events = std::fopen((base.out_dir + "/fleet.csv").c_str(), "w");
  if (!events) {
    std::cerr << "pitsense-recorder: cannot create " << base.out_dir << "/fleet.csv\n";
    return 1;
  }
  std::fputs("utc_ns,machine,event,detail\n", events);
  std::vector<std::unique_ptr<recorder::RecorderNode>> nodes;
  for (const auto& m : machines) {
    recorder::Options o = base;
    o.names = m;
    o.out_dir = base.out_dir + "/" + m.machine();
    o.count_bytes = true;
    auto n = recorder::RecorderNode::create(p.shared_from_this(), o);
    if (!n.ok()) {
      std::cerr << "pitsense-recorder: " << m.machine() << ": " << n.error().to_string() << "\n";
      std::fclose(events);
      return 1;
    }
    nodes.push_back(std::move(n.value()));
  }
  auto diag = p.advertise<msg::DiagnosticArray>(p.names().topic(bus::Topic::kDiagnostics),
                                                bus::topic_spec(bus::Topic::kDiagnostics).qos);
  std::cout << "recorder: fleet of " << machines.size() << " machines into " << base.out_dir
            << " (lost after " << lost_after_s << " s without pose)" << std::endl;
  enum class State { kWaiting, kAlive, kLost };
  std::vector<State> state(machines.size(), State::kWaiting);
  std::vector<bool> duplicate(machines.size(), false);
  auto event = [&](size_t i, const char* what, const std::string& detail) {
    std::cout << "recorder: machine " << machines[i].machine() << " " << what << " (" << detail << ")" << std::endl;
    std::fprintf(events, "%" PRId64 ",%s,%s,%s\n", utc_ns(), machines[i].machine().c_str(), what, detail.c_str());
    std::fflush(events);
  };
  const int64_t t0 = SteadyTime::now().ns;
  int tick = 0;
  while (!io::wait_for_shutdown(500)) {
    const int64_t now = SteadyTime::now().ns;
    msg::DiagnosticArray a;
    a.header.stamp = UtcTime{utc_ns()};
    msg::DiagnosticStatus st;
    st.name = "pitsense-recorder: fleet";
    st.level = msg::DiagnosticStatus::kOk;
    for (size_t i = 0; i < nodes.size(); ++i) {
      const recorder::MachineHealth h = nodes[i]->health();
      const double silent_s = (now - (h.last_pose_steady_ns ? h.last_pose_steady_ns : t0)) * 1e-9;
      if (h.last_pose_steady_ns && silent_s < lost_after_s && state[i] != State::kAlive) {
        event(i, "alive", "pose on " + machines[i].topic(bus::Topic::kPose));
        state[i] = State::kAlive;
      } else if (state[i] == State::kAlive && silent_s >= lost_after_s) {
        char d[96];
        std::snprintf(d, sizeof d, "no pose for %.1f s", silent_s);
        event(i, "lost", d);
        state[i] = State::kLost;
      }
      if ((h.pose_writers > 1) != duplicate[i]) {
        duplicate[i] = h.pose_writers > 1;
        event(i, duplicate[i] ? "duplicate" : "unique",
              std::to_string(h.pose_writers) + " publishers of " + machines[i].topic(bus::Topic::kPose) +
                  (duplicate[i] ? " (another participant uses this machine name)" : ""));
      }
      const char* s = state[i] == State::kAlive ? "alive" : state[i] == State::kLost ? "lost" : "waiting";
      if (state[i] == State::kLost || duplicate[i]) st.level = msg::DiagnosticStatus::kError;
      st.values.push_back({machines[i].machine(), std::string(s) + (duplicate[i] ? ", duplicate" : "") + ", " +
                                                      std::to_string(h.clouds) + " clouds"});
      if (state[i] == State::kLost || duplicate[i]) {
        st.message += (st.message.empty() ? "" : "; ") + machines[i].machine() + " " +
                      (duplicate[i] ? "duplicate machine name" : "lost");
      }
    }
    if (st.message.empty()) st.message = "every machine alive";
    a.status.push_back(st);
    if (diag.ok()) (void)diag.value()->publish(a);
    if (++tick % 10 == 0) {
      for (size_t i = 0; i < nodes.size(); ++i)
        std::cout << "recorder: " << machines[i].machine() << ": " << nodes[i]->progress() << std::endl;
    }
  }
  const double elapsed_s = (SteadyTime::now().ns - t0) * 1e-9;
  for (size_t i = 0; i < nodes.size(); ++i) {
    nodes[i]->stop();
    const recorder::MachineHealth h = nodes[i]->health();
    std::cout << "recorder: stopped " << machines[i].machine() << "; " << nodes[i]->progress()
              << ", foreign frames " << h.foreign_frames << std::endl;
    for (int c = 0; c < 4; ++c) {
      std::printf("FLEET bytes machine=%s class=%s samples=%" PRIu64 " cdr_bytes=%" PRIu64 " over_s=%.1f\n",
                  machines[i].machine().c_str(), bus::to_string(static_cast<bus::TopicClass>(c)).c_str(),
                  h.samples[c], h.bytes[c], elapsed_s);
    }
  }
  std::fflush(stdout);
  std::fclose(events);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  io::install_shutdown_handlers();
  auto bus_opts = bus::parse_options(argc, argv);
  if (!bus_opts.ok()) {
    std::cerr << "pitsense-recorder: " << bus_opts.error().to_string() << "\n";
    return 2;
  }
  recorder::Options opts;
  std::vector<bus::Names> machines;
  bool lidars_given = false;
  double lost_after_s = 2.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      opts.out_dir = argv[++i];
    } else if (a == "--machines" && i + 1 < argc) {
      auto m = bus::parse_machine_list(argv[++i], "--machines");
      if (!m.ok()) {
        std::cerr << "pitsense-recorder: " << m.error().to_string() << "\n";
        return 2;
      }
      machines = std::move(m.value());
    } else if (a == "--clouds" && i + 1 < argc) {
      const std::string v = argv[++i];
      opts.assembled = v == "assembled" || v == "assembled,conditioned" || v == "conditioned,assembled";
      opts.conditioned = v == "conditioned" || v == "assembled,conditioned" || v == "conditioned,assembled";
      if (!opts.assembled && !opts.conditioned) {
        std::cerr << "pitsense-recorder: --clouds: '" << v << "' (allowed: assembled, conditioned, assembled,conditioned)\n";
        return 2;
      }
    } else if (a == "--lost-after" && i + 1 < argc) {
      char* end = nullptr;
      lost_after_s = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end != '\0' || !(lost_after_s >= 0.1 && lost_after_s <= 3600)) {
        std::cerr << "pitsense-recorder: --lost-after: '" << argv[i] << "' is not a number of seconds in 0.1..3600\n";
        return 2;
      }
    } else if (a == "--lidars" && i + 1 < argc) {
      lidars_given = true;
      opts.lidar_ids.clear();
      std::stringstream ss(argv[++i]);
      for (std::string id; std::getline(ss, id, ',');) opts.lidar_ids.push_back(id);
    } else if (a == "--no-pcd") {
      opts.write_pcd = false;
    } else {
      std::cerr << "pitsense-recorder: unknown argument '" << a
                << "' (allowed: --out DIR, --lidars a,b, --no-pcd, --machines a,b, --clouds K, --lost-after S, --machine, --dds, --domain, --dds-xml, --dds-security, --dds-identity)\n";
      return 2;
    }
  }
  if (opts.out_dir.empty()) {
    std::cerr << "pitsense-recorder: --out DIR is required\n";
    return 2;
  }
  auto sbus = service::ServiceBus::open("pitsense-recorder", bus_opts.value());
  if (!sbus.ok()) {
    std::cerr << "pitsense-recorder: " << sbus.error().to_string() << "\n";
    return 1;
  }
  if (machines.empty()) {
    opts.names = sbus.value()->participant()->names();
    auto node = recorder::RecorderNode::create(sbus.value()->participant(), opts);
    if (!node.ok()) {
      std::cerr << "pitsense-recorder: " << node.error().to_string() << "\n";
      return 1;
    }
    std::cout << "recorder: writing to " << opts.out_dir << std::endl;
    while (!io::wait_for_shutdown(5000)) {
      std::cout << "recorder: " << node.value()->progress() << std::endl;
    }
    node.value()->stop();
    std::cout << "recorder: stopped; " << node.value()->progress() << std::endl;
  } else if (int rc = run_fleet(*sbus.value()->participant(), opts, machines, lidars_given, lost_after_s); rc != 0) {
    return rc;
  }
  sbus.value().reset();
  return 0;
}
