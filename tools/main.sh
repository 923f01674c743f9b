#!/usr/bin/env bash
# The README's first command: set up if needed, then run the main job.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/setup.sh"
cd "$root"
exec "$root/.venv/bin/aita" smoke "$@"
