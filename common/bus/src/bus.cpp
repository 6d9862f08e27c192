// Vendor-neutral part of pitsense::bus: options, QoS profiles, topic names, and the typed
// front end (advertise/subscribe/serialize) instantiated for every supported domain type.
#include "pitsense/bus/bus.hpp"

#include <malloc.h>

#include <charconv>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>

#include "internal.hpp"
#include "pitsense/bus/topics.hpp"

namespace pitsense::bus {

namespace {
constexpr int32_t kMaxDomainId = 232;  // RTPS port mapping: 7400 + 250 * d + 13 < 65536

Result<int32_t> parse_domain(const std::string& text, const std::string& source) {
  int32_t v = -1;
  const char* b = text.data();
  const char* e = b + text.size();
  auto [ptr, ec] = std::from_chars(b, e, v);
  if (text.empty() || ec != std::errc() || ptr != e || v < 0 || v > kMaxDomainId) {
    return make_error("bad_domain_id",
                      "domain id '" + text + "' is not allowed (allowed: an integer 0.." +
                          std::to_string(kMaxDomainId) + ")",
                      source);
  }
  return v;
}

const char* getenv_or_null(const char* name) {
  const char* v = std::getenv(name);
  return (v != nullptr && *v != '\0') ? v : nullptr;
}

/// Both vendors serialise every written sample into a fresh buffer and deserialise every
/// received one into another, freed soon after. With glibc's defaults a MiB-sized buffer is
/// mmap'd and unmapped (or the heap top trimmed) each time, so every sample lands on fresh
/// pages: ~500 page faults per 2 MiB sample, which dominated the bus's CPU time and latency
/// (docs/bench/2026-12-22-bus.md: 2 MiB p50 28 ms -> 1.3 ms, 16 KiB 131 -> 335 MB/s). So the
/// first participant of a process keeps freed memory for reuse: buffers up to 64 MiB come from
/// the heap, and up to 256 MiB of free heap top are kept. GLIBC_TUNABLES naming either
/// setting wins (then this does nothing).
void keep_freed_memory_for_reuse() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* t = std::getenv("GLIBC_TUNABLES");
    if (t != nullptr && (std::strstr(t, "mmap_threshold") || std::strstr(t, "trim_threshold"))) {
      return;
    }
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
  });
}
}  // namespace

Result<Vendor> parse_vendor(const std::string& name) {
  if (name == "cyclone") return Vendor::kCyclone;
  if (name == "fastdds") return Vendor::kFastDds;
  return make_error("bad_dds_vendor",
                    "unknown DDS vendor '" + name + "' (allowed: cyclone, fastdds)");
}

std::string to_string(Vendor v) { return v == Vendor::kCyclone ? "cyclone" : "fastdds"; }

namespace qos {
Qos state() { return {Qos::Reliability::kReliable, Qos::Durability::kTransientLocal, 1}; }
Qos stream(int32_t depth) { return {Qos::Reliability::kReliable, Qos::Durability::kVolatile, depth}; }
Qos sensor() { return {Qos::Reliability::kBestEffort, Qos::Durability::kVolatile, 10}; }
Qos lossless() {
  return {Qos::Reliability::kReliable, Qos::Durability::kVolatile, 0, Qos::History::kKeepAll};
}
Qos cloud(int32_t depth) {
  return {Qos::Reliability::kReliable, Qos::Durability::kTransientLocal, depth};
}
}  // namespace qos

