#!/usr/bin/env bash
# --secure (DDS Security): the log equals the plain run's byte for byte, the material is made
# once and reused, and the run keeps out whoever lacks the rights, each refusal named:
#  - a participant without a certificate (plain configuration, the run's discovery tag) sees no
#    endpoint and no sample of the run, and its writes reach no reader;
#  - a valid identity without the right to write (the recorder's) is refused the setpoint
#    writer, while it may still read (test/chain, and a paper/line run where set points flow);
#  - an expired certificate and one from a foreign CA cannot create a participant, with
#    Cyclone's reason;
#  - a service whose permissions lack its own output topic fails, naming itself.
#  - on the wire, discovery and data are encrypted (no type name readable in any packet).
# In each case the run itself completes with the same log. Positive controls show the probe
# does see and reach a plain run, so the secure assertions can fail.
. "$(dirname "$0")/lib.sh"

GEN="$SRC/qos/secure/cfsim-secure.sh"
PROBE="$BIN/cfsim-secprobe"
# Liveliness and stalls are not under test: a 1 s lease and a 20 s stall timeout keep a starved
# but live process on a shared 2-core machine from aborting the run (neither changes results).
LIVE=(--set run.lease_s=1 --set run.stall_timeout_s=20)
SCN=(test/chain "${LIVE[@]}")
PACED=(--realtime 0.5) # 5 s of wall time: long enough for a probe to meet the run

# The plain run every secure run must equal (realtime paces, it never changes results).
"$BIN/cfsim-launch" "${SCN[@]}" --out "$WORK/plain" >"$WORK/plain.log" 2>&1 ||
  fail_show "plain reference run failed"
REF="$WORK/plain/run.cbor"

# launch_paced DIR NAME [launcher args]: start a paced run in the background (PID_NAME) and
# wait until it is stepping (its log grows). Probes join only then: the start-up matching
# counts endpoints, so an extra reader that a writer matches before the recorder's would let
# the writer start while the recorder still misses its first sample (see the report), which
# is not what these cases test.
launch_paced() {
  local dir="$1" name="$2"
  shift 2
  track_pid_file "$dir/pids"
  start "$name" "$BIN/cfsim-launch" "${SCN[@]}" "${PACED[@]}" --out "$dir" "$@"
  wait_growing "$dir/run.cbor" 30000 || fail_show "run $dir did not start stepping within 30 s"
}

# expect_run_ok DIR: the launcher ends within 30 s with 0 and the log equals the plain run's.
expect_run_ok() {
  wait_gone "$PID_launcher" 30000 || fail_show "launcher still running after 30 s"
  local rc
  rc=$(exit_of "$PID_launcher")
  [ "$rc" -eq 0 ] || fail_show "run $1 failed (launcher exit $rc)"
  cmp "$1/run.cbor" "$REF" || fail_show "run $1: log differs from the plain run's"
}

# probe LABEL URI ARGS...: the probe started as LABEL with CYCLONEDDS_URI=URI (PID_LABEL).
probe() {
  local label="$1" uri="$2"
  shift 2
  start "$label" env CYCLONEDDS_URI="$uri" "$PROBE" --label "$label" "$@"
}

# probe_done LABEL EXPECTED_EXIT: the probe ends within 15 s with that status.
probe_done() {
  local pid_var="PID_$1" rc
  wait_gone "${!pid_var}" 15000 || fail_show "probe $1 still running after 15 s"
  rc=$(exit_of "${!pid_var}")
  [ "$rc" -eq "$2" ] || fail_show "probe $1 exit $rc, expected $2"
}

# field LABEL WHAT: the number the probe printed after "secprobe LABEL: WHAT "
field() {
  awk -v p="secprobe $1: $2 " 'index($0, p) == 1 { print substr($0, length(p) + 1) + 0 }' \
    "$WORK/$1.log"
}

