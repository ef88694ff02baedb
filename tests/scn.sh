# scn.sh: golden tests of the scene language. Each tests/scn/ok/NAME.scn is
# parsed with "penumbra --check" and its summary compared with NAME.out; each
# tests/scn/err/NAME.scn must fail with the exit code on the first line of
# NAME.err ("exit N") and the messages of the rest of it, exactly; each pair
# tests/scn/same/NAME.scn and NAME.ref.scn must render to the same bytes. A NAME.args
# file holds more arguments (such as "-I ../inc"). The tests run from their
# directory with relative names, so that the messages are the same anywhere.
# SCNCHECK, when set, replaces "$PENUMBRA --check" (for example with a debugger).
. "$top_srcdir/tests/setup.sh"
. "$top_srcdir/tests/tap.sh"

dir=$top_srcdir/tests/scn
check=${SCNCHECK:-"$PENUMBRA --check"}

# args NAME: the extra arguments of case NAME.
args() { if [ -f "$1.args" ]; then cat "$1.args"; fi; }

cd "$dir/ok" || exit 1
for scn in *.scn; do
	name=${scn%.scn}
	# shellcheck disable=SC2046
	$check $(args "$name") "$scn" >"$T/out" 2>"$T/err"
	rc=$?
	if [ "$rc" -ne 0 ]; then
		tap_diag "$name: exit $rc: $(head -5 "$T/err")"
		tap_result 1 "ok/$name parses"
	elif ! diff -u "$name.out" "$T/out" >"$T/diff"; then
		tap_diag "$(head -40 "$T/diff")"
		tap_result 1 "ok/$name summary"
	elif ! { if [ -f "$name.stderr" ]; then cat "$name.stderr"; fi; } | diff -u - "$T/err" >"$T/diff"; then
		tap_diag "$(head -40 "$T/diff")"
		tap_result 1 "ok/$name messages"
	else
		tap_result 0 "ok/$name summary"
	fi
done

cd "$dir/err" || exit 1
for scn in *.scn; do
	name=${scn%.scn}
	want=$(sed -n '1s/^exit //p' "$name.err")
	sed 1d "$name.err" >"$T/want"
	# shellcheck disable=SC2046
	$check $(args "$name") "$scn" >"$T/out" 2>"$T/err"
	rc=$?
	if [ "$rc" != "$want" ]; then
		tap_diag "$name: exit $rc, want $want: $(head -5 "$T/err")"
		tap_result 1 "err/$name exit code"
	elif ! diff -u "$T/want" "$T/err" >"$T/diff"; then
		tap_diag "$(head -40 "$T/diff")"
		tap_result 1 "err/$name messages"
	else
		tap_result 0 "err/$name messages"
	fi
done

# Pairs that render alike: each same/NAME.scn and same/NAME.ref.scn (the
# same scene written another way, such as without macros) give the same bytes,
# both rendered with the arguments of NAME.args.
cd "$dir/same" || exit 1
for ref in *.ref.scn; do
	name=${ref%.ref.scn}
	# shellcheck disable=SC2046
	if ! "$PENUMBRA" -q $(args "$name") -W 48 -H 32 -o "$T/$name.png" "$name.scn" >"$T/err" 2>&1 ||
		! "$PENUMBRA" -q $(args "$name") -W 48 -H 32 -o "$T/$name.ref.png" "$ref" >>"$T/err" 2>&1; then
		tap_diag "$name: $(head -5 "$T/err")"
		tap_result 1 "same/$name renders"
	else
		tap_check "same/$name renders as same/$name.ref" cmp -s "$T/$name.png" "$T/$name.ref.png"
	fi
done

# The example of penumbra-scn(5) parses.
sed -n '/^\.SH EXAMPLES/,/^\.SH SEE ALSO/p' "$top_srcdir/man/penumbra-scn.5" |
	sed -n '/^\.RS/,/^\.RE/p' | sed '/^\.R[SE]/d; s/\\-/-/g' >"$T/example.scn"
# shellcheck disable=SC2086
$check -I "$top_srcdir/scenes/include" "$T/example.scn" >"$T/out" 2>"$T/err"
tap_check "the example of penumbra-scn(5) parses" [ $? -eq 0 ]
tap_check "the example has its 4 objects and 1 light" grep -q '^objects: 4' "$T/out"
tap_check "and its area light" grep -q 'light 1: area at <0, 4, 0>' "$T/out"

# Generated cases, too big or too many files to keep: their messages are in
# tests/scn/gen/NAME.err like the others; they run in the temporary directory.
cd "$T" || exit 1
mkdir gen && cd gen || exit 1
# deep: 70 files, each including the next: more than 64 levels.
i=0
while [ "$i" -lt 70 ]; do
	printf '#include "d%02d.inc"\n' $((i + 1)) >"d$(printf %02d "$i").inc"
	i=$((i + 1))
done
printf 'sphere { 0, 1 }\n' >d70.inc
printf '#include "d00.inc"\n' >deep.scn
# braces: 100000 nested unions; parens: 20000 nested parentheses.
awk 'BEGIN { for (i = 0; i < 100000; i++) printf "union {\n"; for (i = 0; i < 100000; i++) printf "}\n" }' >braces.scn
awk 'BEGIN { printf "#declare A = "; for (i = 0; i < 20000; i++) printf "("; printf "1"; for (i = 0; i < 20000; i++) printf ")"; printf ";\n" }' >parens.scn
for name in deep braces parens; do
	want=$(sed -n '1s/^exit //p' "$dir/gen/$name.err")
	sed 1d "$dir/gen/$name.err" >"$T/want"
	$check "$name.scn" >"$T/out" 2>"$T/err"
	rc=$?
	if [ "$rc" != "$want" ]; then
		tap_diag "$name: exit $rc, want $want: $(head -5 "$T/err")"
		tap_result 1 "gen/$name exit code"
	elif ! diff -u "$T/want" "$T/err" >"$T/diff"; then
		tap_diag "$(head -40 "$T/diff")"
		tap_result 1 "gen/$name messages"
	else
		tap_result 0 "gen/$name messages"
	fi
done

tap_done
