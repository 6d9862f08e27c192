// The bus participant of a service, opened the same way by every service (service::run and the
// services with their own main): plain, or secure with --dds-security DIR (bus::parse_options).
// A secure participant's start-up checks are printed (warnings) or refuse it (errors, the
// caller exits 1); while it runs, a thread publishes the identity's state on
// the machine's diagnostics topic (bus/topics.hpp; /pitsense/diagnostics by default) ("<name>: dds_security", WARN from 30 days before any certificate or
// the permissions grant expires, ERROR once one has), 2 s and 5 s after start and every 30 s.
//
//   auto sb = service::ServiceBus::open("pitsense-recorder", bus_opts.value());
//   if (!sb.ok()) { std::cerr << sb.error().to_string(); return 1; }
//   use (*sb)->participant();
#pragma once

#include <chrono>
#include <condition_variable>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"

namespace pitsense::service {

inline UtcTime utc_now() {
  return UtcTime{std::chrono::duration_cast<std::chrono::nanoseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count()};
}

/// One DiagnosticStatus from the security findings: the worst level, its messages.
inline msg::DiagnosticStatus security_status(const std::string& name, const std::string& identity,
                                             const std::vector<security::Finding>& findings) {
  msg::DiagnosticStatus s;
  s.name = name + ": dds_security";
  s.hardware_id = identity;
  security::Level worst = security::Level::kOk;
  for (const auto& f : findings) worst = std::max(worst, f.level);
  s.level = worst == security::Level::kOk     ? msg::DiagnosticStatus::kOk
            : worst == security::Level::kWarn ? msg::DiagnosticStatus::kWarn
                                              : msg::DiagnosticStatus::kError;
  for (const auto& f : findings) {
    if (f.level == worst && worst != security::Level::kOk) {
      s.message += (s.message.empty() ? "" : "; ") + f.message;
    }
    s.values.push_back({f.code, f.message});
  }
  if (s.message.empty()) s.message = "identity, permissions and governance valid";
  return s;
}

class ServiceBus {
 public:
  static Result<std::unique_ptr<ServiceBus>> open(const std::string& name, bus::ParticipantOptions opts) {
    opts.name = name;
    std::unique_ptr<ServiceBus> sb(new ServiceBus(name, opts));
    if (!opts.security_dir.empty()) {
      for (const auto& f : bus::check_security(opts, utc_now())) {
        if (f.level == security::Level::kWarn) std::cerr << name << ": WARN dds_security: " << f.message << "\n";
      }
    }
    auto p = bus::Participant::create(opts);  // refuses a secure participant that fails the checks
    if (!p.ok()) return p.error();
    sb->participant_ = p.value();
    if (!opts.security_dir.empty()) {
      auto files = bus::security_files(opts);
      sb->identity_ = files.ok() ? files->identity : opts.identity;
      auto pub = sb->participant_->advertise<msg::DiagnosticArray>(
          sb->participant_->names().topic(bus::Topic::kDiagnostics),
          bus::topic_spec(bus::Topic::kDiagnostics).qos);
      if (!pub.ok()) return pub.error();
      sb->diag_ = std::move(pub.value());
      std::cout << name << ": DDS Security on (identity '" << sb->identity_ << "' from " << opts.security_dir
                << ")" << std::endl;
      sb->thread_ = std::thread([raw = sb.get()] { raw->report_loop(); });
    }
    return sb;
  }
  ~ServiceBus() {
    {
      std::lock_guard lk(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    diag_.reset();
    if (participant_) participant_->shutdown();
  }
  ServiceBus(const ServiceBus&) = delete;
  ServiceBus& operator=(const ServiceBus&) = delete;

  const std::shared_ptr<bus::Participant>& participant() const { return participant_; }

 private:
  ServiceBus(std::string name, bus::ParticipantOptions opts) : name_(std::move(name)), opts_(std::move(opts)) {}

  void report_loop() {
    using namespace std::chrono_literals;
    const std::chrono::seconds waits[] = {2s, 3s};
    for (int i = 0;; ++i) {
      std::unique_lock lk(mu_);
      if (cv_.wait_for(lk, i < 2 ? waits[i] : 30s, [this] { return stop_; })) return;
      lk.unlock();
      msg::DiagnosticArray a;
      a.header.stamp = utc_now();
      a.status.push_back(security_status(name_, identity_, bus::check_security(opts_, a.header.stamp)));
      if (a.status.back().level != msg::DiagnosticStatus::kOk) {
        std::cerr << name_ << ": dds_security " << (a.status.back().level == msg::DiagnosticStatus::kWarn ? "WARN" : "ERROR")
                  << ": " << a.status.back().message << "\n";
      }
      (void)diag_->publish(a);
    }
  }

  std::string name_;
  bus::ParticipantOptions opts_;
  std::string identity_;
  std::shared_ptr<bus::Participant> participant_;
  std::unique_ptr<bus::Publisher<msg::DiagnosticArray>> diag_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace pitsense::service
