// OVERVIEW
// DDS Security files of a participant: where they are (security_files), what Cyclone DDS is
// told (cyclone_security_properties) and the start-up checks (check_security). OpenSSL reads
// the certificates and verifies the S/MIME signatures; the decisions (dates, modes, subjects)
// are the pure functions of common/security. Cyclone would refuse most of these faults too,
// but only as an unexplained failure to create the participant or, worse, a participant that
// never matches anyone; here each one is a sentence naming the file.
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <string>
#include <vector>
#include <ctime>
#include <memory>

#include "internal.hpp"

namespace pitsense::bus {

namespace {
using security::Finding;
using security::Level;

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;

Finding err(std::string code, std::string msg) { return {Level::kError, std::move(code), std::move(msg)}; }

std::string ssl_error() {
  std::string out;
  while (unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    out += (out.empty() ? "" : "; ") + std::string(buf);
  }
  return out.empty() ? "no OpenSSL detail" : out;
}

std::string absolute(const std::string& p) {
  char buf[PATH_MAX];
  if (realpath(p.c_str(), buf) != nullptr) return buf;
  if (!p.empty() && p[0] == '/') return p;
  if (getcwd(buf, sizeof buf) != nullptr) return std::string(buf) + "/" + p;
  return p;
}

X509Ptr load_cert(const std::string& path, std::vector<Finding>& out) {
  BioPtr bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) {
    out.push_back(err("missing_file", "certificate " + path + " cannot be opened"));
    return nullptr;
  }
  X509Ptr c(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!c) out.push_back(err("bad_certificate", "certificate " + path + " is not a PEM X.509 certificate: " + ssl_error()));
  return c;
}

UtcTime asn1_to_utc(const ASN1_TIME* t, bool& ok) {
  std::tm tm{};
  ok = ASN1_TIME_to_tm(t, &tm) == 1;
  return UtcTime{static_cast<int64_t>(timegm(&tm)) * 1'000'000'000LL};
}

void check_cert_dates(const std::string& what, const X509* c, UtcTime now, std::vector<Finding>& out) {
  bool ok1 = false, ok2 = false;
  const UtcTime nb = asn1_to_utc(X509_get0_notBefore(c), ok1);
  const UtcTime na = asn1_to_utc(X509_get0_notAfter(c), ok2);
  if (!ok1 || !ok2) {
    out.push_back(err("bad_certificate", what + " has unreadable validity dates"));
    return;
  }
  out.push_back(security::check_validity(what, nb, na, now));
}

std::string subject_of(const X509* c) {
  BioPtr mem(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(mem.get(), X509_get_subject_name(c), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

/// Verifies an S/MIME document signed by `ca`; returns the signed content (the XML).
bool verify_smime(const std::string& what, const std::string& path, X509* ca, std::string& content,
                  std::vector<Finding>& out) {
  BioPtr in(BIO_new_file(path.c_str(), "r"));
  if (!in) {
    out.push_back(err("missing_file", what + " " + path + " cannot be opened"));
    return false;
  }
  BIO* detached = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &detached));
  BioPtr detached_owner(detached);
  if (!p7) {
    out.push_back(err("bad_signature", what + " " + path + " is not an S/MIME signed document: " + ssl_error()));
    return false;
  }
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  BioPtr mem(BIO_new(BIO_s_mem()));
  // PKCS7_NOINTERN off: the signer certificate inside the document must chain to the CA;
  // PKCS7_TEXT strips the text/plain MIME header the signer added (openssl smime -text).
  if (PKCS7_verify(p7.get(), nullptr, store.get(), detached, mem.get(), PKCS7_TEXT) != 1) {
    out.push_back(err("bad_signature", what + " " + path +
                                           " is not signed by the permissions CA of this folder "
                                           "(tampered, or signed by another CA): " +
                                           ssl_error()));
    return false;
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  content.assign(data, static_cast<size_t>(n));
  return true;
}

bool readable_file(const std::string& path, const std::string& what, std::vector<Finding>& out) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    out.push_back(err("missing_file", what + " " + path + " does not exist or is not a file"));
    return false;
  }
  return true;
}
}  // namespace

Result<SecurityFiles> security_files(const ParticipantOptions& o) {
  if (o.security_dir.empty()) return make_error("no_dds_security", "security is off (no --dds-security DIR)");
  if (o.vendor != Vendor::kCyclone) {
    return make_error(
        "dds_security_needs_cyclone",
        "--dds-security is supported with Cyclone DDS only (allowed: --dds cyclone): a Fast DDS "
        "2.9.1 participant fails the DDS Security handshake when it initiates it with a Cyclone "
        "peer, so it would sit in the secure domain matching nobody",
        "--dds / PITSENSE_DDS");
  }
  SecurityFiles f;
  f.identity = o.identity.empty() ? security::default_identity(o.name) : o.identity;
  if (!security::valid_identity_name(f.identity)) {
    return make_error("bad_dds_identity",
                      "identity '" + f.identity + "' is not allowed (allowed: a folder name of [A-Za-z0-9_.-])",
                      "--dds-identity / PITSENSE_DDS_IDENTITY");
  }
  const std::string dir = absolute(o.security_dir);
  f.identity_ca = dir + "/identity_ca.pem";
  f.permissions_ca = dir + "/permissions_ca.pem";
  f.governance = dir + "/governance.p7s";
  f.certificate = dir + "/" + f.identity + "/cert.pem";
  f.private_key = o.private_key.empty() ? dir + "/" + f.identity + "/key.pem" : absolute(o.private_key);
  f.permissions = dir + "/" + f.identity + "/permissions.p7s";
  return f;
}

std::vector<Finding> check_security(const ParticipantOptions& o, UtcTime now) {
  std::vector<Finding> out;
  auto files = security_files(o);
  if (!files.ok()) {
    out.push_back(err(files.error().code, files.error().message));
    return out;
  }
  const SecurityFiles& f = files.value();
  struct stat dst {};
  if (stat(o.security_dir.c_str(), &dst) != 0 || !S_ISDIR(dst.st_mode)) {
    out.push_back(err("missing_file", "--dds-security " + o.security_dir + " is not a folder"));
    return out;
  }
  bool files_ok = true;
  for (auto [path, what] : {std::pair{&f.identity_ca, "identity CA"}, std::pair{&f.permissions_ca, "permissions CA"},
                            std::pair{&f.governance, "governance"}, std::pair{&f.certificate, "identity certificate"},
                            std::pair{&f.private_key, "private key"}, std::pair{&f.permissions, "permissions"}}) {
    files_ok = readable_file(*path, what, out) && files_ok;
  }
  if (!files_ok) {
    out.push_back(err("missing_file", "identity '" + f.identity + "' is incomplete in " + o.security_dir +
                                          " (make it with deploy/security/make-pki.sh)"));
    return out;
  }

  // The private key: a file of this user, owner-only, matching the certificate.
  struct stat kst {};
  lstat(f.private_key.c_str(), &kst);
  if (S_ISLNK(kst.st_mode)) stat(f.private_key.c_str(), &kst);
  if (kst.st_uid != geteuid()) {
    out.push_back(err("key_not_owned", "private key " + f.private_key + " belongs to uid " + std::to_string(kst.st_uid) +
                                           ", this service runs as uid " + std::to_string(geteuid()) +
                                           " (allowed: owned by the service user, mode 0600)"));
  }
  out.push_back(security::check_key_mode(f.private_key, kst.st_mode));

  X509Ptr id_ca = load_cert(f.identity_ca, out);
  X509Ptr perm_ca = load_cert(f.permissions_ca, out);
  X509Ptr cert = load_cert(f.certificate, out);
  if (id_ca) check_cert_dates("identity CA " + f.identity_ca, id_ca.get(), now, out);
  if (perm_ca) check_cert_dates("permissions CA " + f.permissions_ca, perm_ca.get(), now, out);
  if (cert) check_cert_dates("identity certificate " + f.certificate, cert.get(), now, out);

  if (cert && id_ca) {
    StorePtr store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), id_ca.get());
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    // Dates are judged above (with the 30-day warning), not by the chain check.
    X509_STORE_CTX_set_flags(ctx.get(), X509_V_FLAG_NO_CHECK_TIME);
    if (X509_verify_cert(ctx.get()) != 1) {
      out.push_back(err("untrusted_certificate",
                        "identity certificate " + f.certificate + " is not issued by the identity CA " + f.identity_ca +
                            ": " + X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get()))));
    }
  }
  if (cert && (kst.st_mode & 0400u) != 0) {
    BioPtr kb(BIO_new_file(f.private_key.c_str(), "r"));
    KeyPtr key(kb ? PEM_read_bio_PrivateKey(kb.get(), nullptr, nullptr, nullptr) : nullptr);
    if (!key) {
      out.push_back(err("bad_key", "private key " + f.private_key + " is not a PEM private key (an encrypted key needs no password here): " + ssl_error()));
    } else if (X509_check_private_key(cert.get(), key.get()) != 1) {
      out.push_back(err("key_mismatch", "private key " + f.private_key + " does not belong to certificate " + f.certificate));
    }
  }

  if (perm_ca) {
    std::string gov;
    verify_smime("governance", f.governance, perm_ca.get(), gov, out);
    std::string perms;
    if (verify_smime("permissions", f.permissions, perm_ca.get(), perms, out)) {
      auto grants = security::permissions_grants(perms);
      if (!grants.ok()) {
        out.push_back(err("bad_permissions", "permissions " + f.permissions + ": " + grants.error().message));
      } else if (cert) {
        const std::string subject = subject_of(cert.get());
        bool found = false;
        for (const auto& g : grants.value()) {
          if (!security::same_subject(g.subject, subject)) continue;
          found = true;
          out.push_back(security::check_validity("permissions grant for '" + subject + "' in " + f.permissions,
                                                 g.not_before, g.not_after, now));
        }
        if (!found) {
          out.push_back(err("no_grant", "permissions " + f.permissions + " hold no grant for the certificate's subject '" +
                                            subject + "'"));
        }
      }
    }
  }
  return out;
}

