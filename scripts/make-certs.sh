#!/usr/bin/env bash
# Makes a DDS Security certificate set for a flockmap swarm (docs/SECURITY.md) with openssl:
#   identity_ca.pem, permissions_ca.pem       the two CAs (their keys: ca/, keep them offline)
#   governance.xml, governance.p7s            the domain's rules, signed by the permissions CA
#   NAME.cert.pem, NAME.key.pem               one identity per participant, issued by the identity CA
#   NAME.permissions.xml, NAME.permissions.p7s  what NAME may publish and read, signed
# for NAME = flockmap-agent-0 .. flockmap-agent-(N-1), flockmap-leader, flockmap-monitor and
# flockmap-tool (reads the map, nothing else).
#
# usage: scripts/make-certs.sh DIR AGENTS [DAYS]
#        scripts/make-certs.sh --add DIR NAME...   more participants, from DIR's CAs
#        scripts/make-certs.sh --permissions DIR NAME...   re-sign the permissions of NAME
#        scripts/make-certs.sh --revoke DIR NAME...   retire NAME: revoke its certificate and
#                                                     write DIR/identity_crl.pem
# DIR is created mode 0700 (keys 0600). DAYS: validity of every certificate (default 365).
# Environment: FLOCKMAP_CERT_DAYS_BEFORE=D issues certificates that start D days before now
# (a test makes an expired one with DAYS < D).
set -euo pipefail

usage() {
  echo "usage: $0 DIR AGENTS [DAYS] | --add DIR NAME... | --permissions DIR NAME..." >&2
  exit 2
}
command -v openssl >/dev/null || { echo "$0: openssl is not installed (scripts/deps.sh)" >&2; exit 1; }

mode=new
case ${1:-} in
  --add) mode=add; shift ;;
  --permissions) mode=permissions; shift ;;
  --revoke) mode=revoke; shift ;;
esac
[[ $# -ge 2 ]] || usage
dir=$1
shift
days=${FLOCKMAP_CERT_DAYS:-365}
before=${FLOCKMAP_CERT_DAYS_BEFORE:-0}

topic() { echo "<topic>flockmap/$1</topic>"; }
# rule KIND "PARTITION..." TOPIC...: a <publish> or <subscribe> rule (every partition of a
# writer or reader must be among the rule's)
rule() {
  local kind=$1 p parts
  read -ra parts <<<"$2"  # no glob expansion of tile/*
  shift 2
  echo "      <$kind><topics>"
  for t in "$@"; do echo "        $(topic "$t")"; done
  echo -n "      </topics><partitions>"
  for p in "${parts[@]}"; do echo -n "<partition>$p</partition>"; done
  echo "</partitions></$kind>"
}

# Domains 0-230, in the grants and the governance: Cyclone DDS 0.10's access control refuses
# to parse a document that names a domain above 230 ("Can not parse governance file"), its
# own limit, and it parses the permissions of every Fast DDS participant it meets (a Cyclone
# tool with a certificate, README). Fast DDS would take 0-232.
domains="<domains><id_range><min>0</min><max>230</max></id_range></domains>"

allow() {  # the start of an allow_rule
  echo "      <allow_rule>"
  echo "        $domains"
}

# The grant of NAME: each role writes only in the partition of its own name (an agent's poses
# also in tile and beacon partitions, beside it), and reads all.
grant() {
  local name=$1 from=$2 to=$3
  cat <<EOF
    <grant name="$name">
      <subject_name>CN=$name</subject_name>
      <validity><not_before>$from</not_before><not_after>$to</not_after></validity>
EOF
  allow
  case $name in
    flockmap-agent-*)
      # Poses and iterates also in the tiles, poses in the beacons (neighbour-only delivery,
      # docs/LOCALITY.md): the sender's id is still the one partition of its own name that
      # its writer is in. A rule of their own: Fast DDS 2.9 checks each partition of a writer
      # against every publish rule of an allow_rule, whatever its topics (measured when only
      # poses went into the tiles: in one allow_rule, agent 2 could create a consensus writer
      # in partitions flockmap-agent-2 and tile/0/0).
      rule publish "$name tile/* beacon" pose consensus
      echo "      </allow_rule>"
      allow
      rule publish "$name" track role measurement estimate config
      rule subscribe "*" pose consensus role leader config map ;;  # map: keep_for_monitor
    flockmap-leader)
      rule publish "$name" leader leader_state config
      rule subscribe "*" track map config ;;
    flockmap-monitor)
      rule publish "$name" map config
      rule subscribe "*" track leader_state measurement estimate config ;;
    *)  # a tool: the map, nothing else
      rule subscribe "*" map ;;
  esac
  cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
