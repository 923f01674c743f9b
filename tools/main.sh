#!/usr/bin/env bash
# The README's first command: set up if needed, then run the main job: experiment 1 (configs/default.yaml,
# 40 robots, DAITA, p_noise 0.3) as a ROS 2 node set, recorded, summarised and drawn. Options go to `aita run`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/setup.sh"
cd "$root"
exec "$root/.venv/bin/aita" run "$@"
