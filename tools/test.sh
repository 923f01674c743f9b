#!/usr/bin/env bash
# The README's second command: set up if needed, check the code (ruff, mypy), then run the
# whole test suite. Arguments go to pytest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/setup.sh"
cd "$root"
echo "[test] ruff check" >&2
"$root/.venv/bin/ruff" check --quiet .
echo "[test] mypy (aita_allocators aita_sim aita_nest aita_tools)" >&2
"$root/.venv/bin/mypy" --no-error-summary -p aita_allocators -p aita_sim -p aita_nest -p aita_tools
exec "$root/.venv/bin/python" -m pytest "$@"