EOF
}

sign() {  # sign XML P7S: S/MIME-signed by the permissions CA
  openssl smime -sign -in "$1" -text -out "$2" -signer "$dir/permissions_ca.pem" \
    -inkey "$dir/ca/permissions_ca.key.pem" 2>/dev/null
}

stamp() {  # stamp DAYS_FROM_NOW: an openssl -not_before/-not_after time (UTC)
  date -u -d "$1 days" +%Y%m%d%H%M%SZ
}
xml_time() { date -u -d "$1 days" +%Y-%m-%dT%H:%M:%S; }

permissions() {  # permissions NAME: NAME's permissions, valid as long as its certificate
  local name=$1
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
    echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    grant "$name" "$(xml_time "-$before")" "$(xml_time "$((days - before))")"
    echo '  </permissions>'
    echo '</dds>'
  } >"$dir/$name.permissions.xml"
  sign "$dir/$name.permissions.xml" "$dir/$name.permissions.p7s"
}

cnf() {  # the openssl ca configuration of DIR's identity CA (a database: revocation, CRLs)
  mkdir -p "$dir/ca/issued"
  [[ -f $dir/ca/index.txt ]] || : >"$dir/ca/index.txt"
  [[ -f $dir/ca/serial ]] || echo 1000 >"$dir/ca/serial"
  [[ -f $dir/ca/crlnumber ]] || echo 1000 >"$dir/ca/crlnumber"
  cat >"$dir/ca/openssl.cnf" <<EOF
[ ca ]
default_ca = flockmap
[ flockmap ]
database = $dir/ca/index.txt
new_certs_dir = $dir/ca/issued
serial = $dir/ca/serial
crlnumber = $dir/ca/crlnumber
certificate = $dir/identity_ca.pem
private_key = $dir/ca/identity_ca.key.pem
default_md = sha256
default_crl_days = 365
policy = any
unique_subject = no
[ any ]
commonName = supplied
EOF
}

identity() {  # identity NAME...: a key and a certificate CN=NAME issued by the identity CA
  cnf
  local name
  # Keys and requests in parallel, the CA's signatures one at a time (its database), the
  # permissions in parallel again: a set for 50 agents takes seconds, not a minute.
  for name in "$@"; do
    (openssl ecparam -name prime256v1 -genkey -noout -out "$dir/$name.key.pem" &&
      openssl req -new -key "$dir/$name.key.pem" -subj "/CN=$name" -out "$dir/ca/$name.csr") &
  done
  wait_all
  for name in "$@"; do
    openssl ca -batch -notext -config "$dir/ca/openssl.cnf" -in "$dir/ca/$name.csr" \
      -startdate "$(stamp "-$before")" -enddate "$(stamp "$((days - before))")" \
      -out "$dir/$name.cert.pem" 2>"$dir/ca/last.err" || { cat "$dir/ca/last.err" >&2; exit 1; }
    rm -f "$dir/ca/$name.csr"
  done
  for name in "$@"; do permissions "$name" & done
  wait_all
}

wait_all() {  # waits for every background job; fails if one did
  local failed=0 pid
  for pid in $(jobs -p); do wait "$pid" || failed=1; done
  ((failed == 0)) || { echo "$0: making a key, a request or a signature failed" >&2; exit 1; }
}

