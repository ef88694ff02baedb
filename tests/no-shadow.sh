# no-shadow.sh: a no_shadow object blocks no light in the exact mode, also
# where the lazy tree leaves a fragment to one segment test through the BVH
# (the segment test must ask only for shadow-casting triangles).
. "$top_srcdir/tests/setup.sh"
. "$top_srcdir/tests/tap.sh"

with=$top_srcdir/tests/data/no-shadow.scn
grep -v no_shadow "$with" >"$T/without.scn"
"$PENUMBRA" -q -t 2 -W 320 -H 180 -o "$T/with.exr" "$with" 2>"$T/err1"
tap_check "the scene with the no_shadow slab renders" [ $? -eq 0 ]
"$PENUMBRA" -q -t 2 -W 320 -H 180 -o "$T/without.exr" "$T/without.scn" 2>"$T/err2"
tap_check "the scene without it renders" [ $? -eq 0 ]
"$PENUMBRA" --stats -q -t 1 -W 320 -H 180 -o "$T/stats.exr" "$with" 2>"$T/stats"
tests=$(sed -n 's/.* left to \([0-9]*\) segment tests.*/\1/p' "$T/stats")
tap_diag "segment tests: ${tests:-?}"
tap_check "the render makes segment tests" [ "${tests:-0}" -gt 1000 ]
"$PENUMBRA" --compare --channel V --threshold 1e-9 "$T/with.exr" "$T/without.exr" >"$T/v"
tap_diag "$(grep -E 'max_abs|over' "$T/v" | tr '\n' ' ')"
tap_check "the slab changes no V" grep -q '^over_threshold: .* (0 pixels' "$T/v"
"$PENUMBRA" --compare --threshold 1e-9 "$T/with.exr" "$T/without.exr" >"$T/rgb"
tap_check "... and no colour" grep -q '^over_threshold: .* (0 pixels' "$T/rgb"

tap_done
