#!/usr/bin/env bash
# Sets up a fresh machine for the rig, idempotently: system packages, the multicast route on
# loopback, a virtual environment in .venv with the project installed (editable, with test tools).
# Sourced or run by scripts/rig and scripts/test; safe to run again at any time.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo/.venv"
python="${PYTHON:-python3}"
# libusb: open3d's import needs it; the JDK: `ait spy` and its tests compile the message types;
# iproute2: the multicast route below.
system_packages=(libusb-1.0-0 openjdk-17-jdk-headless iproute2)

as_root() {
    if [ "$(id -u)" -eq 0 ]; then "$@"
    elif command -v sudo >/dev/null; then sudo "$@"
    else echo "setup: need root for: $*" >&2; return 1
    fi
}

missing=()
for package in "${system_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ "${#missing[@]}" -gt 0 ]; then
    echo "setup: installing ${missing[*]}"
    as_root apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

"$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))' || {
    echo "setup: Python >= 3.11 is needed, $("$python" --version) found (set PYTHON=...)" >&2; exit 1; }
[ -x "$venv/bin/python" ] || "$python" -m venv "$venv"

# Reinstall only when the project's dependencies or packages changed. numba's compiled caches
# name the module each function was compiled in, so a reinstall (packages may have moved) drops them.
stamp="$venv/.ait-installed"
digest="$(sha256sum < "$repo/pyproject.toml" | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$digest" ]; then
    echo "setup: installing the project into $venv"
    "$venv/bin/python" -m pip install -q --upgrade pip
    "$venv/bin/python" -m pip install -q -e "$repo[dev]"
    find "$repo/ait" "$repo/services" -path '*/__pycache__/*.nb[ic]' -delete
    echo "$digest" > "$stamp"
fi

# LCM's udpm transport needs multicast: probe it, and on a host without a route for it (a bare
# container, CI) carry it on loopback.
if ! "$venv/bin/ait" rig check >/dev/null 2>&1; then
    if [ "$(id -u)" -eq 0 ]; then
        echo "setup: UDP multicast does not work here; adding the route on loopback"
        ip link set lo multicast on
        ip route replace 224.0.0.0/4 dev lo
    fi
    "$venv/bin/ait" rig check
fi
