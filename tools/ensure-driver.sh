#!/usr/bin/env bash
# Make sure Python's venv and an EGL + Mesa OpenGL driver are present; install them when root.
set -eu
need=()
python3 -c 'import venv, ensurepip' 2>/dev/null || need+=(python3-venv)
ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1 ' || need+=(libegl1)
ldconfig -p 2>/dev/null | grep -q 'libGL.so.1 ' || need+=(libgl1)
ldconfig -p 2>/dev/null | grep -q 'libEGL_mesa.so.0 ' || need+=(libegl-mesa0)
compgen -G '/usr/lib/*/dri/swrast_dri.so' >/dev/null || compgen -G '/usr/lib/dri/swrast_dri.so' >/dev/null || need+=(libgl1-mesa-dri)
if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
echo "glslkit needs: ${need[*]}"
if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q && apt-get install -y -q --no-install-recommends "${need[@]}"
elif command -v sudo >/dev/null && command -v apt-get >/dev/null && sudo -n true 2>/dev/null; then
  sudo apt-get update -q && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${need[@]}"
else
  echo "Install them, then run make again:" >&2
  echo "  sudo apt-get install -y ${need[*]}" >&2
  exit 1
fi
