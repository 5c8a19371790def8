#!/usr/bin/env bash
# Installs what the conformance suite needs on a Debian bookworm machine, as root:
# Mesa's software OpenGL (llvmpipe) reachable headless through EGL (surfaceless
# platform) or OSMesa, and the pinned Python packages of requirements.txt
# (NumPy, PyOpenGL, and Mitsuba 3 with Dr.Jit: a 63 MB wheel, no build).
#
# Idempotent and quiet: when everything is already there it asks no registry and
# returns in well under a second. PYTHON selects the interpreter (default python3,
# which must be >= 3.11 for tomllib).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
python="${PYTHON:-python3}"

# Debian packages: EGL + the Mesa EGL vendor (surfaceless platform), the GL
# dispatch library, the DRI drivers (swrast = llvmpipe) and OSMesa (fallback).
packages=(libegl1 libegl-mesa0 libopengl0 libgl1 libgl1-mesa-dri libosmesa6)
missing=()
for package in "${packages[@]}"; do
    status="$(dpkg-query -W -f='${Status}' "$package" 2>/dev/null || true)"
    [[ "$status" == "install ok installed" ]] || missing+=("$package")
done
if ((${#missing[@]})); then
    echo "conformance/install.sh: apt-get install ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    log="$(mktemp)"
    if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
        cat "$log" >&2
        rm -f "$log"
        exit 1
    fi
    rm -f "$log"
fi

# Python packages, pinned. Checked by importing metadata, so a second run makes
# no network request.
if ! "$python" - "$here/requirements.txt" <<'PY'
import sys
from importlib import metadata

if sys.version_info < (3, 11):
    sys.exit(f"conformance/install.sh: Python >= 3.11 needed (tomllib), {sys.executable} is {sys.version.split()[0]}")
for line in open(sys.argv[1]):
    line = line.split("#", 1)[0].strip()
    if not line:
        continue
    name, version = line.split("==")
    try:
        if metadata.version(name) != version:
            sys.exit(1)
    except metadata.PackageNotFoundError:
        sys.exit(1)
PY
then
    # A fresh Debian has python3 without pip.
    if ! "$python" -m pip --version >/dev/null 2>&1; then
        echo "conformance/install.sh: apt-get install python3-pip (no pip for $python)"
        export DEBIAN_FRONTEND=noninteractive
        log="$(mktemp)"
        if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends python3-pip; } >"$log" 2>&1; then
            cat "$log" >&2
            rm -f "$log"
            exit 1
        fi
        rm -f "$log"
    fi
    echo "conformance/install.sh: pip install -r requirements.txt"
    pip_flags=(--quiet --disable-pip-version-check --no-input --root-user-action=ignore)
    # Debian's own python3 refuses system-wide installs (PEP 668); this script
    # is for throwaway test machines run as root, so it overrides that there.
    if "$python" -c 'import sys, sysconfig, os; sys.exit(not os.path.exists(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED")))'; then
        pip_flags+=(--break-system-packages)
    fi
    "$python" -m pip install "${pip_flags[@]}" -r "$here/requirements.txt"
fi
