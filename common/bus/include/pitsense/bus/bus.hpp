// OVERVIEW
// pitsense::bus — the only library that knows DDS (DESIGN §2). Services publish and subscribe
// *domain* types (pitsense::msg::*, plain structs); the bus converts them to the types
// generated from idl/ for the selected vendor (Cyclone DDS C API or Fast DDS), field for field.
// Both backends put the same bytes on the wire (XCDR1, @final types, ROS 2 names), so a
// Cyclone service and a Fast DDS service interoperate.
//
// Threading: callbacks run on a bus-owned thread (one per subscription or per participant,
// backend-specific); a callback must not block for long. Publishers are thread-safe.
// Ownership: Publisher/Subscription keep their Participant alive (shared_ptr).
//
//   auto opts = pitsense::bus::parse_options(argc, argv);   // --dds, --domain, --dds-xml, env
//   auto p = pitsense::bus::Participant::create(opts.value());
//   auto pub = p.value()->advertise<msg::Odometry>("/pitsense/pose", qos::stream(200));
//   auto sub = p.value()->subscribe<msg::Odometry>("/pitsense/pose", qos::stream(200),
//                                                  [](const msg::Odometry& o) { ... });
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"
#include "pitsense/msgs/msgs.hpp"
#include "pitsense/security/checks.hpp"

namespace pitsense::bus {

enum class Vendor { kCyclone, kFastDds };

/// "cyclone" | "fastdds" -> Vendor; anything else is an error naming the value and the choices.
Result<Vendor> parse_vendor(const std::string& name);
std::string to_string(Vendor v);

struct Qos {
  enum class Reliability { kReliable, kBestEffort };
  enum class Durability { kVolatile, kTransientLocal };
  enum class History { kKeepLast, kKeepAll };
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  int32_t depth = 10;  // keep-last history depth (ignored for keep-all)
  History history = History::kKeepLast;
};

namespace qos {
/// reliable, transient-local, keep-last 1: latched state (/pitsense/time/status).
Qos state();
/// reliable, volatile, keep-last `depth`: streams (frames, pose, diagnostics).
Qos stream(int32_t depth);
/// best-effort, volatile, keep-last 10: viewer data (LaserScan).
Qos sensor();
/// reliable, transient-local, keep-last `depth`: clouds (a late joiner gets the last sweep).
Qos cloud(int32_t depth = 1);
/// reliable, volatile, keep-all: nothing is overwritten; a writer whose readers fall behind
/// blocks (flow control, up to 10 s) instead of dropping. For back-to-back bulk transfer (bench).
Qos lossless();
}  // namespace qos

struct ParticipantOptions {
  Vendor vendor = Vendor::kCyclone;
  int32_t domain_id = 0;   // 0..232 (RTPS port mapping limit)
  std::string xml_file;    // optional vendor XML (Cyclone config / Fast DDS profiles)
  std::string name = "pitsense";  // participant name, shown in discovery
  // DDS Security (Cyclone only): a folder made by deploy/security/make-pki.sh for this host
  // (identity_ca.pem, permissions_ca.pem, governance.p7s, <identity>/{cert,key}.pem and
  // <identity>/permissions.p7s). Empty = plain (unauthenticated, unencrypted) DDS.
  std::string security_dir;
  std::string identity;  // the <identity> folder; empty = security::default_identity(name)
  // Optional: the identity's private key from this file instead of <identity>/key.pem. For
  // keys handed over by the service manager: systemd's LoadCredential= gives a DynamicUser=
  // service its key as $CREDENTIALS_DIRECTORY/<name>, owned by that user, mode 0400.
  std::string private_key;
  // Machine namespace of this host (bus/topics.hpp): "" = today's names, "shovel_07" =
  // /shovel_07/pitsense/... and frames shovel_07/base_link. Refused unless a valid ROS 2 name.
  std::string machine;
};

/// Reads --dds cyclone|fastdds, --domain N, --dds-xml FILE, --dds-security DIR,
/// --dds-identity NAME, --dds-security-key FILE, --machine NAME from argv (removing them) with
/// the environment as fallback: PITSENSE_DDS, PITSENSE_DOMAIN (else ROS_DOMAIN_ID),
/// PITSENSE_DDS_SECURITY, PITSENSE_DDS_IDENTITY, PITSENSE_DDS_SECURITY_KEY, PITSENSE_MACHINE, and the vendors' usual variables CYCLONEDDS_URI /
/// FASTRTPS_DEFAULT_PROFILES_FILE for the XML. Bad values are errors naming the value and what
/// is allowed.
Result<ParticipantOptions> parse_options(int& argc, char** argv);

/// The files of a secure participant, absolute paths (from security_dir and the identity).
struct SecurityFiles {
  std::string identity, identity_ca, certificate, private_key, permissions_ca, governance,
      permissions;
};
/// Where the files of `o` are; an error when security is off, the identity name is not a
/// folder name, or the vendor is not Cyclone DDS (the secure backend).
Result<SecurityFiles> security_files(const ParticipantOptions& o);

/// Start-up checks of a secure participant (OpenSSL): every file present; the private key a
/// regular file owned by this user with no group/other permission and matching the
/// certificate; the certificate issued by the identity CA; the governance and permissions
/// documents S/MIME-signed by the permissions CA; the permissions grant naming the
/// certificate's subject; every certificate and the grant valid at `now` (WARN 30 days before
/// expiry). Returns every finding; Participant::create refuses a participant with an error.
std::vector<security::Finding> check_security(const ParticipantOptions& o, UtcTime now);

/// "/pitsense/pose" -> "rt/pitsense/pose" (ROS 2 topic mangling).
std::string dds_topic_name(const std::string& ros_topic);

template <class T>
class Publisher;
class Subscription;
class Names;
class WriterImpl;

namespace detail {
/// The topic types the bus can carry; one entry per explicit instantiation in bus.cpp.
enum class TypeId {
  kScanFrame,
  kTimeSyncStatus,
  kLaserScan,
  kPointCloud2,
  kNavSatFix,
  kImu,
  kOdometry,
  kPoseWithCovarianceStamped,
  kTransformStamped,
  kTFMessage,
  kDiagnosticArray,
};
/// Callback on a type-erased domain sample (points to the domain type of the TypeId).
using SampleCallback = std::function<void(const void*)>;
}  // namespace detail

class Participant : public std::enable_shared_from_this<Participant> {
 public:
  static Result<std::shared_ptr<Participant>> create(const ParticipantOptions& options);
  virtual ~Participant() = default;