secure_equals_plain_case() {
  local run="$WORK/run"
  "$BIN/cfsim-launch" "${SCN[@]}" --secure --out "$run" >"$WORK/launcher.log" 2>&1 ||
    fail_show "secure run failed"
  cmp "$run/run.cbor" "$REF" || fail "secure log differs from the plain log"
  # every process had its own identity: the configuration of each names its role's fragment
  for role in timemaster chain_a chain_b chain_c chain_d recorder; do
    [ -s "$run/secure/$role/cert.pem" ] || fail "no certificate for $role"
    openssl x509 -in "$run/secure/$role/cert.pem" -noout -subject | grep -q "CN = $role" ||
      fail "$role's certificate does not name $role"
    openssl smime -verify -in "$run/secure/$role/permissions.p7s" -CAfile "$run/secure/ca.pem" \
      -out /dev/null 2>/dev/null || fail "$role's permissions are not signed by the run's CA"
  done
  openssl smime -verify -in "$run/secure/governance.p7s" -CAfile "$run/secure/ca.pem" \
    -out /dev/null 2>/dev/null || fail "the governance is not signed by the run's CA"
  # a second run in the same directory reuses the material (the certificates stay the same)
  local before after
  before="$(cat "$run"/secure/*/cert.pem | sha256sum)"
  "$BIN/cfsim-launch" "${SCN[@]}" --secure --out "$run" >>"$WORK/launcher.log" 2>&1 ||
    fail_show "second secure run failed"
  after="$(cat "$run"/secure/*/cert.pem | sha256sum)"
  [ "$before" = "$after" ] || fail "the second run remade the security material"
  cmp "$run/run.cbor" "$REF" || fail "second secure log differs from the plain log"
  # the material never goes into the source tree
  ! bash "$GEN" "$SRC/secure-test-material" timemaster 2>"$WORK/gen.log" ||
    fail "cfsim-secure.sh wrote into the source tree"
  [ ! -e "$SRC/secure-test-material" ] || fail "cfsim-secure.sh created a directory in the source tree"
  expect_in "$WORK/gen.log" "is inside the source tree"
}

# A paper scenario (white-box object, every service its own identity), shortened; while it runs
# (paced), the recorder's identity tries to write set points: refused, the log unchanged.
paper_case() {
  local rows=(--set trajectory.rows=480 "${LIVE[@]}") run="$WORK/secure"
  "$BIN/cfsim-launch" paper/line "${rows[@]}" --out "$WORK/plain" >/dev/null 2>&1 ||
    fail "plain paper/line failed"
  track_pid_file "$run/pids"
  start launcher "$BIN/cfsim-launch" paper/line "${rows[@]}" "${PACED[@]}" --secure --out "$run"
  wait_growing "$run/run.cbor" 30000 || fail_show "secure paper/line did not start stepping"
  probe recorder "file://$run/cyclonedds.xml,file://$run/secure/recorder/cyclonedds.xml" \
    --read state --write setpoint --seconds 2
  probe_done recorder 4
  wait_gone "$PID_launcher" 30000 || fail_show "launcher still running after 30 s"
  local rc
  rc=$(exit_of "$PID_launcher")
  [ "$rc" -eq 0 ] || fail_show "secure paper/line failed (launcher exit $rc)"
  cmp "$WORK/plain/run.cbor" "$run/run.cbor" ||
    fail "paper/line: the secure log differs from the plain log"
  expect_in "$WORK/recorder.log" \
    "secprobe recorder: refused: cannot create the writer of cfsim_setpoint: Not Allowed By Security"
  [ "$(field recorder "read state samples")" -gt 0 ] ||
    fail_show "the recorder's identity could not read state (it is allowed to)"
  grep -q "<topic>cfsim_setpoint</topic>" "$run/secure/trajectory/permissions.xml" ||
    fail "the trajectory may not publish setpoint"
}

# (1) No certificate: the run's own loopback configuration and discovery tag, no security.
outsider_case() {
  local run="$WORK/run"
  launch_paced "$run" launcher --secure
  probe outsider "file://$run/cyclonedds.xml" --read chain_a --read grant --read registration \
    --write chain_b --seconds 2
  probe_done outsider 0
  expect_run_ok "$run"
  [ "$(field outsider publications)" -eq 0 ] || fail_show "the outsider discovered publications"
  for t in chain_a grant registration; do
    [ "$(field outsider "read $t samples")" -eq 0 ] || fail_show "the outsider read $t"
  done
  [ "$(field outsider "write chain_b matched_readers")" -eq 0 ] ||
    fail_show "the outsider's chain_b writer reached a reader of the run"
  [ "$(field outsider "write chain_b matched_readers 0 written")" -gt 0 ] ||
    fail_show "the outsider wrote nothing"
  # control: the same probe in a plain run sees its samples and reaches its readers
  local plain="$WORK/plainrun"
  launch_paced "$plain" plainlauncher
  probe control "file://$plain/cyclonedds.xml" --read chain_a --read grant --write chain_b \
    --seconds 2
  probe_done control 0
  wait_gone "$PID_plainlauncher" 30000 || fail_show "plain launcher still running"
  [ "$(field control "read chain_a samples")" -gt 0 ] || fail_show "control: no chain_a samples"
  [ "$(field control "read grant samples")" -gt 0 ] || fail_show "control: no grants"
  [ "$(field control "write chain_b matched_readers")" -gt 0 ] ||
    fail_show "control: the chain_b writer reached no reader"
  [ "$(field control publications)" -gt 0 ] || fail_show "control: no publications discovered"
}

