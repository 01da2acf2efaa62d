#!/usr/bin/env bash
# cfsim-secure.sh OUTDIR [ROLE...]: DDS Security material for a cfsim run (bash + openssl).
#
# Writes into OUTDIR (never into the source tree):
#   ca.pem, ca.key                    one CA, the identity CA and the permissions CA
#   governance.xml, governance.p7s    discovery and liveliness encrypted, every cfsim_* topic
#                                     encrypted with read and write access control, no
#                                     unauthenticated participants
#   ROLE/cert.pem, ROLE/key.pem       the role's identity (EC P-256, CN=ROLE, O=cfsim)
#   ROLE/permissions.xml, .p7s        what the role may publish and subscribe (policy.txt)
#   ROLE/cyclonedds.xml               Cyclone fragment: the security plugins and these files;
#                                     appended to the run's configuration in CYCLONEDDS_URI
# Documents are S/MIME signed by the CA. ROLEs default to every role of the policy.
# Idempotent: material that exists, is complete, was made from the same script and policy and
# stays valid for another day is kept; only what is missing is made (a few ms per role).
#
# Environment: CFSIM_SECURE_POLICY (default: policy.txt beside this script),
# CFSIM_SECURE_DAYS (identity validity, default 365), CFSIM_DDS_SECURITY_DIR (the directory of
# libdds_security_{auth,ac,crypto}.so, default: found beside the installed libddsc).
set -euo pipefail
export TZ=UTC # the documents' dates are UTC (printf %(...)T follows TZ)

ME="cfsim-secure"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)"
SOURCE_TREE="$(cd "$HERE/../.." && pwd -P)"
POLICY="${CFSIM_SECURE_POLICY:-$HERE/policy.txt}"
DAYS="${CFSIM_SECURE_DAYS:-365}"

die() { echo "$ME: $*" >&2; exit 1; }

[ $# -ge 1 ] || die "usage: cfsim-secure.sh OUTDIR [ROLE...]"
OUT="$1"
shift
command -v openssl >/dev/null || die "openssl not found (Debian package openssl)"
[ -r "$POLICY" ] || die "cannot read the policy $POLICY"
case "$DAYS" in '' | *[!0-9]*) die "CFSIM_SECURE_DAYS='$DAYS': expected a number of days" ;; esac

