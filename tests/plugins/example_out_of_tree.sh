#!/usr/bin/env bash
# Installs the packlab build into a temporary prefix, builds plugins/examples/hello_protocol
# against it exactly as a third party would (find_package(packlab) via CMAKE_PREFIX_PATH), and
# checks that the installed packlab lists the plugin and runs a scene with its protocol.
# Then builds plugins/examples/hello_metric the same way and runs it through `packlab analyze`.
# Usage: example_out_of_tree.sh BUILD_DIR EXAMPLE_SOURCE_DIR [METRIC_EXAMPLE_SOURCE_DIR]
set -euo pipefail
build=$1
example=$2
metric_example=${3:-}
work=$(mktemp -d "${TMPDIR:-/tmp}/packlab_example.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
fail() { echo "example_out_of_tree: FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "install"; }
for f in bin/packlab lib/libpacklab_core.so include/packlab/plugin.hpp include/packlab/plugin_abi.h \
         include/packlab/protocol.hpp lib/cmake/packlab/packlabConfig.cmake \
         lib/cmake/packlab/packlabConfigVersion.cmake lib/cmake/packlab/packlabPlugin.cmake; do
  [[ -e $prefix/$f ]] || fail "not installed: $f"
done
[[ -d $prefix/lib/packlab/plugins ]] || fail "no plugin folder lib/packlab/plugins in the install"

# The installed packlab must not depend on the build tree: hide it from the loader's view by
# running from elsewhere with a clean environment (RUNPATH $ORIGIN/../lib finds the library).
unset PACKLAB_PLUGIN_PATH
deps=$(ldd "$prefix/bin/packlab")
grep -qF "$prefix/bin/../lib/libpacklab_core.so" <<<"$deps" \
  || { echo "$deps"; fail "installed packlab does not use the installed libpacklab_core.so"; }
# The installed packlab draws: through the installed rendering module (lib/packlab), which finds
# the installed shim and core one folder up.
module=$prefix/lib/packlab/libpacklab_render_module.so
[[ -f $module ]] || fail "not installed: lib/packlab/libpacklab_render_module.so"
mdeps=$(ldd "$module")
grep -qF "$prefix/lib/packlab/../libpacklab_glx_shim.so" <<<"$mdeps" \
  || { echo "$mdeps"; fail "the installed rendering module does not use the installed GLX shim"; }
printf '1 1 2 0.5\n3 3 2 0.5\n' >"$work/two.xyzr"
env -u DISPLAY "$prefix/bin/packlab" render slice "$work/two.xyzr" --box 4 --width 64 --height 64 -o "$work/two.png" \
  >"$work/render.txt" 2>&1 || { cat "$work/render.txt"; fail "render slice (installed)"; }
[[ $(head -c 8 "$work/two.png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "render slice wrote no PNG"

# Build the example out of tree against the install.
cmake -S "$example" -B "$work/hello" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configure the example"; }
cmake --build "$work/hello" >"$work/build.log" 2>&1 || { cat "$work/build.log"; fail "build the example"; }
plugin=$work/hello/hello.packlab.so
[[ -f $plugin ]] || fail "no $plugin"

# An author who sets no build type still gets an optimised plugin (Release flags), not -O0.
cmake -S "$example" -B "$work/hello_default" -DCMAKE_PREFIX_PATH="$prefix" \
  >"$work/configure_default.log" 2>&1 || { cat "$work/configure_default.log"; fail "configure the example (no build type)"; }
cmake --build "$work/hello_default" --verbose >"$work/build_default.log" 2>&1 \
  || { cat "$work/build_default.log"; fail "build the example (no build type)"; }
grep -E -- '-c .*hello_protocol\.cpp' "$work/build_default.log" | grep -q -- '-O3' \
  || { grep -E -- 'hello_protocol\.cpp' "$work/build_default.log"; fail "no build type: the example was not compiled with -O3"; }

cd "$work"
"$prefix/bin/packlab" --plugin "$plugin" list >"$work/list.txt" 2>&1 || { cat "$work/list.txt"; fail "list"; }
grep -Eq '^  hello +example\.hello 1\.0\.0$' "$work/list.txt" || { cat "$work/list.txt"; fail "hello not listed"; }
# The installed plugin folder is scanned by default: the installed in-tree plugins are listed too.
for so in "$prefix"/lib/packlab/plugins/*.packlab.so; do
  [[ -e $so ]] || continue
  grep -qF "$so" "$work/list.txt" || { cat "$work/list.txt"; fail "installed plugin $so not discovered"; }
done
"$prefix/bin/packlab" --plugin "$plugin" describe protocol hello >"$work/describe.txt" 2>&1 \
  || { cat "$work/describe.txt"; fail "describe"; }
grep -q greeting "$work/describe.txt" || { cat "$work/describe.txt"; fail "describe shows no greeting"; }

cat >"$work/hello.toml" <<'TOML'
[scene]
name = "greetings"
seed = 5

[protocol]
name = "hello"
greeting = "hi there"
TOML
"$prefix/bin/packlab" --plugin "$plugin" run "$work/hello.toml" -o "$work/out" >"$work/run.txt" 2>&1 \
  || { cat "$work/run.txt"; fail "run"; }
[[ -f $work/out/hello.txt ]] || { cat "$work/run.txt"; fail "no hello.txt"; }
grep -q "hi there from scene 'greetings' (seed 5)" "$work/out/hello.txt" || { cat "$work/out/hello.txt"; fail "hello.txt"; }

# Installed beside packlab's own plugins, it is found without --plugin.
cmake --install "$work/hello" --prefix "$prefix" >/dev/null
[[ -f $prefix/lib/packlab/plugins/hello.packlab.so ]] || fail "example plugin not installed into the plugin folder"
"$prefix/bin/packlab" list >"$work/list2.txt" 2>&1 || { cat "$work/list2.txt"; fail "list (installed)"; }
grep -q "$prefix/lib/packlab/plugins/hello.packlab.so" "$work/list2.txt" || { cat "$work/list2.txt"; fail "installed hello not found"; }
if [[ -n $metric_example ]]; then
  cmake -S "$metric_example" -B "$work/hello_metric" -DCMAKE_PREFIX_PATH="$prefix" \
    >"$work/configure_metric.log" 2>&1 || { cat "$work/configure_metric.log"; fail "configure hello_metric"; }
  cmake --build "$work/hello_metric" >"$work/build_metric.log" 2>&1 || { cat "$work/build_metric.log"; fail "build hello_metric"; }
  metric=$work/hello_metric/hello_metric.packlab.so
  # 8 spheres, 4 of radius 1 and 4 of radius 2, in a box of edge 10 (plain columns): r_S is the
  # mean radius of species 0, here all of them, 1.5, so mean_radius is exactly 1 r_S.
  for i in 0 1 2 3 4 5 6 7; do echo "$((1 + i % 2 * 4)) $((1 + i / 2 % 2 * 4)) $((1 + i / 4 * 4)) $((1 + i % 2))"; done >"$work/p.xyzr"
  "$prefix/bin/packlab" --plugin "$metric" analyze "$work/p.xyzr" --box 10 --metric hello_radius \
    --set hello_radius.bins=4 -o "$work/metric_out" >"$work/analyze.txt" 2>&1 || { cat "$work/analyze.txt"; fail "analyze with hello_metric"; }
  grep -q '"mean_radius": {"value": 1,' "$work/metric_out/results.json" || { cat "$work/metric_out/results.json"; fail "mean_radius"; }
  grep -q '"hello_radius": {"plugin": "example.hello_metric", "plugin_version": "1.0.0"' "$work/metric_out/results.json" \
    || { cat "$work/metric_out/results.json"; fail "hello_radius provenance"; }
  grep -q '"parameters": {"bins": 4}' "$work/metric_out/results.json" || { cat "$work/metric_out/results.json"; fail "bins"; }
  [[ $(wc -l <"$work/metric_out/hello_radius_histogram.csv") -eq 5 ]] \
    || { cat "$work/metric_out/hello_radius_histogram.csv"; fail "histogram: a header and 4 bins"; }
fi
echo "example_out_of_tree: OK"