# (2) A valid identity, the recorder's: it may read, but not write setpoint (nor chain_b).
underprivileged_case() {
  local run="$WORK/run"
  launch_paced "$run" launcher --secure
  probe recorder "file://$run/cyclonedds.xml,file://$run/secure/recorder/cyclonedds.xml" \
    --read chain_a --write setpoint --write chain_b --seconds 2
  probe_done recorder 4
  expect_run_ok "$run"
  expect_in "$WORK/recorder.log" \
    "secprobe recorder: refused: cannot create the writer of cfsim_setpoint: Not Allowed By Security"
  expect_in "$WORK/recorder.log" \
    "secprobe recorder: refused: cannot create the writer of cfsim_chain_b: Not Allowed By Security"
  [ "$(field recorder "read chain_a samples")" -gt 0 ] ||
    fail_show "the recorder's identity could not read chain_a (it is allowed to)"
}

# sign_cert CA_CERT CA_KEY SUBJECT OUT [START END]: an EC key OUT.key and certificate OUT.pem,
# with explicit validity dates (YYYYMMDDHHMMSSZ) when given.
sign_cert() {
  local ca="$1" ca_key="$2" subj="$3" out="$4" db="$4.db"
  mkdir -p "$db"
  : >"$db/index"
  echo 01 >"$db/serial"
  cat >"$db/ca.cnf" <<EOF
[ca]
default_ca = test_ca
[test_ca]
database = $db/index
serial = $db/serial
new_certs_dir = $db
default_md = sha256
default_days = 30
policy = any
[any]
commonName = supplied
organizationName = optional
EOF
  openssl ecparam -name prime256v1 -genkey -noout -out "$out.key"
  openssl req -new -key "$out.key" -subj "$subj" -out "$out.csr"
  openssl ca -batch -config "$db/ca.cnf" -cert "$ca" -keyfile "$ca_key" \
    ${5:+-startdate "$5"} ${6:+-enddate "$6"} -in "$out.csr" -out "$out.pem" 2>"$out.err" ||
    { cat "$out.err" >&2; fail "cannot sign $out.pem"; }
}

# fragment ROLE_DIR CERT KEY OUT: the role's security fragment with another identity.
fragment() {
  sed -e "s#file:$1/cert.pem#file:$2#" -e "s#file:$1/key.pem#file:$3#" "$1/cyclonedds.xml" >"$4"
  grep -qF "file:$2" "$4" || fail "could not swap the identity in $4"
}

# (3) An expired certificate of the run's CA and a certificate of a foreign CA.
bad_certificates_case() {
  local run="$WORK/run" sec="$WORK/run/secure" bad="$WORK/bad"
  mkdir -p "$bad"
  launch_paced "$run" launcher --secure
  sign_cert "$sec/ca.pem" "$sec/ca.key" "/O=cfsim/CN=recorder" "$bad/expired" \
    20200101000000Z 20210101000000Z
  fragment "$sec/recorder" "$bad/expired.pem" "$bad/expired.key" "$bad/expired.xml"
  openssl ecparam -name prime256v1 -genkey -noout -out "$bad/foreign-ca.key"
  openssl req -x509 -new -key "$bad/foreign-ca.key" -days 30 -subj "/O=cfsim/CN=cfsim run CA" \
    -out "$bad/foreign-ca.pem"
  sign_cert "$bad/foreign-ca.pem" "$bad/foreign-ca.key" "/O=cfsim/CN=chain_b" "$bad/foreign"
  fragment "$sec/chain_b" "$bad/foreign.pem" "$bad/foreign.key" "$bad/foreign.xml"
  probe expired "file://$run/cyclonedds.xml,file://$bad/expired.xml" --read chain_a --seconds 1
  probe foreign "file://$run/cyclonedds.xml,file://$bad/foreign.xml" --write chain_b --seconds 1
  probe_done expired 5
  probe_done foreign 5
  expect_run_ok "$run"
  expect_in "$WORK/expired.log" "secprobe expired: participant refused: cannot create the DDS participant"
  expect_in "$WORK/expired.log" "certificate has expired; subject: /CN=recorder/O=cfsim"
  expect_in "$WORK/expired.log" "$bad/expired.xml"
  expect_in "$WORK/foreign.log" "secprobe foreign: participant refused: cannot create the DDS participant"
  expect_in "$WORK/foreign.log" "certificate signature failure; subject: /CN=chain_b/O=cfsim"
}

