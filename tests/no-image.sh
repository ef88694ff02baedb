# no-image.sh: a no_image object is not seen by the camera (its pixels show
# what is behind it, at the same depth as without it) but casts its shadows;
# with no_shadow too, it is as if it were not there, in both modes.
. "$top_srcdir/tests/setup.sh"
. "$top_srcdir/tests/tap.sh"

with=$top_srcdir/tests/data/no-image.scn
grep -v '// hidden' "$with" >"$T/without.scn"
sed '/\/\/ hidden/s/no_image/no_image no_shadow/; s/^\(#declare Post.*\) no_image/\1 no_image no_shadow/' "$with" >"$T/gone.scn"
for mode in exact stochastic; do
	for name in with without gone; do
		scn=$T/$name.scn
		[ "$name" = with ] && scn=$with
		"$PENUMBRA" -q -t 2 -m "$mode" -s 16 -W 160 -H 90 -o "$T/$name.exr" "$scn" 2>"$T/err"
		tap_check "$mode: the scene ($name) renders" [ $? -eq 0 ]
	done
	"$PENUMBRA" --compare --channel Z --threshold 1e-9 "$T/with.exr" "$T/without.exr" >"$T/z"
	tap_check "$mode: the camera sees through them (the same depth)" grep -q '^over_threshold: .* (0 pixels' "$T/z"
	over=$("$PENUMBRA" --compare --channel V "$T/with.exr" "$T/without.exr" | sed -n 's/^over_threshold: .*(\([0-9]*\) pixels.*/\1/p')
	tap_diag "$mode: their shadows change V at ${over:-?} pixels"
	tap_check "$mode: they cast shadows" [ "${over:-0}" -gt 500 ]
	"$PENUMBRA" --compare --threshold 1e-9 "$T/gone.exr" "$T/without.exr" >"$T/gone"
	tap_check "$mode: with no_shadow too they change nothing" grep -q '^over_threshold: .* (0 pixels' "$T/gone"
done

tap_done
