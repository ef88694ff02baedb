# cli.sh: the penumbra command: every option, every exit code, outputs, determinism.
. "$top_srcdir/tests/setup.sh"
. "$top_srcdir/tests/tap.sh"

scene=$T/box.scn
cat > "$scene" <<'SCN'
camera { location <0, 3, -6> look_at <0, 0.5, 0> angle 45 }
light_source { <0, 4, 0> color rgb 8 area_light <1, 0, 0>, <0, 0, 1>, 4, 4 }
plane { y, 0 pigment { color rgb 0.8 } finish { diffuse 1 ambient 0 } }
box { <-0.5, 0, -0.5>, <0.5, 1, 0.5> pigment { color rgb <0.8, 0.3, 0.2> } }
SCN

# run EXPECTED-STATUS DESCRIPTION ARGS...: runs penumbra and checks its exit status.
run() {
	want=$1 desc=$2
	shift 2
	"$PENUMBRA" "$@" >"$T/out" 2>"$T/err"
	got=$?
	[ "$got" -eq "$want" ] || tap_diag "$desc: exit $got, want $want: $(head -3 "$T/err")"
	tap_result $([ "$got" -eq "$want" ]; echo $?) "$desc (exit $want)"
}

# The options of --help and of the man page are the same set.
"$PENUMBRA" --help | grep -o -- '--[a-z][a-z-]*' | sort -u >"$T/help-opts"
sed -n 's/\\-/-/g; s/^\.\(TP\|B\|BR\|BI\|IP\) *//p' "$top_srcdir/man/penumbra.1" |
	grep -o -- '--[a-z][a-z-]*' | sort -u >"$T/man-opts"
if diff "$T/help-opts" "$T/man-opts" >"$T/opt-diff"; then tap_result 0 "--help and penumbra.1 list the same options"
else tap_diag "$(cat "$T/opt-diff")"; tap_result 1 "--help and penumbra.1 list the same options"; fi
tap_check "--help lists at least 20 options" [ "$(wc -l <"$T/help-opts")" -ge 20 ]

run 0 "--version" --version
tap_check "--version prints the version" grep -q '^penumbra [0-9]' "$T/out"
run 0 "-h" -h
run 0 "--check parses" --check "$scene"
tap_check "--check counts the triangles" grep -q 'triangles' "$T/out"

# Usage errors.
run 2 "no scene" -o "$T/x.png"
run 2 "unknown option" --frobnicate "$scene"
run 2 "option without its value" "$scene" -W
run 2 "width not a number" -W abc "$scene"
run 2 "width zero" -W 0 "$scene"
# Numbers are strict: the whole argument, in decimal, without blanks.
run 2 "width with a leading space" -W ' 16' "$scene"
tap_check "the message names --width and the value" grep -q "^penumbra: --width: ' 16' is not a whole number in 1\.\.2147483647$" "$T/err"
run 2 "height with a trailing space" -H '16 ' "$scene"
run 2 "width in hexadecimal" -W 0x10 "$scene"
run 2 "samples with a leading space" -s ' 4' "$scene"
run 2 "seed with a leading space" --seed ' 7' "$scene"
run 2 "pov-samples with a leading space" --pov-samples ' 4' "$scene"
run 2 "exposure with a leading space" --exposure ' 1' "$scene"
tap_check "the message names --exposure" grep -q "^penumbra: --exposure: ' 1' is not a number in -64\.\.64$" "$T/err"
run 2 "exposure in hexadecimal" --exposure 0x1p1 "$scene"
run 2 "exposure with a bare exponent" --exposure 1e "$scene"
run 2 "threshold with a leading space" --compare --threshold ' 1' "$scene"
tap_check "the message names --threshold" grep -q "^penumbra: --threshold: ' 1' is not a non-negative number$" "$T/err"
run 2 "trace-pixel with a space after the comma" --trace-pixel '1, 2' --trace-queries "$T/q.txt" "$scene"
tap_check "the message names --trace-pixel" grep -q "^penumbra: --trace-pixel: '1, 2' is not X,Y" "$T/err"
run 2 "trace-pixel with a third number" --trace-pixel 1,2,3 --trace-queries "$T/q.txt" "$scene"
run 0 "exposure written .5" --check --exposure .5 "$scene"
run 0 "exposure written -2.5e-1" --check --exposure -2.5e-1 "$scene"
run 2 "image of 10^6 x 10^6" -W 1000000 -H 1000000 "$scene"
run 2 "unknown mode" -m magic "$scene"
run 2 "unknown estimator" --estimator best "$scene"
run 2 "unknown light model" --light-model sun "$scene"
run 2 "unknown output format" -o "$T/x.tga" "$scene"
run 2 "two scenes" "$scene" "$scene"
run 2 "negative samples" -s -3 "$scene"
run 2 "exposure not finite" --exposure nan "$scene"
run 2 "aa out of range" --aa 0 "$scene"
# Ranges are checked before the scene is read: with --check too, and ahead of its errors.
printf 'sphere { 0, Undeclared }\n' >"$T/undeclared.scn"
run 2 "aa above 16, scene with an error" --aa 17 "$T/undeclared.scn"
tap_check "the message names --aa and its range" grep -q '^penumbra: --aa 17 is outside 1\.\.16$' "$T/err"
run 2 "aa above 16 with --check" --check --aa 17 "$scene"
run 2 "tile above 4096 with --check" --check --tile 5000 "$scene"
tap_check "the message names the tile size and its range" grep -q '^penumbra: tile size 5000 is outside 1\.\.4096$' "$T/err"
run 6 "more primary samples than 2^28, before the scene is read" --aa 16 -W 32768 -H 4096 "$T/undeclared.scn"
tap_check "no file left by usage errors" test ! -e "$T/x.png" -a ! -e "$T/x.tga"