# A service whose permissions do not grant its own output: it fails and says who it is.
service_refused_case() {
  sed 's/^chain_b .*/chain_b      -                       chain_a/' \
    "$SRC/qos/secure/policy.txt" >"$WORK/policy.txt"
  local rc=0
  CFSIM_SECURE_POLICY="$WORK/policy.txt" "$BIN/cfsim-launch" "${SCN[@]}" --secure \
    --out "$WORK/run" >"$WORK/launcher.log" 2>&1 || rc=$?
  [ "$rc" -ne 0 ] || fail_show "the run completed although chain_b may not write chain_b"
  echo "launcher exit $rc"
  grep -qF "cfsim-chain_b (chain_b): topic 'cfsim_chain_b': not allowed by security: the permissions of participant 'chain_b' (role chain_b) do not grant it" \
    "$WORK/launcher.log" || fail_show "chain_b did not say why (launcher exit $rc)"
}

# On the wire: plain DDS carries the type names (discovery) and the registrations' port types
# ("Scalar") in the clear; under --secure none of them appears in any packet on lo.
wire_case() {
  local mode rc
  for mode in plain secure; do
    local run="$WORK/$mode" raw="$WORK/$mode.raw" extra=()
    [ "$mode" = secure ] && extra=(--secure)
    start "capture_$mode" python3 "$SRC/tests/security/capture_lo.py" --ready "$WORK/$mode.ready" \
      --out "$raw" --timeout 120
    local pid_var="PID_capture_$mode" deadline=$(($(now_ms) + 10000))
    until [ -f "$WORK/$mode.ready" ]; do
      if ! kill -0 "${!pid_var}" 2>/dev/null; then
        rc=$(exit_of "${!pid_var}")
        if [ "$rc" -eq 3 ]; then # the kernel refused the packet socket: say so, check nothing
          echo "note: $(cat "$WORK/capture_$mode.log"); wire case not checked"
          return 0
        fi
        fail_show "capture_lo.py ended with $rc"
      fi
      [ "$(now_ms)" -lt "$deadline" ] || fail_show "capture_lo.py not ready within 10 s"
      sleep 0.02
    done
    "$BIN/cfsim-launch" "${SCN[@]}" "${extra[@]}" --out "$run" >"$WORK/launcher-$mode.log" 2>&1 ||
      fail_show "$mode run failed"
    kill -TERM "${!pid_var}"
    wait_gone "${!pid_var}" 5000 || fail_show "capture_lo.py did not stop"
    rc=$(exit_of "${!pid_var}")
    [ "$rc" -eq 0 ] || fail_show "capture_lo.py exit $rc"
    cmp "$run/run.cbor" "$REF" || fail "$mode run: log differs from the reference"
  done
  local plain_n secure_n secure_reg
  plain_n=$(grep -c -aF Scalar "$WORK/plain.raw" || true)
  secure_n=$(grep -c -aF Scalar "$WORK/secure.raw" || true)
  secure_reg=$(grep -c -aF cfsim::Registration "$WORK/secure.raw" || true)
  echo "plain: $(cat "$WORK/capture_plain.log"), 'Scalar' in $plain_n; secure: $(cat "$WORK/capture_secure.log"), 'Scalar' in $secure_n, 'cfsim::Registration' in $secure_reg"
  [ "$plain_n" -gt 0 ] || fail "control: the plain run's packets do not show 'Scalar'"
  [ "$secure_n" -eq 0 ] || fail "'Scalar' is readable in $secure_n places of the secure run's packets"
  [ "$secure_reg" -eq 0 ] || fail "'cfsim::Registration' is readable in the secure run's packets"
}

run_case secure_equals_plain secure_equals_plain_case
run_case wire wire_case
run_case paper_line paper_case
run_case outsider outsider_case
run_case underprivileged underprivileged_case
run_case bad_certificates bad_certificates_case
run_case service_refused service_refused_case
finish_cases
