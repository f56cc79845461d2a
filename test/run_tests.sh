#!/usr/bin/env bash
# Run the whole test suite. DDS stays on this machine: a private network namespace
# (unshare -rn, loopback only) when the kernel allows it, LOCALHOST discovery always.
set -u
cd "$(dirname "$0")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-$(( (RANDOM % 100) + 100 ))}
export ROS_LOG_DIR=${ROS_LOG_DIR:-$(mktemp -d)}
export MPLBACKEND=Agg
PY=.venv/bin/python
cmd=("$PY" -m pytest test -q -p no:cacheprovider "$@")
if unshare -rn true 2>/dev/null; then
  exec unshare -rn bash -c 'ip link set lo up 2>/dev/null; exec "$@"' _ "${cmd[@]}"
fi
echo "run_tests.sh: unshare refused; running with LOCALHOST discovery only" >&2
exec "${cmd[@]}"
