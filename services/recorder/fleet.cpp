// The fleet recorder (pitsense-recorder --machines a,b,c): one RecorderNode per machine, each
// into out/<machine>/ under that machine's topic names, and a watch of every machine's pose
// stream: "lost" when it stopped for --lost-after seconds, "duplicate" when the pose topic has
// more than one publisher (two hosts with one machine name). Events go to stdout and
// out/fleet.csv, the state to the recorder's diagnostics ("pitsense-recorder: fleet"); on exit
// the CDR bytes per machine and topic class ("FLEET bytes ...").
#include "fleet.hpp"

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "pitsense/bus/topics.hpp"
#include "pitsense/io/signals.hpp"

namespace pitsense::recorder {

namespace {
int64_t utc_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

int run_fleet(bus::Participant& p, Options base) {
  const std::vector<bus::Names> machines = base.machines;
  const double lost_after_s = base.lost_after_s;
  const bool lidars_given = base.lidars_given;
  if (!lidars_given) base.lidar_ids.clear();  // raw frames stay on the shovel
  std::error_code ec;
  std::filesystem::create_directories(base.out_dir, ec);
  std::FILE* events = std::fopen((base.out_dir + "/fleet.csv").c_str(), "w");
  if (!events) {
    std::cerr << "pitsense-recorder: cannot create " << base.out_dir << "/fleet.csv\n";
    return 1;
  }
  std::fputs("utc_ns,machine,event,detail\n", events);
  std::vector<std::unique_ptr<RecorderNode>> nodes;
  for (const auto& m : machines) {
    Options o = base;
    o.machines.clear();
    o.names = m;
    o.out_dir = base.out_dir + "/" + m.machine();
    o.count_bytes = true;
    auto n = std::make_unique<RecorderNode>(o, p.shared_from_this());
    if (auto st = n->start(); !st.ok()) {
      std::cerr << "pitsense-recorder: " << m.machine() << ": " << st.error().to_string() << "\n";
      std::fclose(events);
      return 1;
    }
    nodes.push_back(std::move(n));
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
      const MachineHealth h = nodes[i]->health();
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
    const MachineHealth h = nodes[i]->health();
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

}  // namespace pitsense::recorder
