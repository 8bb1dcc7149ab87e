#!/bin/sh
# install_test.sh BUILD SOURCE WORK VERSION (see CMakeLists.txt beside this file).
set -eu
build=$1 src=$2 work=$3 version=$4
fail() { echo "install test: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" >"$work/install.log" || fail "cmake --install failed (see $work/install.log)"

# What the install puts where (the prefix layout of README "Install").
libdir=$(cd "$prefix" && ls -d lib*/ lib/*/ 2>/dev/null | while read -r d; do [ -f "$prefix/$d/libfluidize_core.a" ] && echo "$d"; done | head -n1)
[ -n "$libdir" ] || fail "no libfluidize_core.a under $prefix/lib*"
for f in bin/fluidize include/fluidize/core/version.hpp include/fluidize/analytic/band.hpp \
         "${libdir}cmake/fluidize/fluidizeConfig.cmake" "${libdir}cmake/fluidize/fluidizeTargets.cmake" \
         share/fluidize/tools/plot/analytic_plot.py share/doc/fluidize/LICENSE share/doc/fluidize/CHANGELOG.md; do
  [ -f "$prefix/$f" ] || fail "$prefix/$f was not installed"
done
grep -q "GNU GENERAL PUBLIC LICENSE" "$prefix/share/doc/fluidize/LICENSE" || fail "LICENSE is not the GPL text"

# The installed CLI reports the project's version.
v=$("$prefix/bin/fluidize" --version)
[ "$v" = "fluidize $version" ] || fail "installed fluidize --version says '$v', expected 'fluidize $version'"

# Figure scripts relative to the installed binary: replace the installed analytic_plot.py by one
# that records its arguments, move the prefix (relocatable), run a verb with a figure.
moved="$work/moved"
mv "$prefix" "$moved"
cat >"$moved/share/fluidize/tools/plot/analytic_plot.py" <<PY
import sys
open("$work/plot_called", "w").write(" ".join(sys.argv[1:]) + "\n")
PY
"$moved/bin/fluidize" analytic diagram --count 3 --out "$work/diagram" --quiet >/dev/null \
  || fail "installed fluidize analytic diagram failed"
[ -f "$work/plot_called" ] || fail "the installed CLI did not run share/fluidize/tools/plot/analytic_plot.py beside it"
grep -q '"fluidize_version": "'"$version"'"' "$work/diagram/diagram.json" || fail "diagram.json has no fluidize_version $version"
mv "$moved" "$prefix"

# A consumer project: find_package(fluidize), link fluidize::analytic and fluidize::coupling.
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$work/consumer.log" 2>&1 || { cat "$work/consumer.log" >&2; fail "consumer configure failed"; }
cmake --build "$work/consumer" >>"$work/consumer.log" 2>&1 || { cat "$work/consumer.log" >&2; fail "consumer build failed"; }
out=$("$work/consumer/consumer")
echo "$out"
echo "$out" | grep -q "^fluidize $version " || fail "consumer printed '$out'"
# The Python module, when the build has one: importable from the installed folder, same version.
if ls "$build"/python/fluidize*.so >/dev/null 2>&1; then
  so=$(find "$prefix" -name 'fluidize*.so' | head -n1)
  [ -n "$so" ] || fail "the Python module was built but not installed"
  pv=$(cd "$work" && PYTHONPATH=$(dirname "$so") /usr/bin/python3 -c "import fluidize; print(fluidize.__version__, fluidize.__file__)")
  case "$pv" in "$version $prefix"/*) ;; *) fail "installed module reports '$pv'" ;; esac
  echo "python module: $pv"
fi
echo "install test: ok"
