#!/usr/bin/env bash
# Makes `import form` work from any folder without installing: writes a form.pth file (the
# path of BUILD/python, where the build puts the package) into the site-packages of Debian's
# python3 and, when it is another interpreter, of the python3 first on PATH. An interpreter
# of Debian's Python version that lacks NumPy also gets Debian's dist-packages appended
# (lowest priority), as the bindings use Debian's python3-numpy.
# Usage: python/link_package.sh [BUILD_DIR]   (default: ./build beside this folder)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "${1:-$here/../build}" && pwd)"
pkg="$build/python"
if [ ! -f "$pkg/form/__init__.py" ]; then
  echo "link_package: $pkg/form is not built (build with -DFORM_BUILD_PYTHON=ON first)" >&2
  exit 1
fi
debian_version=""
[ -x /usr/bin/python3 ] && debian_version=$(/usr/bin/python3 -c 'import sys; print("%d.%d" % sys.version_info[:2])')
seen=""
for py in /usr/bin/python3 "$(command -v python3 || true)"; do
  [ -n "$py" ] && [ -x "$py" ] || continue
  real=$(readlink -f "$("$py" -c 'import sys; print(sys.executable)')")
  case " $seen " in *" $real "*) continue ;; esac
  seen="$seen $real"
  # First writable site-packages folder (the user one when the system ones are not writable).
  dir=$("$py" -c '
import os, site
for d in site.getsitepackages() + [site.getusersitepackages()]:
    try:
        os.makedirs(d, exist_ok=True)
    except OSError:
        continue
    if os.access(d, os.W_OK):
        print(d)
        break
')
  if [ -z "$dir" ]; then
    echo "link_package: no writable site-packages for $py; use PYTHONPATH=$pkg" >&2
    continue
  fi
  lines="$pkg"
  version=$("$py" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
  if [ "$real" != "$(readlink -f /usr/bin/python3 2>/dev/null)" ] && [ "$version" = "$debian_version" ] &&
     ! "$py" -c 'import numpy' 2>/dev/null && [ -d /usr/lib/python3/dist-packages/numpy ]; then
    lines="$lines"$'\n'"/usr/lib/python3/dist-packages"
  fi
  printf '%s\n' "$lines" > "$dir/form.pth"
  echo "link_package: $dir/form.pth -> $pkg ($py)"
done
