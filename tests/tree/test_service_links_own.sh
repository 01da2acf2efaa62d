#!/usr/bin/env bash
# Each service's program links its own service and the runtime, not every service: cfsim-<role>
# defines <role>_service and no other role's (services/runtime/CMakeLists.txt, "Adding a block"
# in docs/architecture.md). CFSIM_BIN: the programs; CFSIM_SERVICE_ROLES: the registry's roles,
# comma-separated.
set -u
[ -n "${CFSIM_SERVICE_ROLES:-}" ] || { echo "CFSIM_SERVICE_ROLES is empty"; exit 1; }
IFS=',' read -r -a roles <<<"$CFSIM_SERVICE_ROLES"
bad=0
for role in "${roles[@]}"; do
  prog="$CFSIM_BIN/cfsim-$role"
  if ! syms=$(nm --defined-only "$prog"); then
    echo "cfsim-$role: nm failed on $prog"
    bad=1
    continue
  fi
  defined=$(awk '$3 ~ /_service$/ {print $3}' <<<"$syms")
  for other in "${roles[@]}"; do
    if [ "$other" = "$role" ]; then
      grep -qx "${role}_service" <<<"$defined" || { echo "cfsim-$role lacks ${role}_service"; bad=1; }
    elif grep -qx "${other}_service" <<<"$defined"; then
      echo "cfsim-$role links the service '$other' too (${other}_service)"
      bad=1
    fi
  done
done
[ "$bad" -eq 0 ] && echo "each of ${#roles[@]} service programs links its own service only"
exit "$bad"