Result<ParticipantOptions> parse_options(int& argc, char** argv) {
  ParticipantOptions o;
  std::string vendor_arg, domain_arg, xml_arg, sec_arg, id_arg, key_arg, machine_arg;
  bool have_vendor = false, have_domain = false, have_xml = false, have_sec = false, have_id = false,
       have_key = false, have_machine = false;
  int out = argc > 0 ? 1 : 0;
  for (int i = out; i < argc; ++i) {
    std::string a = argv[i];
    auto take = [&](const std::string& flag, std::string& dst, bool& have) -> Result<bool> {
      if (a == flag) {
        if (i + 1 >= argc) {
          return make_error("missing_value", flag + " needs a value", flag);
        }
        dst = argv[++i];
        have = true;
        return true;
      }
      if (a.rfind(flag + "=", 0) == 0) {
        dst = a.substr(flag.size() + 1);
        have = true;
        return true;
      }
      return false;
    };
    bool consumed = false;
    for (auto [flag, dst, have] : {std::tuple{"--dds", &vendor_arg, &have_vendor},
                                   std::tuple{"--domain", &domain_arg, &have_domain},
                                   std::tuple{"--dds-xml", &xml_arg, &have_xml},
                                   std::tuple{"--dds-security", &sec_arg, &have_sec},
                                   std::tuple{"--dds-identity", &id_arg, &have_id},
                                   std::tuple{"--dds-security-key", &key_arg, &have_key},
                                   std::tuple{"--machine", &machine_arg, &have_machine}}) {
      auto r = take(flag, *dst, *have);
      if (!r.ok()) return r.error();
      if (r.value()) {
        consumed = true;
        break;
      }
    }
    if (!consumed) argv[out++] = argv[i];
  }
  if (argc > 0) {
    for (int i = out; i < argc; ++i) argv[i] = nullptr;
    argc = out;
  }

  if (!have_vendor) {
    if (const char* env = getenv_or_null("PITSENSE_DDS")) {
      vendor_arg = env;
      have_vendor = true;
    }
  }
  if (have_vendor) {
    auto v = parse_vendor(vendor_arg);
    if (!v.ok()) {
      Error e = v.error();
      e.where = argv != nullptr && have_vendor ? "--dds / PITSENSE_DDS" : "";
      return e;
    }
    o.vendor = v.value();
  }
  if (!have_domain) {
    if (const char* env = getenv_or_null("PITSENSE_DOMAIN")) {
      domain_arg = env;
      have_domain = true;
    } else if (const char* ros = getenv_or_null("ROS_DOMAIN_ID")) {
      domain_arg = ros;
      have_domain = true;
    }
  }
  if (have_domain) {
    auto d = parse_domain(domain_arg, "--domain / PITSENSE_DOMAIN / ROS_DOMAIN_ID");
    if (!d.ok()) return d.error();
    o.domain_id = d.value();
  }
  if (!have_xml) {
    const char* env = getenv_or_null(o.vendor == Vendor::kCyclone ? "CYCLONEDDS_URI"
                                                                  : "FASTRTPS_DEFAULT_PROFILES_FILE");
    if (env != nullptr) {
      xml_arg = env;
      if (xml_arg.rfind("file://", 0) == 0) xml_arg = xml_arg.substr(7);
      have_xml = true;
    }
  }
  if (have_xml) {
    auto st = internal::check_xml_file(xml_arg);
    if (!st.ok()) return st.error();
    o.xml_file = xml_arg;
  }
  if (!have_sec) {
    if (const char* env = getenv_or_null("PITSENSE_DDS_SECURITY")) {
      sec_arg = env;
      have_sec = true;
    }
  }
  if (!have_id) {
    if (const char* env = getenv_or_null("PITSENSE_DDS_IDENTITY")) {
      id_arg = env;
      have_id = true;
    }
  }
  if (!have_key) {
    if (const char* env = getenv_or_null("PITSENSE_DDS_SECURITY_KEY")) {
      key_arg = env;
      have_key = true;
    }
  }
  if (have_key) {
    if (key_arg.empty()) {
      return make_error("bad_dds_security_key", "--dds-security-key needs a file (the identity's PEM private key)",
                        "--dds-security-key / PITSENSE_DDS_SECURITY_KEY");
    }
    if (!have_sec) {
      return make_error("bad_dds_security_key",
                        "--dds-security-key '" + key_arg + "' without --dds-security DIR: a key alone is no identity",
                        "--dds-security-key / PITSENSE_DDS_SECURITY_KEY");
    }
    o.private_key = key_arg;
  }
  if (have_sec) {
    if (sec_arg.empty()) {
      return make_error("bad_dds_security", "--dds-security needs a folder (allowed: a folder made by deploy/security/make-pki.sh)",
                        "--dds-security / PITSENSE_DDS_SECURITY");
    }
    o.security_dir = sec_arg;
  }
  if (have_id) {
    if (!security::valid_identity_name(id_arg)) {
      return make_error("bad_dds_identity",
                        "identity '" + id_arg + "' is not allowed (allowed: a folder name of [A-Za-z0-9_.-])",
                        "--dds-identity / PITSENSE_DDS_IDENTITY");
    }
    o.identity = id_arg;
  }
  if (!have_machine) {
    if (const char* env = getenv_or_null("PITSENSE_MACHINE")) {
      machine_arg = env;
      have_machine = true;
    }
  }
  if (have_machine) {
    if (auto s = validate_machine(machine_arg); !s.ok()) {
      return make_error("bad_machine", s.error().message, "--machine / PITSENSE_MACHINE");
    }
    o.machine = machine_arg;
  }
  return o;
}

Names Participant::names() const { return Names::create(machine_).value(); }

std::string dds_topic_name(const std::string& ros_topic) {
  if (ros_topic.empty() || ros_topic[0] != '/') return "rt/" + ros_topic;
  return "rt" + ros_topic;
}

namespace internal {
Status check_xml_file(const std::string& path) {
  if (path.empty()) return Ok{};
  if (!path.empty() && path[0] == '<') return Ok{};  // inline XML (Cyclone style)
  std::ifstream f(path);
  if (!f.good()) {
    return make_error("bad_dds_xml",
                      "vendor XML file '" + path +
                          "' does not exist or is not readable (allowed: a readable Cyclone DDS "
                          "config or Fast DDS profiles XML file)",
                      path);
  }
  return Ok{};
}
}  // namespace internal