# An output that names the scene file is refused before anything is written.
cp "$scene" "$T/keep.scn"
run 2 "--export-pov onto the scene file" --export-pov "$T/keep.scn" "$T/keep.scn"
tap_check "the message names the option and the file" grep -q "^penumbra: --export-pov: '.*keep.scn' is the scene file$" "$T/err"
run 2 "--stats-json onto the scene file by another name" -W 8 -H 8 --stats-json "$T/./keep.scn" "$T/keep.scn"
run 2 "--trace-queries onto the scene file" -W 8 -H 8 --trace-pixel 1,1 --trace-queries "$T/keep.scn" "$T/keep.scn"
tap_check "and the scene is left as it was" cmp -s "$scene" "$T/keep.scn"
# A scene named *.png would be its own default output (its base name with .png, here).
cp "$scene" "$T/keep.png"
(cd "$T" && "$PENUMBRA" -W 8 -H 8 keep.png) >"$T/out" 2>"$T/err"
tap_check "a scene named keep.png without -o is refused (exit 2)" [ $? -eq 2 ]
tap_check "the message names the default output" grep -q "^penumbra: the default output 'keep.png' is the scene file: name another with -o$" "$T/err"
tap_check "and that scene is left as it was" cmp -s "$scene" "$T/keep.png"
run 0 "a scene named keep.png renders with -o" -W 8 -H 8 -o "$T/keep-out.png" "$T/keep.png"

# Input and scene errors.
run 4 "missing scene file" "$T/nope.scn"
printf 'camera { location <0,1,-3> look_at <0,0,0> }\nbox { <0,0,0>, <1,1> }\n' >"$T/bad.scn"
run 3 "scene with an error" -o "$T/bad.png" "$T/bad.scn"
tap_check "scene errors name file:line:col" grep -q "bad.scn:2:" "$T/err"
tap_check "no output after a scene error" [ ! -e "$T/bad.png" ]

# Output errors.
run 5 "unwritable output directory" -W 32 -H 18 -o "$T/no/such/dir/x.png" "$scene"
tap_check "output error names the path" grep -q "no/such/dir" "$T/err"

# Renders in every format and mode.
for m in exact stochastic unshadowed; do
	run 0 "render $m" -W 64 -H 36 -m $m -o "$T/$m.png" -o "$T/$m.exr" -o "$T/$m.pfm" "$scene"
	tap_check "$m wrote PNG, EXR and PFM" test -s "$T/$m.png" -a -s "$T/$m.exr" -a -s "$T/$m.pfm"
done
run 0 "--light-model povray" -W 32 -H 18 --light-model povray -o "$T/pov.png" "$scene"
run 0 "--half" -W 32 -H 18 --half -o "$T/half.exr" "$scene"
run 0 "--exposure, --aa, --tile, --seed, -s, --estimator" -W 32 -H 18 --exposure 1 --aa 2 --tile 8 --seed 7 \
	-m stochastic -s 8 --estimator ratio -o "$T/opts.png" "$scene"