  /// T is one of the supported domain types (see kSupportedTypes in the implementation):
  /// msg::ScanFrame, TimeSyncStatus, LaserScan, PointCloud2, NavSatFix, Imu, Odometry,
  /// PoseWithCovarianceStamped, TransformStamped, TFMessage, DiagnosticArray.
  template <class T>
  Result<std::unique_ptr<Publisher<T>>> advertise(const std::string& ros_topic, const Qos& qos);

  template <class T>
  Result<std::unique_ptr<Subscription>> subscribe(const std::string& ros_topic, const Qos& qos,
                                                  std::function<void(const T&)> callback);

  virtual Vendor vendor() const = 0;
  virtual int32_t domain_id() const = 0;
  /// The names of this host's machine (ParticipantOptions::machine), from the topic table.
  Names names() const;
  const std::string& machine() const { return machine_; }
  /// Stops callbacks and deletes all entities; idempotent. Also done by the destructor.
  virtual void shutdown() = 0;

 protected:
  Participant() = default;
  // Backend seam (implemented per vendor in common/bus/src).
  virtual Result<std::unique_ptr<WriterImpl>> create_writer(detail::TypeId type,
                                                            const std::string& dds_topic,
                                                            const Qos& qos) = 0;
  virtual Result<std::unique_ptr<Subscription>> create_reader(
      detail::TypeId type, const std::string& dds_topic, const Qos& qos,
      detail::SampleCallback callback) = 0;

 private:
  std::string machine_;
};

/// Type-erased writer handle; the vendor backend implements it.
class WriterImpl {
 public:
  virtual ~WriterImpl() = default;
  virtual Status write(const void* domain_sample) = 0;
  virtual int matched_readers() const = 0;
};

template <class T>
class Publisher {
 public:
  explicit Publisher(std::unique_ptr<WriterImpl> impl) : impl_(std::move(impl)) {}
  Status publish(const T& sample) { return impl_->write(&sample); }
  /// Readers currently matched (discovery), for start-up waits in tests and tools.
  int matched_readers() const { return impl_->matched_readers(); }

 private:
  std::unique_ptr<WriterImpl> impl_;
};

class Subscription {
 public:
  virtual ~Subscription() = default;
  virtual int matched_writers() const = 0;
  /// Samples delivered to the callback so far.
  virtual uint64_t received() const = 0;
};

/// CDR (XCDR1, little-endian, with the 4-byte encapsulation header) of a domain sample as the
/// given vendor's generated type serializes it. For tests, conformance and tools.
template <class T>
Result<std::vector<uint8_t>> serialize(Vendor vendor, const T& sample);
template <class T>
Result<T> deserialize(Vendor vendor, std::span<const uint8_t> cdr);

}  // namespace pitsense::bus
