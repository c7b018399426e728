#!/usr/bin/env bash
# Run a command inside the project's environment: the venv, the colcon install space and the
# loopback DDS defaults. Usage: tools/with_env.sh CMD [ARGS...]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# ROS_DOMAIN_ID: left to the caller; the launcher and the test session reserve a free one.
export PATH="$ROOT/.venv/bin:$PATH" VIRTUAL_ENV="$ROOT/.venv"
# numba's on-disk cache of the compiled plume kernels, shared by every process of the project
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$ROOT/build/numba_cache}"
set +u
# shellcheck disable=SC1091
source "$ROOT/install/setup.bash"
set -u
# the user-facing console scripts (plume-launch, plume-analyze, plume-record): ament_python
# installs them under lib/<package>, which ros2 run finds but the shell does not
export PATH="$ROOT/install/plume_bringup/lib/plume_bringup:$PATH"
cd "$ROOT"
exec "$@"