Result<std::shared_ptr<Participant>> Participant::create(const ParticipantOptions& options) {
  if (options.domain_id < 0 || options.domain_id > kMaxDomainId) {
    return make_error("bad_domain_id", "domain id '" + std::to_string(options.domain_id) +
                                           "' is not allowed (allowed: 0.." +
                                           std::to_string(kMaxDomainId) + ")");
  }
  auto st = internal::check_xml_file(options.xml_file);
  if (!st.ok()) return st.error();
  keep_freed_memory_for_reuse();
  if (!options.security_dir.empty()) {
    // Refused here, whoever creates the participant: a service that asked for security never
    // runs without it, and never with an identity that fails the start-up checks.
    auto files = security_files(options);
    if (!files.ok()) return files.error();
    std::string errors;
    for (const auto& f : check_security(options, UtcTime{std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                            std::chrono::system_clock::now().time_since_epoch())
                                                            .count()})) {
      if (f.level == security::Level::kError) errors += (errors.empty() ? "" : "; ") + f.message;
    }
    if (!errors.empty()) {
      return make_error("dds_security_refused",
                        "DDS Security identity '" + files->identity + "' in " + options.security_dir +
                            " refused: " + errors,
                        options.security_dir);
    }
  }
  if (auto s = validate_machine(options.machine); !s.ok()) {
    return make_error("bad_machine", s.error().message, "ParticipantOptions::machine");
  }
  Result<std::shared_ptr<Participant>> p =
      make_error("bad_dds_vendor", "unknown DDS vendor (allowed: cyclone, fastdds)");
  switch (options.vendor) {
    case Vendor::kCyclone: p = internal::create_cyclone(options); break;
    case Vendor::kFastDds: p = internal::create_fastdds(options); break;
  }
  if (p.ok()) p.value()->machine_ = options.machine;
  return p;
}

template <class T>
Result<std::unique_ptr<Publisher<T>>> Participant::advertise(const std::string& ros_topic,
                                                             const Qos& q) {
  auto w = create_writer(internal::type_id_of<T>(), dds_topic_name(ros_topic), q);
  if (!w.ok()) return w.error();
  return std::make_unique<Publisher<T>>(std::move(w.value()));
}

template <class T>
Result<std::unique_ptr<Subscription>> Participant::subscribe(const std::string& ros_topic,
                                                             const Qos& q,
                                                             std::function<void(const T&)> cb) {
  if (!cb) return make_error("bad_callback", "subscribe to '" + ros_topic + "' without a callback");
  return create_reader(internal::type_id_of<T>(), dds_topic_name(ros_topic), q,
                       [cb = std::move(cb)](const void* s) { cb(*static_cast<const T*>(s)); });
}

template <class T>
Result<std::vector<uint8_t>> serialize(Vendor vendor, const T& sample) {
  return vendor == Vendor::kCyclone ? internal::cyclone_serialize(internal::type_id_of<T>(), &sample)
                                    : internal::fastdds_serialize(internal::type_id_of<T>(), &sample);
}

template <class T>
Result<T> deserialize(Vendor vendor, std::span<const uint8_t> cdr) {
  T out{};
  auto st = vendor == Vendor::kCyclone
                ? internal::cyclone_deserialize(internal::type_id_of<T>(), cdr, &out)
                : internal::fastdds_deserialize(internal::type_id_of<T>(), cdr, &out);
  if (!st.ok()) return st.error();
  return out;
}

#define PITSENSE_BUS_INSTANTIATE(T)                                                           \
  template Result<std::unique_ptr<Publisher<msg::T>>> Participant::advertise<msg::T>(         \
      const std::string&, const Qos&);                                                        \
  template Result<std::unique_ptr<Subscription>> Participant::subscribe<msg::T>(              \
      const std::string&, const Qos&, std::function<void(const msg::T&)>);                    \
  template Result<std::vector<uint8_t>> serialize<msg::T>(Vendor, const msg::T&);             \
  template Result<msg::T> deserialize<msg::T>(Vendor, std::span<const uint8_t>);
PITSENSE_BUS_INSTANTIATE(ScanFrame)
PITSENSE_BUS_INSTANTIATE(TimeSyncStatus)
PITSENSE_BUS_INSTANTIATE(LaserScan)
PITSENSE_BUS_INSTANTIATE(PointCloud2)
PITSENSE_BUS_INSTANTIATE(NavSatFix)
PITSENSE_BUS_INSTANTIATE(Imu)
PITSENSE_BUS_INSTANTIATE(Odometry)
PITSENSE_BUS_INSTANTIATE(PoseWithCovarianceStamped)
PITSENSE_BUS_INSTANTIATE(TransformStamped)
PITSENSE_BUS_INSTANTIATE(TFMessage)
PITSENSE_BUS_INSTANTIATE(DiagnosticArray)
#undef PITSENSE_BUS_INSTANTIATE

}  // namespace pitsense::bus
