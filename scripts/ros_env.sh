# shellcheck shell=bash
# Source me to use the project's Python ROS 2 environment (made by scripts/setup_ros_env.sh):
#
#   source scripts/ros_env.sh            # exports AHC_VENV and AHC_ROS_PYTHON
#   "$AHC_ROS_PYTHON" -m pytest tests/python
#   ahc_ros_test_env                     # random ROS_DOMAIN_ID in 100..200, loopback discovery
#
# With AHC_ROS_SETUP=1 it runs setup_ros_env.sh first (quick when the venv is current).
# Returns non-zero (does not exit the caller's shell) when the venv is missing or broken.

_ahc_ros_env_main() {
    local here repo
    here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
    repo="$(cd "$here/.." && pwd)"
    export AHC_VENV="${AHC_VENV:-$repo/.venv}"
    if [[ "${AHC_ROS_SETUP:-0}" == 1 ]]; then
        bash "$here/setup_ros_env.sh" || return 1
    fi
    if [[ ! -x "$AHC_VENV/bin/python" || ! -f "$AHC_VENV/.ahc_setup_stamp" ]]; then
        echo "ros_env: no ROS 2 venv at $AHC_VENV: run 'bash scripts/setup_ros_env.sh'" >&2
        return 1
    fi
    export AHC_ROS_PYTHON="$AHC_VENV/bin/python"
}

# Environment for a test run that must not meet other ROS sessions on this machine.
ahc_ros_test_env() {
    export ROS_DOMAIN_ID="${AHC_ROS_DOMAIN_ID:-$((100 + RANDOM % 101))}"
    export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
    unset ROS_STATIC_PEERS ROS_LOCALHOST_ONLY
}

_ahc_ros_env_main
