#!/usr/bin/env bash
# Makes the PKI and the signed access-control documents of a pitsense secure domain from one
# policy file (deploy/security/policy.yaml): an identity CA and a permissions CA, one identity
# (EC P-256 key + certificate) per service and host, the governance document and one
# permissions document per identity, both S/MIME-signed by the permissions CA. openssl does all
# the cryptography; python3 (PyYAML) only writes the XML from the policy.
#
#   make-pki.sh [--policy FILE] [--days N] [--hosts "h1 h2"] [--ca DIR] OUT
#
# OUT/ca/            the two CAs' keys and certificates: keep offline, never deploy
# OUT/<host>/        what one host gets (its --dds-security DIR):
#   identity_ca.pem permissions_ca.pem governance.xml governance.p7s
#   <service>/cert.pem key.pem (0600) permissions.xml permissions.p7s
# --ca DIR reuses existing CAs (rotation of identities and permissions without re-trusting);
# without it new CAs are made in OUT/ca unless OUT/ca already holds them.
# --days overrides the policy's validity_days (tests make short-lived identities with it).
# Nothing here is ever committed: OUT is generated at build, deploy or test time.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
policy="$here/policy.yaml"
days=""
hosts=""
ca_dir=""
while [[ $# -gt 1 ]]; do
  case "$1" in
    --policy) policy="$2"; shift 2 ;;
    --days) days="$2"; shift 2 ;;
    --hosts) hosts="$2"; shift 2 ;;
    --ca) ca_dir="$2"; shift 2 ;;
    *) echo "make-pki.sh: unknown argument '$1' (allowed: --policy FILE, --days N, --hosts LIST, --ca DIR, OUT)" >&2; exit 2 ;;
  esac
