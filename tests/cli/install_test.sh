#!/usr/bin/env bash
# make install into a scratch prefix: the installed program runs a shipped
# scene from its installed copy, and finds the connectome tables in its own
# installed data folder (not through the build's path); with the Python
# module, the installed package imports from another folder and checks and
# steps an installed scene.
# Usage: install_test.sh BUILD_DIR CONNECTOME_DIR [PYTHON_INSTALL_DIR PYTHON]
set -u
. "$(dirname "$0")/../check.sh"
build=$1
tables=$2
python_dir=${3:-}
python=${4:-}
prefix=$work

cmake --install "$build" --prefix "$prefix" >/dev/null
check "cmake --install succeeds" "[ $? -eq 0 ]"
check "the installed program prints its version" "'$prefix/bin/lockworm' --version"
check "it checks a shipped scene from its installed copy" \
  "'$prefix/bin/lockworm' check '$prefix/share/lockworm/scenes/seed-crawl.json' >/dev/null"
check "the README is installed" "[ -s '$prefix/share/doc/lockworm/README.md' ]"
if [ -f "$tables/neurons.csv" ]; then
  check "the connectome tables are installed with their README" \
    "cmp -s '$tables/neurons.csv' '$prefix/share/lockworm/connectome/neurons.csv' && [ -s '$prefix/share/lockworm/connectome/README.md' ]"
  env -u LOCKWORM_CONNECTOME_DIR "$prefix/bin/lockworm" check --explain \
    "$prefix/share/lockworm/scenes/connectome.json" >"$prefix/explain" 2>&1
  check "the installed program finds them in its installed data folder" \
    "grep -qF 'share/lockworm/connectome (installed data folder)' '$prefix/explain'"
else
  echo "skip: connectome tables not found in $tables (set LOCKWORM_CONNECTOME_DIR): their install is not checked"
fi
if [ -n "$python_dir" ]; then
  check "the Python package is installed in PREFIX/$python_dir" "[ -f '$prefix/$python_dir/lockworm/__init__.py' ]"
  mkdir -p "$work/elsewhere"
  (cd "$work/elsewhere" && PYTHONPATH="$prefix/$python_dir" "$python" -c "
import lockworm
assert lockworm.__file__.startswith('$prefix/'), lockworm.__file__
print(lockworm.check('$prefix/share/lockworm/scenes/crawl-neural.json'))
sim = lockworm.Simulation('$prefix/share/lockworm/scenes/crawl-neural.json', backend='hls').step(5)
assert sim.neural_steps == 5 and sim.body_positions().shape[1] == 3
") >"$work/python.out" 2>&1
  check "the installed Python package imports from another folder and steps a scene" \
    "grep -q '^ok (' '$work/python.out' || { cat '$work/python.out'; false; }"
fi
exit $fail