ca() {  # ca NAME CN: a self-signed ECDSA CA, valid 10 years
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/ca/$1.key.pem"
  chmod 600 "$dir/ca/$1.key.pem"
  openssl req -x509 -new -key "$dir/ca/$1.key.pem" -sha256 -days 3650 \
    -subj "/CN=$2" -out "$dir/$1.pem" 2>/dev/null
}

governance() {
  sed "s|@DOMAINS@|$domains|" >"$dir/governance.xml" <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<!-- flockmap's domain rules (docs/SECURITY.md): only authenticated participants take part;
     every RTPS message is encrypted and authenticated (AES-GCM), discovery and liveliness
     too; every topic's payload is encrypted again with its writer's key (end to end, given
     only to the readers access control lets match); reading and writing any topic needs a
     grant. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      @DOMAINS@
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <!-- The map as every topic below, but with its submessages signed (GMAC) as well:
             the readers of a topic without metadata protection have no key of their own, and
             Cyclone DDS 0.10 then sends its reader's crypto tokens empty, which Fast DDS 2.9
             refuses ("Incorrect remote CryptoSequence length"): it never sends such a reader
             a sample. Signed, a Cyclone tool's reader has a key, and it reads the map
             (docs/SECURITY.md, "A Cyclone DDS tool"). The first rule that matches applies. -->
        <topic_rule>
          <topic_expression>flockmap/map</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  sign "$dir/governance.xml" "$dir/governance.p7s"
}

umask 077
case $mode in
  new)
    agents=$1
    [[ $agents =~ ^[0-9]+$ && $agents -ge 1 ]] || { echo "$0: AGENTS must be a whole number >= 1, got '$agents'" >&2; exit 2; }
    days=${2:-$days}
    [[ $days =~ ^[0-9]+$ && $days -ge 1 ]] || { echo "$0: DAYS must be a whole number >= 1, got '$days'" >&2; exit 2; }
    mkdir -p "$dir/ca"
    chmod 700 "$dir" "$dir/ca"
    ca identity_ca "flockmap identity CA"
    ca permissions_ca "flockmap permissions CA"
    governance
    names=(flockmap-leader flockmap-monitor flockmap-tool)
    for ((i = 0; i < agents; i++)); do names+=("flockmap-agent-$i"); done
    identity "${names[@]}"
    ;;
  add)
    [[ -f $dir/ca/identity_ca.key.pem ]] || { echo "$0: $dir/ca/identity_ca.key.pem: no such file (not a set made by this script)" >&2; exit 1; }
    identity "$@"
    ;;
  permissions)
    [[ -f $dir/ca/permissions_ca.key.pem ]] || { echo "$0: $dir/ca/permissions_ca.key.pem: no such file" >&2; exit 1; }
    for name in "$@"; do permissions "$name"; done
    echo "$0: give each of $* its new NAME.permissions.p7s" >&2
    ;;
  revoke)
    [[ -f $dir/ca/identity_ca.key.pem ]] || { echo "$0: $dir/ca/identity_ca.key.pem: no such file" >&2; exit 1; }
    cnf
    for name in "$@"; do
      [[ -f $dir/$name.cert.pem ]] || { echo "$0: $dir/$name.cert.pem: no such file" >&2; exit 1; }
      openssl ca -batch -config "$dir/ca/openssl.cnf" -revoke "$dir/$name.cert.pem" 2>"$dir/ca/last.err" ||
        { cat "$dir/ca/last.err" >&2; exit 1; }
      rm -f "$dir/$name.key.pem" "$dir/$name.cert.pem" "$dir/$name.permissions.p7s" "$dir/$name.permissions.xml"
    done
    openssl ca -batch -config "$dir/ca/openssl.cnf" -gencrl -out "$dir/identity_crl.pem" 2>"$dir/ca/last.err" ||
      { cat "$dir/ca/last.err" >&2; exit 1; }
    echo "$0: revoked $*; give every participant $dir/identity_crl.pem (in its --secure folder)" >&2
    ;;
esac
