#!/usr/bin/env bash
# What some tests drive beyond the GL driver: Chromium (the live page, through Playwright),
# Xvfb and xdotool (the native window), glslang-tools (check --reference, compile --spirv),
# spirv-cross (Vulkan GLSL back to GL GLSL),
# libatomic1 (Playwright's node).
# Installed with apt-get when root (or passwordless sudo); never fatal: without them those
# tests are skipped and say why.
set -u
need=()
command -v chromium >/dev/null || command -v chromium-browser >/dev/null || command -v google-chrome >/dev/null || need+=(chromium)
command -v Xvfb >/dev/null || need+=(xvfb)
command -v xdotool >/dev/null || need+=(xdotool)
command -v glslangValidator >/dev/null || need+=(glslang-tools)
command -v spirv-cross >/dev/null || need+=(spirv-cross)
# Playwright's bundled node needs libatomic.so.1, which a bare Debian root does not have
{ ldconfig -p 2>/dev/null | grep -q 'libatomic\.so\.1' || [ -e /usr/lib/x86_64-linux-gnu/libatomic.so.1 ]; } || need+=(libatomic1)
if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
echo "some tests use: ${need[*]}"
export DEBIAN_FRONTEND=noninteractive
if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
  { apt-get install -y -q --no-install-recommends "${need[@]}" || { apt-get update -q && apt-get install -y -q --no-install-recommends "${need[@]}"; }; } >/dev/null \
    || echo "could not install ${need[*]}: those tests will be skipped" >&2
elif command -v sudo >/dev/null && command -v apt-get >/dev/null && sudo -n true 2>/dev/null; then
  sudo -E apt-get install -y -q --no-install-recommends "${need[@]}" >/dev/null \
    || echo "could not install ${need[*]}: those tests will be skipped" >&2
else
  echo "to run them: sudo apt-get install -y ${need[*]} (skipped until then)" >&2
fi
exit 0