done
[[ $# -eq 1 ]] || { echo "usage: make-pki.sh [--policy FILE] [--days N] [--hosts LIST] [--ca DIR] OUT" >&2; exit 2; }
out="$1"
[[ -r "$policy" ]] || { echo "make-pki.sh: policy '$policy' is not readable" >&2; exit 2; }
command -v openssl >/dev/null || { echo "make-pki.sh: openssl not found" >&2; exit 2; }
umask 077
mkdir -p "$out"
out="$(cd "$out" && pwd)"
ca_dir="${ca_dir:-$out/ca}"
mkdir -p "$ca_dir"

# ---- the policy, checked and flattened by python3 ------------------------------------------
# Prints: "meta ORG COUNTRY DMIN DMAX DAYS" then "identity HOST SERVICE" lines; writes the
# governance XML and one permissions XML per identity (subject and validity filled in below).
gen="$out/.gen"
rm -rf "$gen"; mkdir -p "$gen"
python3 - "$policy" "$gen" "$days" "$hosts" > "$gen/plan" <<'PY'
import sys, yaml, datetime, os
policy_file, gen, days_arg, hosts_arg = sys.argv[1:5]
def fail(key, why):
    sys.exit(f"{policy_file}:{key}: {why}")
try:
    p = yaml.safe_load(open(policy_file))
except yaml.YAMLError as e:
    sys.exit(f"{policy_file}: not YAML: {e}")
if not isinstance(p, dict): fail("", "expected a mapping")
for k in p:
    if k not in ("organization", "country", "domains", "validity_days", "hosts", "all", "services", "data_encrypt"):
        fail(k, "unknown key (allowed: organization, country, domains, validity_days, hosts, all, services, data_encrypt)")
org = str(p.get("organization", "pitsense")); country = str(p.get("country", "AU"))
dom = p.get("domains", {"min": 0, "max": 230})
dmin, dmax = int(dom.get("min", 0)), int(dom.get("max", 230))
# Cyclone's access control refuses domain ids above 230 in governance and permissions
if not (0 <= dmin <= dmax <= 230): fail("domains", f"{dmin}..{dmax} is not within 0..230")
days = int(days_arg) if days_arg else int(p.get("validity_days", 365))
if days < 1: fail("validity_days", f"{days} is not at least 1")
services = p.get("services") or {}
if not isinstance(services, dict) or not services: fail("services", "expected a mapping of service -> publish/subscribe lists")
hosts = p.get("hosts") or {}
if not isinstance(hosts, dict) or not hosts: fail("hosts", "expected a mapping of host -> list of services")
common = p.get("all") or {}
def topics(node, key, where):
    v = (node or {}).get(key, []) or []
    if not isinstance(v, list): fail(where + "." + key, "expected a list of topics")
    for t in v:
        if not isinstance(t, str) or not t.startswith("/"): fail(where + "." + key, f"'{t}' is not a ROS topic name (/...)")
    return ["rt" + t for t in v]
for name, node in services.items():
    for k in (node or {}):
        if k not in ("publish", "subscribe"): fail(f"services.{name}.{k}", "unknown key (allowed: publish, subscribe)")
wanted = hosts_arg.split() if hosts_arg else list(hosts)
for h in wanted:
    if h not in hosts: fail("hosts", f"host '{h}' is not in the policy (policy hosts: {', '.join(hosts)})")
    for s in hosts[h]:
        if s not in services: fail(f"hosts.{h}", f"service '{s}' has no entry under services")

def rng():
    return f"<domains><id_range><min>{dmin}</min><max>{dmax}</max></id_range></domains>"
rule = lambda expr, data: f"""        <topic_rule>
          <topic_expression>{expr}</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>{'ENCRYPT' if data else 'NONE'}</metadata_protection_kind>
          <data_protection_kind>{'ENCRYPT' if data else 'NONE'}</data_protection_kind>
        </topic_rule>
"""
rules = "".join(rule(t, True) for t in topics(p, "data_encrypt", "")) + rule("*", False)
open(os.path.join(gen, "governance.xml"), "w").write(f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- generated by deploy/security/make-pki.sh from {os.path.basename(policy_file)}: do not edit -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      {rng()}
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
{rules}      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
""")
now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0, tzinfo=None)
nb = (now - datetime.timedelta(hours=1)).isoformat()
na = (now + datetime.timedelta(days=days)).isoformat()
print(f"meta {org} {country} {dmin} {dmax} {days}")
def tlist(ts):
    return "".join(f"<topic>{t}</topic>" for t in ts)
for h in wanted:
    for s in hosts[h]:
        pub = topics(common, "publish", "all") + topics(services[s], "publish", f"services.{s}")
        sub = topics(common, "subscribe", "all") + topics(services[s], "subscribe", f"services.{s}")
        cn = f"{s}.{h}"
        subject = f"C={country},O={org},CN={cn}"
        body = ""
        if pub: body += f"\n        <publish><topics>{tlist(pub)}</topics></publish>"
        if sub: body += f"\n        <subscribe><topics>{tlist(sub)}</topics></subscribe>"
        open(os.path.join(gen, f"{h}.{s}.permissions.xml"), "w").write(f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- generated by deploy/security/make-pki.sh from {os.path.basename(policy_file)}: do not edit -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{cn}">
      <subject_name>{subject}</subject_name>
      <validity><not_before>{nb}</not_before><not_after>{na}</not_after></validity>
      <allow_rule>
        {rng()}{body}
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
""")
        print(f"identity {h} {s}")
PY
read -r _ org country _ _ vdays < <(head -1 "$gen/plan")

# ---- the two CAs ---------------------------------------------------------------------------
make_ca() {   # NAME CN KEYUSAGE
  local key="$ca_dir/$1.key.pem" crt="$ca_dir/$1.pem"
  [[ -s "$key" && -s "$crt" ]] && return 0
  openssl ecparam -name prime256v1 -genkey -noout -out "$key"
  openssl req -new -x509 -sha256 -key "$key" -out "$crt" -days $(( vdays + 365 )) \
    -subj "/C=$country/O=$org/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,$3" 2>/dev/null
}
make_ca identity_ca "$org identity CA" "keyCertSign,cRLSign"
# the permissions CA signs documents itself (S/MIME): digitalSignature, so that the signature
# verifies with the default S/MIME purpose check, not only with "any purpose"
make_ca permissions_ca "$org permissions CA" "keyCertSign,cRLSign,digitalSignature"

sign() {   # IN OUT: S/MIME (clear-signed, text) by the permissions CA, as DDS Security reads it
  openssl smime -sign -text -in "$1" -out "$2" -signer "$ca_dir/permissions_ca.pem" \
    -inkey "$ca_dir/permissions_ca.key.pem"
}

# ---- per host: trust anchors, governance, one identity per service -------------------------
sign "$gen/governance.xml" "$gen/governance.p7s"
serial=$(date +%s)
while read -r kind host svc; do
  [[ "$kind" == identity ]] || continue
  hd="$out/$host"; sd="$hd/$svc"
  mkdir -p "$sd"
  chmod 0755 "$hd" "$sd"   # readable trust anchors; only the key is private
  install -m 0644 "$ca_dir/identity_ca.pem" "$hd/identity_ca.pem"
  install -m 0644 "$ca_dir/permissions_ca.pem" "$hd/permissions_ca.pem"
  install -m 0644 "$gen/governance.xml" "$hd/governance.xml"
  install -m 0644 "$gen/governance.p7s" "$hd/governance.p7s"
  rm -f "$sd/key.pem"
  openssl ecparam -name prime256v1 -genkey -noout -out "$sd/key.pem"
  chmod 0600 "$sd/key.pem"
  openssl req -new -sha256 -key "$sd/key.pem" -subj "/C=$country/O=$org/CN=$svc.$host" -out "$gen/$host.$svc.csr"
  serial=$((serial + 1))
  openssl x509 -req -sha256 -in "$gen/$host.$svc.csr" -CA "$ca_dir/identity_ca.pem" \
    -CAkey "$ca_dir/identity_ca.key.pem" -set_serial "$serial" -days "$vdays" -out "$sd/cert.pem" 2>/dev/null
  install -m 0644 "$gen/$host.$svc.permissions.xml" "$sd/permissions.xml"
  sign "$sd/permissions.xml" "$sd/permissions.p7s"
  chmod 0644 "$sd/cert.pem" "$sd/permissions.p7s"
done < "$gen/plan"
rm -rf "$gen"
echo "make-pki.sh: $(ls -d "$out"/*/*/key.pem 2>/dev/null | wc -l) identities in $out (CAs in $ca_dir, validity $vdays days)"
