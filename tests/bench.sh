# bench.sh: the benchmark itself works: bench/run --quick renders its scenes,
# and its report and data hold sane numbers (no time is asserted).
. "$top_srcdir/tests/setup.sh"
. "$top_srcdir/tests/tap.sh"

BENCHTOOL=${BENCHTOOL:-$top_builddir/bench/benchtool}
export PENUMBRA BENCHTOOL
out=$T/out
work=$T/work

# Exit status 3: a scene was left out because a render ran past the quick
# mode's time limit; its checks are skipped (tests assert no times).
sh "$top_srcdir/bench/run" --quick --keep --out "$out" --work "$work" >"$T/log" 2>&1
st=$?
[ "$st" -eq 0 ] || tail -n 20 "$T/log" | sed 's/^/# /'
tap_result "$([ "$st" -eq 0 ] || [ "$st" -eq 3 ]; echo $?)" "bench/run --quick succeeds (exit $st)"

# stopped SCENE: true when bench/run left SCENE out after its time limit.
stopped() {
	grep -q "^bench/run: $1: .*stopped after" "$T/log"
}
tap_check "it writes report.md" [ -s "$out/report.md" ]
tap_check "the report names the CPU and the commit" grep -q '^- CPU: .*logical processors' "$out/report.md"
tap_check "the report has the exact-mode table" grep -q '^| default | [1-9][0-9]* | 1 |' "$out/report.md"

# col SCENE MODE ESTIMATOR SAMPLES COLUMN: a column of summary.tsv.
col() {
	awk -F'\t' -v s="$1" -v m="$2" -v e="$3" -v n="$4" -v c="$5" \
		'$1 == s && $2 == m && $3 == e && $4 == n { print $c; exit }' "$out/summary.tsv" 2>/dev/null
}

# holds AWK-CONDITION: true when the condition on the variables given holds.
holds() {
	cond=$1
	shift
	awk "$@" "BEGIN { exit !($cond) }"
}

for m in "unshadowed - 0" "exact - 0" "stochastic area 32" "stochastic area 256" "stochastic ratio 32" \
	"stochastic ratio 256"; do
	set -- $m
	tap_check "default rendered: $m" [ -n "$(col default "$1" "$2" "$3" 10)" ]
done

tris=$(col default exact - 0 6)
tap_check "default has triangles and one light" holds 't > 100 && l == 1' -v t="${tris:-0}" -v l="$(col default exact - 0 7)"
tap_check "exact mode reports a visibility tree" holds 'b > 0' -v b="$(col default exact - 0 13)"
tap_check "the unshadowed mode builds no tree" holds 'b == 0' -v b="$(col default unshadowed - 0 13)"
pixels=$((320 * 180))
rays=$(col default stochastic area 32 16)
tap_check "32 samples cast at most 32 shadow rays per pixel, and some" \
	holds 'r > 0 && r <= 32 * p' -v r="${rays:-0}" -v p="$pixels"
tap_check "256 samples cast 8 times the rays of 32, within 2 %" \
	holds 'r32 > 0 && r256 > 0.98 * 8 * r32 && r256 < 1.02 * 8 * r32' -v r32="${rays:-0}" \
	-v r256="$(col default stochastic area 256 16)"

a32=$(col default stochastic area 32 17) a256=$(col default stochastic area 256 17)
r32=$(col default stochastic ratio 32 17) r256=$(col default stochastic ratio 256 17)
tap_diag "RMSE against exact: area $a32 (32), $a256 (256); ratio $r32 (32), $r256 (256)"
tap_check "RMSE of area falls from 32 to 256 samples by at least 2" holds 'b > 0 && a >= 2 * b' -v a="${a32:-0}" -v b="${a256:-0}"
tap_check "RMSE of ratio falls from 32 to 256 samples by at least 2" holds 'b > 0 && a >= 2 * b' -v a="${r32:-0}" -v b="${r256:-0}"
tap_check "PSNR agrees with RMSE" holds 'p > 0 && (p - (-20 * log(r) / log(10)))^2 < 0.01' \
	-v r="${a32:-1}" -v p="$(col default stochastic area 32 18)"