run 0 "--stats" -W 32 -H 18 --stats -o "$T/s.png" "$scene"
tap_check "--stats prints phase times" grep -q 'time: parse' "$T/err"
run 0 "--stats-json" -W 32 -H 18 --stats-json "$T/s.json" -o "$T/s.png" "$scene"
tap_check "--stats-json writes JSON" grep -q '"time_total"' "$T/s.json"
run 0 "-q" -W 32 -H 18 -q -o "$T/q.png" "$scene"
tap_check "-q prints nothing" [ ! -s "$T/err" ]
run 0 "--progress" -W 32 -H 18 --progress -o "$T/p.png" "$scene"
tap_check "--progress draws a bar" grep -q '100%' "$T/err"
run 0 "--no-progress" -W 32 -H 18 --no-progress -o "$T/p.png" "$scene"
tap_check "--no-progress draws none" [ ! -s "$T/err" ]
mkdir -p "$T/inc" && echo 'box { <-1,0,-1>, <1,0.1,1> }' >"$T/inc/part.inc"
printf '#include "part.inc"\ncamera { location <0,2,-4> look_at <0,0,0> }\nlight_source { <0,3,0> color rgb 1 }\n' >"$T/inc.scn"
run 0 "-I" -W 16 -H 9 -I "$T/inc" -o "$T/inc.png" "$T/inc.scn"
printf 'camera { location <0,1,-3> look_at <0,0,0> right x*image_width/image_height }\nbox { -1, 1 }\n' >"$T/iw.scn"
run 0 "image_width and image_height" --check -W 640 -H 480 "$T/iw.scn"
tap_check "image_width/image_height follow -W and -H" grep -q 'right <1.33333, 0, 0>' "$T/out"
run 0 "colors.inc from the library without -I" --check "$top_srcdir/tests/cli-colors.scn"
mkdir -p "$T/envinc" && echo '#declare Grey = rgb 0.5;' >"$T/envinc/grey.inc"
printf '#include "grey.inc"\nbox { -1, 1 pigment { color Grey } }\n' >"$T/env.scn"
PENUMBRA_INCLUDE="$T/nothing:$T/envinc" "$PENUMBRA" --check "$T/env.scn" >/dev/null 2>"$T/err"
tap_result $? "PENUMBRA_INCLUDE is searched"
(cd "$T" && "$PENUMBRA" -W 16 -H 9 box.scn >/dev/null 2>&1)
tap_check "default output is SCENE.png" [ -s "$T/box.png" ]

# Options the run does not use are warnings, not errors: scripts pass them whatever the mode.
warned() { [ "$(cat "$T/err")" = "penumbra: warning: $1" ]; }
run 0 "-s in exact mode" -W 8 -H 8 --no-progress -s 8 -o "$T/w.png" "$scene"
tap_check "-s in exact mode: a warning naming --samples and the mode" \
	warned "--samples applies only to --mode stochastic; ignored in exact mode"
tap_check "-s in exact mode: the image is written" [ -s "$T/w.png" ]
run 0 "--estimator in unshadowed mode" -W 8 -H 8 --no-progress -m unshadowed --estimator ratio -o "$T/w.png" "$scene"
tap_check "--estimator in unshadowed mode: a warning" \
	warned "--estimator applies only to --mode stochastic; ignored in unshadowed mode"
run 0 "--pov-samples without --export-pov" -W 8 -H 8 --no-progress --pov-samples 4 -o "$T/w.png" "$scene"
tap_check "--pov-samples without --export-pov: a warning" warned "--pov-samples applies only to --export-pov; ignored"
run 0 "--half with PNG output" -W 8 -H 8 --no-progress --half -o "$T/w.png" "$scene"
tap_check "--half with only PNG output: a warning" warned "--half applies only to EXR output; ignored"
run 0 "--exposure with EXR output" -W 8 -H 8 --no-progress --exposure 1 -o "$T/w.exr" "$scene"
tap_check "--exposure with only EXR output: a warning" \
	warned "--exposure applies only to 8-bit PNG output; ignored"
run 0 "--half and --exposure where they apply" -W 8 -H 8 --no-progress --half --exposure -1 -o "$T/w.EXR" \
	-o "$T/w.png" "$scene"
tap_check "--half and --exposure with EXR and PNG outputs: no warning" [ ! -s "$T/err" ]
run 0 "--trace-queries in stochastic mode" -W 8 -H 8 --no-progress -m stochastic --trace-pixel 1,1 \
	--trace-queries "$T/q.txt" -o "$T/w.png" "$scene"
tap_check "--trace-queries in stochastic mode: a warning" \
	warned "--trace-queries follows the trees of --mode exact; in stochastic mode $T/q.txt holds no query"
run 0 "-s in stochastic mode" -W 8 -H 8 --no-progress -m stochastic -s 8 --estimator area -o "$T/w.png" "$scene"
tap_check "-s and --estimator in stochastic mode: no warning" [ ! -s "$T/err" ]
run 0 "-s with --check" --check -s 8 "$scene"
tap_check "-s with --check, which renders nothing: no warning" [ ! -s "$T/err" ]
run 0 "-q -s in exact mode" -W 8 -H 8 -q -s 8 -o "$T/w.png" "$scene"
tap_check "-q silences the warning" [ ! -s "$T/err" ]

