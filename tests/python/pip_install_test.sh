#!/usr/bin/env bash
# The Python package as pip builds and installs it, offline, with Debian's interpreter, on a copy of
# the source tree (the files git tracks, as they are in the work tree) in a fresh folder:
#   - python3 -m build --wheel --no-isolation makes one wheel, named with CMakeLists.txt's version,
#     holding the module, the package's .py files and the models (knuckle/models/pinch.yaml and the
#     finger.xml it names);
#   - pip install --no-build-isolation --no-index into a venv made with --system-site-packages
#     (Debian's numpy) builds in the copy's tree, as pip does since 21.3, so it reuses the CMake
#     build the wheel left: no object is compiled again;
#   - from a folder outside the tree the venv's python imports the venv's knuckle, and the pinch of
#     knuckle.models_dir() is planned and reached, and a registered environment (its scenario in the
#     venv) is made and stepped;
#   - pip uninstall removes it: import knuckle fails in the venv, no knuckle file is left there;
#   - nothing of setuptools', build's or pip's is written into the source tree the test started from.
# Each stage is named on stderr with its time; a failed stage shows its output's tail.
#   tests/python/pip_install_test.sh SOURCE_DIR   (ctest: Python.pip_install)
set -euo pipefail
src=$(cd "$1" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/knuckle-pip-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
tmp=$(cd "$tmp" && pwd -P)  # resolved, so paths Python reports compare as text
cd "$tmp"
python=/usr/bin/python3  # Debian's: apt's numpy, setuptools, wheel, build (a pyenv python3 has none)
copy=$tmp/src
venv=$tmp/venv
started=$SECONDS

# The test is about the wheel and the venv alone: no PYTHONPATH (build/python, say), and pip reads
# no configuration (a user's find-links or index would change what it finds).
unset PYTHONPATH
while IFS= read -r v; do unset "$v"; done < <(compgen -e | grep '^PIP_' || true)
export PIP_CONFIG_FILE=/dev/null PIP_DISABLE_PIP_VERSION_CHECK=1

say() { echo "pip_install_test: $*" >&2; }
fail() {
  say "FAILED: $*"
  exit 1
}
# Runs a stage with its output in a log (kept in $log for a later look); on failure names the stage,
# the command and shows the log's tail.
stages=0
stage() {
  local what=$1 status=0 t0=$SECONDS
  shift
  log=$tmp/stage-$((++stages)).log
  say "$what"
  "$@" >"$log" 2>&1 || status=$?
  if ((status != 0)); then
    say "FAILED: $what (exit status $status): $*"
    tail -n 40 "$log" >&2
    exit 1
  fi
  say "  done in $((SECONDS - t0)) s"
}

# What setuptools, build and pip would leave in a tree they build in: present beforehand or not,
# they must be the same afterwards in the source tree.
written_by_packaging() {
  (cd "$src" && ls -d build-wheel dist ./*.egg-info python/*.egg-info python/knuckle/*.egg-info \
                      build/lib.* build/temp.* build/bdist.* 2>/dev/null) || true
}
before=$(written_by_packaging)

# The copy: the files git tracks (deleted ones left out), or without git everything but build*/
# folders and .git.
copy_tracked() {
  git -C "$src" ls-files -z |
    (cd "$src" && while IFS= read -r -d '' f; do
      if [ -e "$f" ] || [ -L "$f" ]; then printf '%s\0' "$f"; fi
    done) |
    tar -C "$src" --null -T - -cf - | tar -C "$copy" -xf -
}
copy_all() {
  local excludes=(--exclude=./.git) d
  for d in "$src"/build*/; do
    [ -d "$d" ] && excludes+=("--exclude=./$(basename "$d")")
  done
  tar -C "$src" --anchored "${excludes[@]}" -cf - . | tar -C "$copy" -xf -
}
mkdir "$copy"
if command -v git >/dev/null && [ "$(git -C "$src" rev-parse --show-toplevel 2>/dev/null)" = "$src" ]; then
  stage "copying the files git tracks in $src to $copy" copy_tracked
else
  stage "copying $src (not a git work tree; without build*/ and .git) to $copy" copy_all
fi

# The wheel. Its version is CMakeLists.txt's project(VERSION).
version=$(sed -n 's/^project(knuckle VERSION \([0-9.]*\).*/\1/p' "$copy/CMakeLists.txt")
[ -n "$version" ] || fail "no project(knuckle VERSION x.y) in $copy/CMakeLists.txt"
stage "python3 -m build --wheel --no-isolation in the copy (CMake builds the module: minutes)" \
  env -C "$copy" "$python" -m build --wheel --no-isolation --outdir "$tmp/dist"
wheels=("$tmp"/dist/*.whl)
if ((${#wheels[@]} != 1)) || [ ! -f "${wheels[0]}" ]; then
  fail "not one wheel in $tmp/dist: ${wheels[*]}"
fi
wheel=${wheels[0]}
case $(basename "$wheel") in
  "knuckle-$version-"*) ;;
  *) fail "the wheel $(basename "$wheel") is not named with CMakeLists.txt's version $version" ;;
esac
names=$("$python" -c 'import sys, zipfile; print("\n".join(zipfile.ZipFile(sys.argv[1]).namelist()))' "$wheel")
for f in knuckle/__init__.py knuckle/_paths.py knuckle/models/pinch.yaml knuckle/models/finger.xml; do
  grep -qxF "$f" <<<"$names" || fail "the wheel has no $f; it has: $(tr '\n' ' ' <<<"$names")"
done
grep -qx 'knuckle/_knuckle[^/]*\.so' <<<"$names" || fail "the wheel has no knuckle/_knuckle*.so; it has: $(tr '\n' ' ' <<<"$names")"
say "  $(basename "$wheel"): $(wc -l <<<"$names") files, $(($(stat -c %s "$wheel") / 1024)) KiB"

# The sdist (plain `python3 -m build` makes it, then the wheel from it): it must carry what the
# module's CMake build reads (MANIFEST.in).
stage "python3 -m build --sdist --no-isolation in the copy" \
  env -C "$copy" "$python" -m build --sdist --no-isolation --outdir "$tmp/sdist"
sdists=("$tmp"/sdist/*.tar.gz)
[ -f "${sdists[0]}" ] || fail "no sdist in $tmp/sdist"
in_sdist=$(tar -tzf "${sdists[0]}" | sed 's|^[^/]*/||')
for f in CMakeLists.txt setup.py pyproject.toml cmake/knuckle.pc.in include/knuckle/episodes/env.h \
         src/episodes/env.cc src/python/bindings.cc tools/knuckle.cc python/knuckle/__init__.py models/pinch.yaml; do
  grep -qxF "$f" <<<"$in_sdist" || fail "the sdist has no $f (MANIFEST.in)"
done

# The CMake build the wheel left in setuptools' build_temp, which pip's build must reuse.
cmake_builds=("$copy"/build-wheel/temp.*/CMakeCache.txt)
[ -f "${cmake_builds[0]}" ] || fail "no CMake build in $copy/build-wheel/temp.*/"
cmake_build=$(dirname "${cmake_builds[0]}")
objects=$(find "$cmake_build" -name '*.o' | wc -l)
((objects > 0)) || fail "no object files in $cmake_build"

stage "python3 -m venv --system-site-packages $venv" "$python" -m venv --system-site-packages "$venv"
touch "$tmp/before-pip-install"
stage "pip install --no-build-isolation --no-index the copy into the venv (in-tree: the same CMake build)" \
  env -C "$tmp" "$venv/bin/pip" install -v --no-cache-dir --no-build-isolation --no-index "$copy"
grep -qF "setup.py: CMake build: " "$log" || fail "pip's build ran no CMake build (pip install -v's output: $log)"
grep -qF -- "--build $cmake_build " "$log" || fail "pip's CMake build was not in $cmake_build"
recompiled=$(find "$cmake_build" -name '*.o' -newer "$tmp/before-pip-install")
[ -z "$recompiled" ] || fail "pip's build compiled again (not incremental): $(tr '\n' ' ' <<<"$recompiled")"
say "  incremental: none of the $objects objects compiled again"

# From outside the tree: the venv's package, its models, a plan that reaches the pinch.
stage "importing knuckle in the venv from $tmp and planning models_dir()/pinch.yaml" \
  env -C "$tmp" "$venv/bin/python" -c '
import sys
import knuckle
venv = sys.argv[1]
assert knuckle.__file__.startswith(venv + "/"), f"knuckle is {knuckle.__file__}, not in the venv"
models = knuckle.models_dir()
assert str(models).startswith(venv + "/"), f"models_dir() is {models}, not in the venv"
s = knuckle.load_scenario(models / "pinch.yaml", {"planner.iterations": 100})
r = knuckle.plan(s)
assert r.reached, f"the pinch was not reached: {r.status}"
env = knuckle.make("knuckle/FingerWrapMujoco-v0")
assert env.spec.kwargs["scenario"].startswith(venv + "/"), env.spec.kwargs["scenario"]
obs, info = env.reset(seed=1)
obs, reward, terminated, truncated, info = env.step(knuckle.Planner(env.scenario, world="mujoco").act(obs, info))
assert info["step"] == 1 and info["action_applied"]
print(knuckle.__file__, r.status)' "$venv"

stage "pip uninstall -y knuckle" env -C "$tmp" "$venv/bin/pip" uninstall -y knuckle
if where=$(env -C "$tmp" "$venv/bin/python" -c 'import knuckle; print(knuckle.__file__)' 2>/dev/null); then
  fail "after pip uninstall, import knuckle still works in the venv: $where"
fi
left=$(find "$venv" -iname '*knuckle*')
[ -z "$left" ] || fail "pip uninstall left in the venv: $(tr '\n' ' ' <<<"$left")"

after=$(written_by_packaging)
[ "$after" = "$before" ] || fail "the source tree $src was written to: now $(tr '\n' ' ' <<<"$after"), before: $(tr '\n' ' ' <<<"$before")"
say "the wheel, pip install into a venv (incremental), import and plan, uninstall: all work ($((SECONDS - started)) s)"
