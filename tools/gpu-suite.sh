#!/usr/bin/env bash
# Run the whole test suite (and, with BENCH=1, the GPU benchmarks) on the device machine.
#
# The device machine has Python 3.12 and numpy but no GL loader libraries, no moderngl and no
# glslang or spirv-cross, and reaches no package registry; both travel with the working tree. Once, here:
#
#   printf '/.gl/\n/.whl/\n' >> .git/info/exclude
#   tools/gpu-suite.sh --fetch          # downloads the .debs and wheels into .gl/ and .whl/
#
# Then on the device (the run tool), carry [".gl", ".whl"] and run:
#
#   bash tools/gpu-suite.sh             # the suite (JOBS=6 workers: 399 s on an H200, 2026-12-24)
#   BENCH=1 bash tools/gpu-suite.sh     # plus bench life at 16384^2, ssao, draw, tess, cold
#
# Logs and JSON go to $OUT (or ./gpu-out). Compare figures only within one call.
set -u
if [ "${1:-}" = "--fetch" ]; then
  mkdir -p .gl .whl /tmp/amd64/partial
  o='-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64'
  apt-get $o update -q
  (cd .gl && apt-get $o download libvulkan1 libegl1 libglvnd0 libopengl0 libgl1 libglx0 libgles2 \
    glslang-tools spirv-tools spirv-cross)  # the SPIR-V and Vulkan tests too
  python3 -m pip download --no-deps --only-binary=:all: --python-version 3.12 --implementation cp \
    --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 \
    -d .whl moderngl glcontext trimesh pytest-xdist execnet
  exit 0
fi
OUT="${OUT:-gpu-out}"
mkdir -p "$OUT"
for f in .gl/*.deb; do dpkg -x "$f" /; done
ldconfig
python3 -m pip install -q --no-index --no-deps --no-compile --target /tmp/site .whl/*.whl || exit 1
export PYTHONPATH="/tmp/site:$PWD/src"
export PYTEST_PLUGINS=glslkit.testing.plugin   # no entry points in a --target install
if [ -z "${__EGL_VENDOR_LIBRARY_FILENAMES:-}" ] && [ -f /usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json ] \
   && [ ! -f /usr/share/glvnd/egl_vendor.d/10_nvidia.json ]; then
  export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
fi
export PYTHONUNBUFFERED=1
nvidia-smi -L 2>/dev/null | tee "$OUT/gpu.txt"
python3 -m glslkit info | tee -a "$OUT/gpu.txt" | head -8
start=$(date +%s)
# Workers: 6 by default (the whole suite in 399 s on an H200). 14-15 workers once crawled while
# one test held the GPU with a minutes-long benchmark (since moved off it). JOBS=0: one process.
par=""; [ "${JOBS:-6}" != "0" ] && python3 -c "import xdist" 2>/dev/null && par="-n ${JOBS:-6}"
# pytest-timeout: the device image has it (not fetched: a second copy would register twice)
# A hung test (TEST_TIMEOUT s) dumps every thread's stack and its worker restarts (thread
# method: no interrupt left inside a GL call to poison the tests after it).
each=""; python3 -c "import pytest_timeout" 2>/dev/null && each="--timeout=${TEST_TIMEOUT:-240} --timeout-method=thread"
# TESTS picks files (default: all). SUITE_TIMEOUT (s) interrupts the suite (SIGINT: pytest still
# prints its failures and summary) so $OUT comes back; the log is gzipped (a -v log of the whole
# suite is over what comes back), failures.txt is the short list.
timeout -s INT -k 30 "${SUITE_TIMEOUT:-540}" python3 -m pytest -v -p no:cacheprovider --durations=60 -rfE \
  --tb=short $each $par ${TESTS:-tests examples/tests} > "$OUT/suite.log" 2>&1
echo "suite: $(( $(date +%s) - start )) s" >> "$OUT/suite.log"
grep -E "^(FAILED|ERROR) |^=+ .*(passed|failed).* =+$|^suite: |KeyboardInterrupt !|Timeout \+" "$OUT/suite.log" > "$OUT/failures.txt"
tail -60 "$OUT/failures.txt"
gzip -9f "$OUT/suite.log"
if [ "${BENCH:-0}" = "1" ]; then
  python3 -m glslkit bench life --size "${LIFE_SIZE:-16384}" ${LIFE_ARGS:-} --timeout 0 --json > "$OUT/life.json" \
    && python3 -c "import json,sys; from glslkit.benchmarks import life; print('\n'.join(life.table(json.load(open(sys.argv[1])))))" "$OUT/life.json" | tee "$OUT/life.txt"
  for b in ssao particles debug draw tess cold ${BENCHES:-}; do
    python3 -m glslkit bench "$b" --timeout 0 | tee "$OUT/$b.txt"
  done
fi
