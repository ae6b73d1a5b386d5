#!/usr/bin/env bash
# --secure with certificates that are expired, from another CA, missing, not matching their
# key, tampered with, or granted to someone else: the process exits within seconds (no hang)
# with a message naming the file and the reason. A good set gets past them (the control).
# usage (inside scripts/netns-run): secure_certs.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
short_scenario "$src" 300 "$work/s.yaml" || exit 1
make_certs() { bash "$src/scripts/make-certs.sh" "$@" >"$work/make-certs.out" 2>&1; }

make_certs "$work/good" 1 || { cat "$work/make-certs.out"; exit 1; }
make_certs "$work/other" 1 || exit 1
check "make-certs.sh makes the folder mode 0700" test "$(stat -c %a "$work/good")" = 700
check "and the keys mode 0600" test "$(stat -c %a "$work/good/flockmap-agent-0.key.pem")" = 600
# Expired: valid from 10 days ago for 5 days.
FLOCKMAP_CERT_DAYS_BEFORE=10 make_certs "$work/expired" 1 5 || exit 1
check "openssl agrees the expired certificate has expired" \
  bash -c "! openssl x509 -checkend 0 -noout -in '$work/expired/flockmap-agent-0.cert.pem' >/dev/null"

# agent_with DIR NAME: starts agent 0 with --secure DIR (20 s at most); output in $work/NAME.out
agent_with() {
  local start
  start=$(date +%s.%N)
  timeout 20 "$bin/flockmap-agent" --id 0 --scenario "$work/s.yaml" --domain "$domain" \
    --secure "$1" --startup-timeout 3 >"$work/$2.out" 2>&1
  rc=$?
  took=$(python3 -c "import sys; print(round(float(sys.argv[2]) - float(sys.argv[1]), 1))" "$start" "$(date +%s.%N)")
  tail -n 2 "$work/$2.out"
}
# refused NAME FILE REASON_REGEX: the agent stopped (not killed by timeout) naming FILE and why
refused() {
  check "[$1] the agent exits with an error, not a hang (rc $rc after $took s)" \
    test "$rc" -ne 0 -a "$rc" -ne 124
  check "[$1] the message names $2 and the reason" grep -qE "$(basename "$2").*$3" "$work/$1.out"
}

agent_with "$work/good" good
check "[good set] the agent gets past its certificates (DDS Security on)" \
  grep -q "DDS Security on" "$work/good.out"
check "[good set] and waits for the swarm, no certificate refused (rc $rc after $took s)" \
  bash -c "! grep -q -- '--secure:\|DDS Security refused' '$work/good.out' && test $rc -ne 124 && python3 -c 'import sys; sys.exit(0 if float(sys.argv[1]) >= 3 else 1)' $took"

agent_with "$work/expired" expired
refused expired "$work/expired/flockmap-agent-0.cert.pem" "expired"

cp -r "$work/good" "$work/wrong-ca"
cp "$work/other/flockmap-agent-0.cert.pem" "$work/other/flockmap-agent-0.key.pem" "$work/wrong-ca/"
agent_with "$work/wrong-ca" wrong-ca
refused wrong-ca "$work/wrong-ca/flockmap-agent-0.cert.pem" "does not verify against the identity CA"

cp -r "$work/good" "$work/no-key"
rm "$work/no-key/flockmap-agent-0.key.pem"
agent_with "$work/no-key" no-key
refused no-key "$work/no-key/flockmap-agent-0.key.pem" "no such file"

cp -r "$work/good" "$work/wrong-key"
cp "$work/good/flockmap-leader.key.pem" "$work/wrong-key/flockmap-agent-0.key.pem"
agent_with "$work/wrong-key" wrong-key
refused wrong-key "$work/wrong-key/flockmap-agent-0.key.pem" "not the key of the certificate"

cp -r "$work/good" "$work/tampered"
sed -i 's|<topic>flockmap/config</topic>|<topic>flockmap/map</topic>|' "$work/tampered/flockmap-agent-0.permissions.p7s"
agent_with "$work/tampered" tampered
refused tampered "$work/tampered/flockmap-agent-0.permissions.p7s" "signature does not verify"

cp -r "$work/good" "$work/other-ca-permissions"
cp "$work/other/permissions_ca.pem" "$work/other-ca-permissions/"
agent_with "$work/other-ca-permissions" other-ca-permissions
refused other-ca-permissions "$work/other-ca-permissions/governance.p7s" "signature does not verify"

# Validly signed, but granted to the leader: Fast DDS itself refuses the participant.
cp -r "$work/good" "$work/granted-to-another"
cp "$work/good/flockmap-leader.permissions.p7s" "$work/granted-to-another/flockmap-agent-0.permissions.p7s"
agent_with "$work/granted-to-another" granted-to-another
check "[granted to another] the agent exits with an error, not a hang (rc $rc after $took s)" \
  test "$rc" -ne 0 -a "$rc" -ne 124
check "[granted to another] the message says DDS Security refused it, naming the folder" \
  grep -q "DDS Security refused the participant flockmap-agent-0 (certificates in $work/granted-to-another" "$work/granted-to-another.out"

# Retired: make-certs.sh --revoke writes identity_crl.pem; a revoked certificate with it beside.
cp -r "$work/good" "$work/revoked"
cp "$work/good/flockmap-agent-0".* "$work/"
bash "$src/scripts/make-certs.sh" --revoke "$work/revoked" flockmap-agent-0 >"$work/revoke.out" 2>&1
check "make-certs.sh --revoke writes identity_crl.pem" test -f "$work/revoked/identity_crl.pem"
cp "$work/flockmap-agent-0".* "$work/revoked/"
agent_with "$work/revoked" revoked
refused revoked "$work/revoked/flockmap-agent-0.cert.pem" "certificate revoked"

# Command line: a folder that is not one; auto outside flockmap run.
timeout 20 "$bin/flockmap-agent" --id 0 --scenario "$work/s.yaml" --domain "$domain" --secure "$work/nowhere" >"$work/nowhere.out" 2>&1
rc=$?
check "--secure with no such folder: exit 2 naming --secure (rc $rc)" \
  bash -c "test $rc -eq 2 && grep -q -- '--secure.*nowhere.*not a folder' '$work/nowhere.out'"
timeout 20 "$bin/flockmap-leader" --scenario "$work/s.yaml" --domain "$domain" --secure auto >"$work/auto.out" 2>&1
rc=$?
check "--secure auto outside flockmap run: exit 2 (rc $rc)" \
  bash -c "test $rc -eq 2 && grep -q -- '--secure.*auto is for flockmap run' '$work/auto.out'"
finish
