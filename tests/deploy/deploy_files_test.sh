#!/usr/bin/env bash
# The deployment files parse and say what the deployment relies on:
# deploy/systemd units and the workers' CURVE drop-in (systemd-analyze verify
# when available, and a parser for sections and keys), deploy/k8s manifests (PyYAML: kinds, the master's
# ReadWriteOnce volume claim, restart policies, command lines), and options on
# their command lines that the binaries accept. Needs python3-yaml
# (deploy/install-deps.sh installs it).
source "$(dirname "$0")/../lib.sh"
SRC=${ERCS_SOURCE_DIR:?ERCS_SOURCE_DIR must point at the source tree}
BIN=${ERCS_BIN_DIR:-}

# Debian's python3 has python3-yaml; a python3 earlier in PATH may not
PY=
for p in /usr/bin/python3 "$(command -v python3 || true)"; do
  [ -x "$p" ] && "$p" -c 'import yaml' 2>/dev/null && { PY=$p; break; }
done
[ -n "$PY" ] || fail "python3 cannot import yaml (Debian package python3-yaml); run deploy/install-deps.sh"

TMP=$(mktemp -d /tmp/ercs-deploy.XXXXXX)
trap 'rm -rf "$TMP"' EXIT

if command -v systemd-analyze >/dev/null; then
  # verify checks that ExecStart's binary exists: point it at the build's
  bin=${BIN:-/bin}
  for unit in "$SRC"/deploy/systemd/*.service; do
    sed "s|/usr/local/bin/\(ercs-[a-z]*\)|$bin/\1|" "$unit" >"$TMP/$(basename "$unit")"
  done
  [ -n "$BIN" ] || sed -i 's|^ExecStart=/bin/ercs-[a-z]*|ExecStart=/bin/true|' "$TMP"/*.service
  for unit in ercs-master.service ercs-worker@1.service; do
    out=$(systemd-analyze verify "$TMP/$unit" 2>&1) || fail "systemd-analyze verify $unit: $out"
    # unknown keys and bad values are only warnings: any word on our units fails
    if echo "$out" | grep -q "ercs-"; then fail "systemd-analyze verify $unit: $out"; fi
  done
  # the workers' CURVE drop-in, in the place it is installed (next to the unit)
  mkdir -p "$TMP/curve/ercs-worker@.service.d"
  cp "$TMP/ercs-worker@.service" "$TMP/curve/"
  sed "s|/usr/local/bin/\(ercs-[a-z]*\)|$bin/\1|" "$SRC/deploy/systemd/ercs-worker-curve.conf" \
    >"$TMP/curve/ercs-worker@.service.d/curve.conf"
  [ -n "$BIN" ] || sed -i 's|^ExecStart=/bin/ercs-[a-z]*.*|ExecStart=/bin/true|' "$TMP/curve/ercs-worker@.service.d/curve.conf"
  out=$(systemd-analyze verify "$TMP/curve/ercs-worker@1.service" 2>&1) ||
    fail "systemd-analyze verify ercs-worker@1.service with ercs-worker-curve.conf: $out"
  if echo "$out" | grep -q "ercs-\|curve.conf"; then fail "systemd-analyze verify with ercs-worker-curve.conf: $out"; fi
  echo "systemd-analyze verify: ok"
else
  echo "note: no systemd-analyze; the units are checked by the parser only"
fi

"$PY" "$SRC/tests/deploy/check_deploy_files.py" "$SRC" ${BIN:+"$BIN"} || fail "deployment files have problems (above)"
echo "ok: systemd units and Kubernetes manifests"
