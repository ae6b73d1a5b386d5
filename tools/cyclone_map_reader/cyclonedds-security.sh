#!/usr/bin/env bash
# Writes the Cyclone DDS configuration that gives a Cyclone tool (flockmap-cyclone-map-reader,
# or any other) the identity NAME of a certificate set made by scripts/make-certs.sh, for a
# swarm run with --secure (docs/SECURITY.md): DDS Security's builtin plugins (PKI-DH,
# Access-Permissions, AES-GCM-GMAC) with DIR's identity CA, NAME's certificate and key,
# the permissions CA, the signed governance and NAME's signed permissions (and DIR's CRL, if
# there is one), as a <Domain Id="any"><Security> section. List it in CYCLONEDDS_URI after the
# network configuration (README, "Reading the map with Cyclone DDS"):
#
#   tools/cyclone_map_reader/cyclonedds-security.sh certs >certs/flockmap-tool.cyclonedds.xml
#   export CYCLONEDDS_URI=file://$PWD/tools/cyclone_map_reader/cyclonedds-loopback.xml,file://$PWD/certs/flockmap-tool.cyclonedds.xml
#
# usage: cyclonedds-security.sh DIR [NAME]   NAME: default flockmap-tool
# Environment: FLOCKMAP_CYCLONE_PLUGINS=DIR, the folder of libdds_security_auth.so,
# libdds_security_ac.so and libdds_security_crypto.so (default: found beside libddsc;
# Debian's libddsc0debian keeps them in /usr/lib/<triplet>/libddsc0debian/, where Cyclone
# does not look by itself).
set -euo pipefail
me=$(basename "$0")
[[ $# -eq 1 || $# -eq 2 ]] || { echo "usage: $me DIR [NAME]" >&2; exit 2; }
[[ -d $1 ]] || { echo "$me: $1: no such folder (make one with scripts/make-certs.sh)" >&2; exit 1; }
dir=$(cd "$1" && pwd)
name=${2:-flockmap-tool}

# The files of the set, each checked before Cyclone is told of it (Cyclone would only say
# that the participant could not be created).
for f in identity_ca.pem permissions_ca.pem governance.p7s "$name.cert.pem" "$name.key.pem" \
         "$name.permissions.p7s"; do
  [[ -r $dir/$f ]] || {
    echo "$me: $dir/$f: no such file or not readable (scripts/make-certs.sh makes it; another" \
         "name: scripts/make-certs.sh --add $dir $name)" >&2
    exit 1
  }
done
[[ $(openssl x509 -noout -subject -nameopt RFC2253 -in "$dir/$name.cert.pem" 2>/dev/null) == "subject=CN=$name" ]] || {
  echo "$me: $dir/$name.cert.pem is not a certificate of CN=$name" >&2
  exit 1
}

# Who begins the handshake with the monitor. DDS Security derives a participant's GUID prefix
# from the SHA-256 of its certificate's subject (DER), and the participant whose GUID sorts
# lower begins the handshake, choosing the key agreement. Fast DDS 2.9 always begins with DH
# (DH+MODP-2048-256), and Cyclone DDS 0.10 cannot read its DH public key ("Begin handshake
# reply failed: Failed to convert octet sequence to ASN1 integer"); Cyclone begins with ECDH,
# which Fast DDS follows. So a Cyclone tool authenticates only with the participants whose
# subjects hash above its own, and it must with the monitor, the one writer of the map.
subject_hash() {  # subject_hash CERT: the first 12 hex digits of SHA-256(DER of its subject)
  local off hl len
  # The subject is the element of the TBSCertificate (depth 2) just after the validity (the
  # one whose children are times).
  read -r off hl len < <(openssl asn1parse -in "$1" 2>/dev/null | sed 's/l= */l=/g' | awk '
    /:d=2 / { if (subject) { split($1, o, ":"); sub("hl=", "", $2); sub("l=", "", $3); print o[1], $2, $3; exit }
              next }
    /:d=3 / && /(UTC|GENERALIZED)TIME/ { subject = 1 }')
  [[ -n $len ]] || return 1
  openssl x509 -in "$1" -outform DER | tail -c +$((off + 1)) | head -c $((hl + len)) |
    openssl dgst -sha256 -r | cut -c1-12
}
monitor_hash() {  # that of the monitor's certificate, or of the subject make-certs.sh gives it
  if [[ -r $dir/flockmap-monitor.cert.pem ]]; then
    subject_hash "$dir/flockmap-monitor.cert.pem"
  else  # SEQUENCE { SET { SEQUENCE { OID 2.5.4.3 (CN), UTF8String "flockmap-monitor" } } }
    printf '\x30\x1b\x31\x19\x30\x17\x06\x03\x55\x04\x03\x0c\x10%s' flockmap-monitor |
      openssl dgst -sha256 -r | cut -c1-12
  fi
}
tool_hash=$(subject_hash "$dir/$name.cert.pem") || { echo "$me: $dir/$name.cert.pem: cannot read its subject" >&2; exit 1; }
mon_hash=$(monitor_hash)
# The GUID prefix holds the first 47 bits of the hash.
if (((16#$tool_hash >> 1) >= (16#$mon_hash >> 1))); then
  echo "$me: a Cyclone DDS tool cannot read the map with the certificate of $name: its GUID" \
       "(from the hash of its subject, $tool_hash...) sorts above flockmap-monitor's" \
       "($mon_hash...), so the monitor (Fast DDS 2.9) would begin the handshake, with DH key" \
       "agreement, whose public key Cyclone DDS 0.10 cannot read. Use a tool certificate of" \
       "another name (flockmap-tool works; scripts/make-certs.sh --add $1 NAME)" >&2
  exit 1
fi

plugins=${FLOCKMAP_CYCLONE_PLUGINS:-}
if [[ -z $plugins ]]; then
  # The folders of the libddsc the dynamic linker knows, and their libddsc0debian/.
  for lib in $( (/sbin/ldconfig -p 2>/dev/null || ldconfig -p 2>/dev/null || true) |
                sed -n 's/.*libddsc\.so[^ ]* .*=> //p'); do
    for d in "$(dirname "$lib")/libddsc0debian" "$(dirname "$lib")"; do
      if [[ -f $d/libdds_security_auth.so ]]; then plugins=$d; break 2; fi
    done
  done
fi
for p in auth ac crypto; do
  [[ -n $plugins && -f $plugins/libdds_security_$p.so ]] || {
    echo "$me: Cyclone DDS's security plugin libdds_security_$p.so not found${plugins:+ in $plugins}" \
         "(Debian: libddsc0debian, installed with cyclonedds-dev; elsewhere set" \
         "FLOCKMAP_CYCLONE_PLUGINS to its folder)" >&2
    exit 1
  }
done

xml() {  # the text of $1 for an XML element
  local s=$1
  s=${s//&/&amp;}
  s=${s//</&lt;}
  s=${s//>/&gt;}
  printf '%s' "$s"
}
uri() { printf 'file:%s' "$(xml "$dir/$1")"; }
library() {  # library KIND: the <Library> element of plugin KIND
  printf '<Library path="%s" initFunction="%s" finalizeFunction="%s"/>' \
    "$(xml "$plugins/libdds_security_$1.so")" "$2" "$3"
}
crl=
[[ -f $dir/identity_crl.pem ]] && crl="
        <CRL>$(uri identity_crl.pem)</CRL>"

cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- DDS Security for Cyclone DDS as $name of the flockmap swarm whose certificates are in
     $(xml "$dir") (written by tools/cyclone_map_reader/cyclonedds-security.sh). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Security>
      <Authentication>
        $(library auth init_authentication finalize_authentication)
        <IdentityCA>$(uri identity_ca.pem)</IdentityCA>
        <IdentityCertificate>$(uri "$name.cert.pem")</IdentityCertificate>
        <PrivateKey>$(uri "$name.key.pem")</PrivateKey>$crl
      </Authentication>
      <AccessControl>
        $(library ac init_access_control finalize_access_control)
        <PermissionsCA>$(uri permissions_ca.pem)</PermissionsCA>
        <Governance>$(uri governance.p7s)</Governance>
        <Permissions>$(uri "$name.permissions.p7s")</Permissions>
      </AccessControl>
      <Cryptographic>
        $(library crypto init_crypto finalize_crypto)
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
EOF