# --trace-queries: the trees of one pixel, one line per query.
run 2 "--trace-queries without --trace-pixel" -W 64 -H 36 --trace-queries "$T/trace.txt" "$scene"
run 2 "--trace-pixel outside the image" -W 64 -H 36 --trace-pixel 64,0 --trace-queries "$T/trace.txt" "$scene"
grown=0 wellformed=1
for px in 8,30 16,30 24,30 32,30 40,30 48,30 56,30 16,24 32,24 48,24 24,18 40,18; do
	"$PENUMBRA" -W 64 -H 36 -t 2 --trace-pixel "$px" --trace-queries "$T/trace.txt" -o "$T/trace.png" "$scene" 2>/dev/null ||
		wellformed=0
	awk '!/^#/ && NF != 7 { bad = 1 } END { exit bad }' "$T/trace.txt" || wellformed=0
	awk '!/^#/ && $4 > 3 { n++ } END { exit !(n > 1) }' "$T/trace.txt" && grown=$((grown + 1))
done
tap_check "--trace-queries writes 7 fields per query" [ "$wellformed" -eq 1 ]
tap_check "--trace-queries shows grown trees under some pixels ($grown of 12)" [ "$grown" -ge 1 ]

# The same bytes for every thread count.
for m in exact stochastic; do
	"$PENUMBRA" -W 96 -H 54 -m $m -t 1 -o "$T/t1.exr" -o "$T/t1.png" "$scene" 2>/dev/null
	"$PENUMBRA" -W 96 -H 54 -m $m -t 2 --tile 8 -o "$T/t2.exr" -o "$T/t2.png" "$scene" 2>/dev/null
	tap_check "$m: -t1 and -t2 give identical EXR" cmp -s "$T/t1.exr" "$T/t2.exr"
	tap_check "$m: -t1 and -t2 give identical PNG" cmp -s "$T/t1.png" "$T/t2.png"
done

# --compare: an image against itself, against another, sizes that differ.
run 0 "--compare an image with itself" --compare "$T/t1.exr" "$T/t1.exr"
tap_check "--compare of equal images gives RMSE 0" grep -q '^rmse: 0$' "$T/out"
run 0 "--compare exact with unshadowed, --diff-png, --channel V, --threshold" --compare --channel V \
	--threshold 0.05 --diff-png "$T/diff.png" "$T/exact.exr" "$T/unshadowed.exr"
tap_check "--compare finds the shadow in V" awk '/^rmse:/ { exit !($2 > 0.01) }' "$T/out"
tap_check "--diff-png wrote the heat map" [ -s "$T/diff.png" ]
printf 'camera { location <0,0,-1> look_at <0,0,0> }\nbackground { color rgb 1 }\nlight_source { <0,3,0> color rgb 1 }\n' >"$T/white.scn"
"$PENUMBRA" -W 64 -H 36 -o "$T/white.png" "$T/white.scn" 2>/dev/null
run 0 "--compare with --mask" --compare --mask "$T/white.png" "$T/exact.png" "$T/stochastic.png"
tap_check "--compare with an all-white mask compares every pixel" grep -q '^pixels: 2304$' "$T/out"
run 4 "--compare images of different sizes" --compare "$T/t1.exr" "$T/exact.exr"
run 4 "--compare a missing image" --compare "$T/t1.exr" "$T/none.exr"
run 2 "--compare with one image" --compare "$T/t1.exr"
run 2 "--compare with -o, which would write nothing" --compare -o "$T/d.png" "$T/t1.exr" "$T/t1.exr"
tap_check "the message points to --diff-png" grep -q '^penumbra: --output does nothing with --compare (a heat map is --diff-png FILE)$' "$T/err"
run 2 "--threshold without --compare" --threshold 0.5 -W 8 -H 8 -o "$T/x.png" "$scene"
tap_check "the message names --threshold" grep -q '^penumbra: --threshold works only with --compare$' "$T/err"
run 2 "--mask without --compare" --mask "$T/white.png" -W 8 -H 8 -o "$T/x.png" "$scene"
tap_check "no image after a usage error" [ ! -e "$T/x.png" ]
run 2 "--diff-png of no known format, before comparing" --compare --diff-png "$T/diff.jpg" "$T/t1.exr" "$T/t1.exr"
tap_check "the message names --diff-png" grep -q "^penumbra: --diff-png: '.*diff.jpg' has no known image extension" "$T/err"
tap_check "and nothing was compared" [ ! -s "$T/out" ]

# SIGINT during a render: exit 130 and no file.
"$PENUMBRA" -W 2048 -H 2048 --aa 4 -m stochastic -s 256 -o "$T/int.png" "$scene" 2>"$T/err" &
pid=$!
sleep 1
kill -INT $pid
wait $pid
st=$?
tap_check "SIGINT exits 130" [ "$st" -eq 130 ]
tap_check "SIGINT leaves no file" [ ! -e "$T/int.png" ]

tap_done