namespace internal {
std::vector<std::pair<std::string, std::string>> cyclone_security_properties(const SecurityFiles& f) {
  // The Debian package keeps the plugins in libddsc's private folder, which its loader
  // searches: plain library names, no path.
  return {{"dds.sec.auth.library.path", "dds_security_auth"},
          {"dds.sec.auth.library.init", "init_authentication"},
          {"dds.sec.auth.library.finalize", "finalize_authentication"},
          {"dds.sec.crypto.library.path", "dds_security_crypto"},
          {"dds.sec.crypto.library.init", "init_crypto"},
          {"dds.sec.crypto.library.finalize", "finalize_crypto"},
          {"dds.sec.access.library.path", "dds_security_ac"},
          {"dds.sec.access.library.init", "init_access_control"},
          {"dds.sec.access.library.finalize", "finalize_access_control"},
          {"dds.sec.auth.identity_ca", "file:" + f.identity_ca},
          {"dds.sec.auth.identity_certificate", "file:" + f.certificate},
          {"dds.sec.auth.private_key", "file:" + f.private_key},
          {"dds.sec.access.permissions_ca", "file:" + f.permissions_ca},
          {"dds.sec.access.governance", "file:" + f.governance},
          {"dds.sec.access.permissions", "file:" + f.permissions}};
}
}  // namespace internal

}  // namespace pitsense::bus
