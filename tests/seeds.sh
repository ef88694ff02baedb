# seeds.sh: the exact mode does not depend on --seed. The seed steers only the
# random occluder choices that shape the lazy trees, so renders with different
# seeds must agree to rounding; a decision that holds for one query but is
# reused for another (a cell whose lines through different points form
# separate pieces) shows up as a difference.
. "$top_srcdir/tests/setup.sh"
. "$top_srcdir/tests/tap.sh"

scene=$top_srcdir/scenes/conference.scn
for seed in 2 3; do
	"$PENUMBRA" -q -t 2 -W 320 -H 180 --seed "$seed" \
		-o "$T/seed$seed.exr" "$scene" 2>"$T/err$seed"
	tap_check "conference, seed $seed, renders" [ $? -eq 0 ]
done
"$PENUMBRA" --compare --threshold 1e-6 "$T/seed2.exr" "$T/seed3.exr" >"$T/rgb"
tap_diag "$(grep -E 'max_abs|over' "$T/rgb" | tr '\n' ' ')"
tap_check "seeds 2 and 3 agree within 1e-6 in RGB" grep -q '^over_threshold: .* (0 pixels' "$T/rgb"
"$PENUMBRA" --compare --channel V --threshold 1e-5 "$T/seed2.exr" "$T/seed3.exr" >"$T/v"
tap_diag "$(grep -E 'max_abs|over' "$T/v" | tr '\n' ' ')"
tap_check "seeds 2 and 3 agree within 1e-5 in V" grep -q '^over_threshold: .* (0 pixels' "$T/v"

tap_done