OUT="$(realpath -m -- "$OUT")"
case "$OUT/" in "$SOURCE_TREE"/*) die "$OUT is inside the source tree; give a run directory" ;; esac
mkdir -p "$OUT" || die "cannot create $OUT"
OUT="$(cd "$OUT" && pwd -P)"
# the paths go into XML and into CYCLONEDDS_URI (a comma-separated list)
case "$OUT" in *[\<\>\&\"\',]*) die "$OUT: the path must not contain < > & \" ' or ," ;; esac

# ---- the policy: role -> published and subscribed topics ------------------------------------
declare -A PUB SUB
ROLES_ALL=()
lineno=0
while IFS= read -r line || [ -n "$line" ]; do
  lineno=$((lineno + 1))
  line="${line%%#*}"
  read -r role pub sub extra <<<"$line" || true
  [ -n "${role:-}" ] || continue
  [ -n "${sub:-}" ] && [ -z "${extra:-}" ] ||
    die "$POLICY line $lineno: expected 'role publishes subscribes' (use - for none)"
  [[ "$role" =~ ^[A-Za-z0-9_.-]+$ ]] || die "$POLICY line $lineno: bad role name '$role'"
  for list in "$pub" "$sub"; do
    [[ "$list" =~ ^(-|[A-Za-z0-9_]+(,[A-Za-z0-9_]+)*)$ ]] ||
      die "$POLICY line $lineno: bad topic list '$list' (comma-separated names, or -)"
  done
  [ -z "${PUB[$role]+x}" ] || die "$POLICY line $lineno: role '$role' listed twice"
  PUB[$role]="$pub"
  SUB[$role]="$sub"
  ROLES_ALL+=("$role")
done <"$POLICY"
[ -n "${PUB[timemaster]+x}" ] || die "$POLICY has no line for the timemaster"

ROLES=("$@")
[ ${#ROLES[@]} -gt 0 ] || ROLES=("${ROLES_ALL[@]}")
for role in "${ROLES[@]}"; do
  [ -n "${PUB[$role]+x}" ] ||
    die "role '$role' has no line in the security policy $POLICY (add: role publishes subscribes)"
done

# ---- the security plugins: installed beside libddsc (Debian: libddsc0debian/) ----------------
plugin_dir() {
  local d candidates=()
  [ -n "${CFSIM_DDS_SECURITY_DIR:-}" ] && candidates+=("$CFSIM_DDS_SECURITY_DIR")
  local lib
  lib="$(ldconfig -p 2>/dev/null | awk '/libddsc\.so/ { print $NF; exit }')" || true
  [ -n "$lib" ] && lib="$(readlink -f "$lib")" && candidates+=("$(dirname "$lib")")
  d="$(pkg-config --variable=libdir CycloneDDS 2>/dev/null)" && [ -n "$d" ] && candidates+=("$d")
  candidates+=(/usr/lib/x86_64-linux-gnu /usr/lib /usr/local/lib)
  for d in "${candidates[@]}"; do
    for sub in libddsc0debian .; do
      if [ -f "$d/$sub/libdds_security_auth.so" ] && [ -f "$d/$sub/libdds_security_ac.so" ] &&
        [ -f "$d/$sub/libdds_security_crypto.so" ]; then
        (cd "$d/$sub" && pwd -P)
        return 0
      fi
    done
  done
  return 1
}
PLUGINS="" # found when a role's fragment is written (reusing material needs no search)
need_plugins() {
  [ -n "$PLUGINS" ] && return 0
  PLUGINS="$(plugin_dir)" ||
    die "Cyclone DDS security plugins (libdds_security_auth.so, _ac.so, _crypto.so) not found beside libddsc; set CFSIM_DDS_SECURITY_DIR"
  case "$PLUGINS" in *[\<\>\&\"\',]*) die "$PLUGINS: unusable path for XML" ;; esac
}

# ---- one lock, one version: a second launcher waits; a changed script or policy remakes all --
exec 9>"$OUT/.lock"
flock 9
VERSION="$(cat "${BASH_SOURCE[0]}" "$POLICY" | sha256sum | cut -c1-16)"
# Each certificate has FILE.expires (seconds since 1970, when it and its grant end), so checking
# material that exists costs no openssl start.
printf -v NOW '%(%s)T' -1
valid_a_day() {
  local expires=0
  [ -s "$1" ] && [ -r "$1.expires" ] && read -r expires <"$1.expires" || return 1
  [[ "$expires" =~ ^[0-9]+$ ]] && [ $((expires - NOW)) -gt 86400 ]
}
version=""
[ -r "$OUT/.version" ] && read -r version <"$OUT/.version"
if [ "$version" != "$VERSION" ] || ! valid_a_day "$OUT/ca.pem" || [ ! -s "$OUT/ca.key" ]; then
  for role in "${ROLES_ALL[@]}"; do rm -rf "${OUT:?}/$role"; done
  rm -f "$OUT/ca.pem" "$OUT/ca.pem.expires" "$OUT/ca.key" "$OUT/ca.srl" "$OUT/governance.xml" \
    "$OUT/governance.p7s" "$OUT/.version"
  # digitalSignature: the CA also signs the S/MIME documents (OpenSSL checks the purpose)
  (umask 077 && exec openssl req -x509 -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 \
    -nodes -keyout "$OUT/ca.key" -sha256 -days $((DAYS + 365)) -subj "/O=cfsim/CN=cfsim run CA" \
    -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$OUT/ca.pem" 2>/dev/null) || die "cannot make the CA"
  echo $((NOW + (DAYS + 365) * 86400)) >"$OUT/ca.pem.expires"
  echo "$VERSION" >"$OUT/.version"
fi

sign() { # sign FILE.xml: FILE.p7s, S/MIME (text) signed by the CA, as Cyclone reads it
  openssl smime -sign -text -in "$1" -out "${1%.xml}.p7s" -signer "$OUT/ca.pem" \
    -inkey "$OUT/ca.key" || die "cannot sign $1"
}

topic_list() { # topic_list "a,b" INDENT: one <topic> element per name
  local t
  [ "$1" = "-" ] && return 0
  for t in ${1//,/ }; do printf '%s<topic>cfsim_%s</topic>\n' "$2" "$t"; done
}

if [ ! -s "$OUT/governance.p7s" ]; then
  cat >"$OUT/governance.xml" <<'XML'
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>cfsim_*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
  sign "$OUT/governance.xml"
fi

# with_streams "a,b" PATTERN...: the data topics and, after each, its derived streams (one per
# printf PATTERN); "-" (none) stays "-"
with_streams() {
  local t p out="$1"
  [ "$1" = - ] && { echo -; return 0; }
  for t in ${1//,/ }; do
    [ "$t" = episode_request ] && continue # a control topic
    for p in "${@:2}"; do out="$out,$(printf "$p" "$t")"; done
  done
  echo "$out"
}

make_role() {
  need_plugins
  local role="$1" dir="$OUT/$1" pub="${PUB[$1]}" sub="${SUB[$1]}"
  mkdir -p "$dir"
  # every data topic has a log stream (cfsim_log_<topic>), which its writer publishes too and
  # only the recorder reads, and thinned streams (cfsim_<topic>_every<k>) for slower readers
  # (services/runtime/cfs_node.c)
  if [ "$role" = recorder ]; then
    sub="$(with_streams "$sub" "log_%s")"
  elif [ "$role" != timemaster ]; then
    pub="$(with_streams "$pub" "log_%s" "%s_every*")"
    sub="$(with_streams "$sub" "%s_every*")"
  fi
  if [ "$role" != timemaster ]; then # the participant side of the control protocol
    pub="$([ "$pub" = - ] && echo "" || echo "$pub,")registration,progress"
    sub="$([ "$sub" = - ] && echo "" || echo "$sub,")start,grant,stop,abort,reset"
  fi
  # the grant is valid as long as the certificate (which starts a moment after NOW)
  local not_before not_after
  printf -v not_before '%(%Y-%m-%dT%H:%M:%S)T' "$NOW"
  printf -v not_after '%(%Y-%m-%dT%H:%M:%S)T' $((NOW + DAYS * 86400))
  (umask 077 && exec openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
    -keyout "$dir/key.pem" -subj "/O=cfsim/CN=$role" -out "$dir/cert.csr" 2>/dev/null) ||
    die "cannot make the key of $role"
  openssl x509 -req -in "$dir/cert.csr" -CA "$OUT/ca.pem" -CAkey "$OUT/ca.key" \
    -CAcreateserial -CAserial "$OUT/ca.srl" -sha256 -days "$DAYS" -out "$dir/cert.pem" \
    2>/dev/null || die "cannot sign the certificate of $role"
  rm -f "$dir/cert.csr"
  echo $((NOW + DAYS * 86400)) >"$dir/cert.pem.expires"
  {
    cat <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="cfsim_$role">
      <subject_name>CN=$role,O=cfsim</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish>
          <topics>
XML
    topic_list "$pub" "            "
    cat <<XML
          </topics>
        </publish>
        <subscribe>
          <topics>
XML
    topic_list "$sub" "            "
    cat <<XML
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  } >"$dir/permissions.xml"
  sign "$dir/permissions.xml"
  cat >"$dir/cyclonedds.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<!-- DDS Security for cfsim role '$role' (made by qos/secure/cfsim-secure.sh) -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <Security>
      <Authentication>
        <Library path="$PLUGINS/libdds_security_auth.so" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:$OUT/ca.pem</IdentityCA>
        <IdentityCertificate>file:$dir/cert.pem</IdentityCertificate>
        <PrivateKey>file:$dir/key.pem</PrivateKey>
      </Authentication>
      <Cryptographic>
        <Library path="$PLUGINS/libdds_security_crypto.so" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
      <AccessControl>
        <Library path="$PLUGINS/libdds_security_ac.so" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:$OUT/ca.pem</PermissionsCA>
        <Governance>file:$OUT/governance.p7s</Governance>
        <Permissions>file:$dir/permissions.p7s</Permissions>
      </AccessControl>
    </Security>
  </Domain>
</CycloneDDS>
XML
}

for role in "${ROLES[@]}"; do
  d="$OUT/$role"
  if valid_a_day "$d/cert.pem" && [ -s "$d/key.pem" ] && [ -s "$d/permissions.p7s" ] &&
    [ -s "$d/cyclonedds.xml" ]; then
    continue
  fi
  make_role "$role"
done
