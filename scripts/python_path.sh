#!/usr/bin/env bash
# Makes `import vo` work from any folder, in any new shell, for Debian's
# /usr/bin/python3 (the interpreter the module is built for, which sees
# Debian's numpy, pytest and distributed): a file vo-build.pth in that
# interpreter's first site-packages folder (/usr/local/lib/python3.X/dist-packages)
# names this checkout's build/python. A pyenv or venv python3 earlier on PATH
# does not read that folder; use /usr/bin/python3 (docs/python.md).
# Undo: delete the printed .pth file.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=/usr/bin/python3
[ -x "$PY" ] || PY=$(command -v python3)
PKG="$PWD/build/python"
[ -f "$PKG/vo/__init__.py" ] || { echo "python_path.sh: $PKG/vo is not built (cmake --build build)" >&2; exit 1; }
SITE=$("$PY" -c "import site; print(site.getsitepackages()[0])")
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO mkdir -p "$SITE"
echo "$PKG" | $SUDO tee "$SITE/vo-build.pth" >/dev/null
(cd / && env -u PYTHONPATH "$PY" -c "import vo, numpy; vo.stages()") ||
  { echo "python_path.sh: import vo fails for $PY after writing $SITE/vo-build.pth" >&2; exit 1; }
echo "import vo: $PY reads $SITE/vo-build.pth -> $PKG"