# The quality-bar search: a power of two whose render is under the bar, and
# the next lower power of two (when rendered) over it.
for e in area ratio; do
	line=$(awk -F'\t' -v e="$e" '$1 == "default" && $2 == e' "$out/bar.tsv" 2>/dev/null)
	set -- $line
	if [ "${8:-}" = yes ]; then
		tap_check "default $e reaches the bar at a power of two ($5)" holds 'n >= 1 && 2 ^ int(log(n) / log(2) + 0.5) == n' -v n="$5"
		tap_check "default $e at $5 samples is under the bar" holds 'r < b' -v r="$7" -v b="$4"
		lower=$(col default stochastic "$e" $(($5 / 2)) 17)
		if [ -n "$lower" ]; then tap_check "default $e at $(($5 / 2)) samples is over the bar" holds 'r >= b' -v r="$lower" -v b="$4"
		else tap_skip "default $e below $5 samples" "not rendered"; fi
	elif [ "${8:-}" = predicted ]; then
		most=$(awk -F'\t' -v e="$e" '$1 == "default" && $2 == "stochastic" && $3 == e && $4 > m { m = $4 } END { print m + 0 }' "$out/summary.tsv")
		tap_check "default $e: the predicted count ($5) is above every rendered one ($most)" holds 'n > m' -v n="$5" -v m="$most"
	else
		tap_result 1 "default $e has a quality-bar result"
	fi
done

# The mean lit value: real counts from the exact image.
set -- $("$BENCHTOOL" litmean "$work/default/exact.exr" 2>/dev/null)
tap_check "benchtool litmean: lit <= hit <= pixels, some penumbra" \
	holds 'm > 0 && l > 0 && l <= h && h <= n && p > 0 && n == px' -v m="${2:-0}" -v l="${4:-0}" -v h="${6:-0}" \
	-v p="${8:-0}" -v n="${10:-0}" -v px="$pixels"

# The sweeps: the same room under 1 and 4 lights, one light of two sizes.
tap_check "lights-04 has four lights" holds 'l == 4' -v l="$(col lights-04 exact - 0 7)"
tap_check "lights-01 and lights-04 have the same triangles" \
	holds 'a == b && a > 0' -v a="$(col lights-01 exact - 0 6)" -v b="$(col lights-04 exact - 0 6)"
tap_check "four lights cast more shadow rays than one, at most 32 per pixel and light" \
	holds 'a > 0 && b > a && b <= 4 * 32 * p' -v a="$(col lights-01 stochastic area 32 16)" \
	-v b="$(col lights-04 stochastic area 32 16)" -v p="$pixels"
size050=$(col lightsize-050 exact - 0 10) size200=$(col lightsize-200 exact - 0 10)
tap_result "$([ -n "$size050" ] && [ -n "$size200" ]; echo $?)" "lightsize-050 and -200 rendered"

# Meshes: a scene is measured, or skipped with a message naming the fix.
if [ -f "$top_srcdir/models/armadillo.off" ]; then
	if stopped armadillo; then
		tap_skip "armadillo measured" "$(grep 'armadillo: .*stopped after' "$T/log" | head -n 1)"
	else
		tap_check "armadillo measured (52000 triangles and the floor)" holds 't > 52000' -v t="$(col armadillo exact - 0 6)"
	fi
else
	tap_check "armadillo skipped with a message" grep -q 'armadillo: skipped.*fetch-models' "$T/log"
fi

# Plots, when gnuplot is there.
if command -v gnuplot >/dev/null 2>&1; then
	for p in time-per-mode rmse-time sweep-lights sweep-size crops-default scenes; do
		tap_check "plot $p.png is a PNG" sh -c "head -c 8 '$out/$p.png' | od -An -c | grep -q 'P   N   G'"
		tap_check "the report shows $p.png" grep -q "($p.png)" "$out/report.md"
	done
else
	tap_skip "plots" "gnuplot is not installed"
fi

tap_done
