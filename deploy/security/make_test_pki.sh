#!/usr/bin/env bash
# Test PKI for DDS Security: a test identity CA and permissions CA, identity
# certificates, and the governance and permissions documents signed (S/MIME, openssl smime) by the
# permissions CA, laid out as one folder per participant for `--security DIR`
# (common/transport/security_config.h, docs/SECURITY.md).
#
#   deploy/security/make_test_pki.sh OUT [--session A] [--other-session B] [--domains MIN-MAX]
#
# Identities (one folder each under OUT):
#   server, alice, observer   may publish and subscribe the hvss topics in session A only
#   mallory                   may publish and subscribe the hvss topics in session B only: a valid
#                             member of the PKI without permission for session A
# Each folder: identity_ca.pem cert.pem key.pem permissions_ca.pem governance.p7s permissions.p7s
# The CAs' private keys stay in OUT/ca/. TEST ONLY: no passphrases, 1-year validity, keys on disk.
# For real deployments see docs/SECURITY.md.
set -euo pipefail

usage() { echo "usage: $0 OUT [--session A] [--other-session B] [--domains MIN-MAX]" >&2; exit 2; }
[ $# -ge 1 ] || usage
out=$1; shift
session=session-a other=session-b domains=0-230
while [ $# -gt 0 ]; do
  case $1 in
    --session) session=${2:?}; shift 2 ;;
    --other-session) other=${2:?}; shift 2 ;;
    --domains) domains=${2:?}; shift 2 ;;
    *) usage ;;
  esac
done
[[ $domains =~ ^([0-9]+)-([0-9]+)$ ]] || { echo "$0: --domains must be MIN-MAX" >&2; exit 2; }
dmin=${BASH_REMATCH[1]} dmax=${BASH_REMATCH[2]}
for s in "$session" "$other"; do
  # Partition names go into XML and fnmatch patterns: keep them plain.
  [[ $s =~ ^[A-Za-z0-9_.-]+$ ]] || { echo "$0: session '$s': use letters, digits, _ . -" >&2; exit 2; }
done
command -v openssl >/dev/null || { echo "$0: openssl not found (apt-get install openssl)" >&2; exit 1; }

umask 077
mkdir -p "$out/ca"
ca=$out/ca
# EC P-256 keys (Cyclone's builtin PKI-DH supports RSA-2048 and EC-prime256v1; EC is faster).
newkey() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$1" 2>/dev/null; }

newkey "$ca/identity_ca.key"
openssl req -x509 -new -key "$ca/identity_ca.key" -out "$ca/identity_ca.pem" -days 365 \
  -subj "/C=CN/O=hvss test/CN=hvss test identity CA" 2>/dev/null
newkey "$ca/permissions_ca.key"
openssl req -x509 -new -key "$ca/permissions_ca.key" -out "$ca/permissions_ca.pem" -days 365 \
  -subj "/C=CN/O=hvss test/CN=hvss test permissions CA" 2>/dev/null

sign() {  # S/MIME-sign $1 into $2 with the permissions CA (what Cyclone's access control reads)
  openssl smime -sign -in "$1" -text -out "$2" -signer "$ca/permissions_ca.pem" \
    -inkey "$ca/permissions_ca.key"
}

# Governance: every participant authenticated (no unauthenticated ones), join access control,
# discovery and liveliness encrypted, every topic with read/write access control, signed
# submessages and encrypted payloads.
cat > "$ca/governance.xml" <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign "$ca/governance.xml" "$ca/governance.p7s"

not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d '+365 days' +%Y-%m-%dT%H:%M:%S)

# identity NAME PARTITION: key, certificate signed by the identity CA, permissions for PARTITION.
identity() {
  local name=$1 partition=$2 dir=$out/$1
  mkdir -p "$dir"
  newkey "$dir/key.pem"
  openssl req -new -key "$dir/key.pem" -out "$dir/cert.csr" \
    -subj "/C=CN/O=hvss test/CN=$name" 2>/dev/null
  openssl x509 -req -in "$dir/cert.csr" -CA "$ca/identity_ca.pem" -CAkey "$ca/identity_ca.key" \
    -CAcreateserial -CAserial "$ca/identity_ca.srl" -days 365 -out "$dir/cert.pem" 2>/dev/null
  rm -f "$dir/cert.csr"
  # The grant binds to the certificate's subject exactly as openssl prints it in RFC 2253 form.
  local subject
  subject=$(openssl x509 -noout -subject -nameopt RFC2253 -in "$dir/cert.pem" | sed 's/^subject=//')
  cat > "$dir/permissions.xml" <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${name}_${partition}">
      <subject_name>$subject</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
        <publish>
          <topics><topic>hvss_*</topic></topics>
          <partitions><partition>$partition</partition></partitions>
        </publish>
        <subscribe>
          <topics><topic>hvss_*</topic></topics>
          <partitions><partition>$partition</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
  cp "$ca/identity_ca.pem" "$ca/permissions_ca.pem" "$ca/governance.p7s" "$dir/"
}

for name in server alice observer; do identity "$name" "$session"; done
identity mallory "$other"
echo "make_test_pki: $out: CAs in ca/, identities server alice observer (session '$session')," \
     "mallory (session '$other'), domains $dmin-$dmax"
