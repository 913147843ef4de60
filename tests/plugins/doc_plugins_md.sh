#!/usr/bin/env bash
# docs/plugins.md's code, built and run as the page says: installs the packlab build into a
# temporary prefix, takes the page's marked code blocks out (tests/plugins/doc_blocks.py: every
# block is a file to build, a quote checked against the source, or marked as not code), and in
# each example's folder runs its `sh` block with bash, `packlab` being the installed one. The only
# edits are the page's placeholders: /path/to/packlab/prefix becomes the prefix, PACKING a packing
# file. Then checks that the output names the plugins and holds their results.
# Usage: doc_plugins_md.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/packlab_docsnip.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
fail() { echo "doc_plugins_md: FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "install"; }
python3 "$src/tests/plugins/doc_blocks.py" "$src/docs/plugins.md" "$src" "$work/doc" >"$work/blocks.txt" \
  || fail "docs/plugins.md's code blocks (above)"
for f in my_thing/my_thing.cpp my_thing/CMakeLists.txt my_thing/commands.sh \
         my_pores/my_pores.cpp my_pores/CMakeLists.txt my_pores/commands.sh; do
  [[ -f $work/doc/$f ]] || { cat "$work/blocks.txt"; fail "docs/plugins.md has no block for $f"; }
done

# A real VEM packing (1000 structural spheres at Phi_S = 0.40), the one the golden tests use.
packing=$src/tests/metrics/golden/vem1000.packing
unset PACKLAB_PLUGIN_PATH
export PATH=$prefix/bin:$PATH
run_commands() {  # run_commands DIR: the page's sh block, in DIR, placeholders filled in
  local dir=$1
  sed -e "s|/path/to/packlab/prefix|$prefix|g" -e "s|PACKING|$packing|g" "$dir/commands.sh" >"$dir/run.sh"
  (cd "$dir" && env -u DISPLAY bash -euo pipefail run.sh) >"$dir/out.txt" 2>&1 \
    || { cat "$dir/run.sh" "$dir/out.txt"; fail "docs/plugins.md's commands in $(basename "$dir")"; }
}

# The short version: a protocol.
d=$work/doc/my_thing
run_commands "$d"
[[ $(command -v packlab) == "$prefix/bin/packlab" ]] || fail "the installed packlab is not the one on PATH"
grep -Eq '^  my_thing +org\.example\.my_thing 1\.0\.0$' "$d/out.txt" || { cat "$d/out.txt"; fail "list does not name my_thing"; }
grep -Eq "^  org\.example\.my_thing 1\.0\.0 +build/my_thing\.packlab\.so$" "$d/out.txt" || { cat "$d/out.txt"; fail "list does not name the plugin's file"; }
grep -Eq '^ *steps .*how many steps' "$d/out.txt" || { cat "$d/out.txt"; fail "describe protocol my_thing shows no 'steps'"; }
# The page: "A scene then runs it with [protocol] name = "my_thing"" and "--set protocol.steps=500".
printf '[scene]\nname = "doc"\n\n[protocol]\nname = "my_thing"\n' >"$d/scene.toml"
(cd "$d" && packlab --plugin build/my_thing.packlab.so run scene.toml -o run --set protocol.steps=500) >"$d/run.txt" 2>&1 \
  || { cat "$d/run.txt"; fail "a scene with [protocol] name = \"my_thing\""; }
grep -qx 'protocol.steps=500' "$d/run/overrides.txt" || { cat "$d/run/overrides.txt"; fail "the --set value was not taken"; }
# The schema refuses what it should, naming the key: steps has min = 1.
if (cd "$d" && packlab --plugin build/my_thing.packlab.so run scene.toml -o run0 --set protocol.steps=0) >"$d/run0.txt" 2>&1; then
  fail "steps = 0 accepted"
fi
grep -q steps "$d/run0.txt" || { cat "$d/run0.txt"; fail "steps = 0 refused without naming steps"; }

# The metric example: describe, analyze, render plot.
d=$work/doc/my_pores
run_commands "$d"
grep -Eq '^ *samples ' "$d/out.txt" || { cat "$d/out.txt"; fail "describe metric my_pores shows no 'samples'"; }
grep -q '"my_pores": {"plugin": "org.example.my_pores", "plugin_version": "1.0.0"' "$d/out/results.json" \
  || { cat "$d/out/results.json"; fail "results.json has no my_pores provenance"; }
[[ $(wc -l <"$d/out/my_pores_curve.csv") -eq 51 ]] || { cat "$d/out/my_pores_curve.csv"; fail "curve: a header and 50 rows"; }
[[ $(head -c 8 "$d/curve.png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "render plot wrote no PNG"
# my_pores measures pore_size's quantity (P(r_P > r) and its erfc fit) on the same packing, so its
# width a must agree with pore_size's with its defaults (0.6065 r_S; the golden results give
# 0.6063 +- 0.0014 at 2e5 samples) within the Monte Carlo noise of the doc's 2e4 samples (about
# 0.0045 r_S, pore_size's error scaled by sqrt(10)) and the grids' difference: 0.03 r_S, 5 % of a.
# Measured when written: 0.6097.
packlab analyze "$packing" --metric pore_size -o "$work/pore_size" >"$work/pore_size.txt" 2>&1 \
  || { cat "$work/pore_size.txt"; fail "analyze pore_size"; }
python3 - "$d/out/results.json" "$work/pore_size/results.json" <<'PY' || fail "my_pores' a against pore_size's"
import json, sys
mine = json.load(open(sys.argv[1]))["my_pores"]
ref = json.load(open(sys.argv[2]))["pore_size"]
a, a_ref = mine["a"]["value"], ref["a"]["value"]
fit = mine["fits"]["erfc"] if isinstance(mine["fits"], dict) else mine["fits"][0]
print(f"my_pores a = {a:.4f} r_S, pore_size a = {a_ref:.4f} r_S, fit {json.dumps(fit)[:200]}")
if not abs(a - a_ref) < 0.03:
    sys.exit(f"my_pores a = {a} r_S, pore_size a = {a_ref} r_S: they differ by more than 0.03")
PY
echo "doc_plugins_md: OK"
