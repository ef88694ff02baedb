# pov.sh: --export-pov: the exported scenes render in POV-Ray without edits,
# their camera lines up with penumbra's pixel for pixel, and POV-Ray's area
# lights converge to penumbra's --light-model povray as the grid grows.
. "$top_srcdir/tests/setup.sh"
. "$top_srcdir/tests/tap.sh"

data=$top_srcdir/tests/pov
W=160
H=90
povray=${POVRAY:-$(command -v povray || true)}
[ -n "$povray" ] && [ -x "$povray" ] || povray=

# export SCENE OUT.pov ARGS...: exports a scene at W x H; the status of penumbra.
export_pov() {
	scn=$1 out=$2
	shift 2
	"$PENUMBRA" -q -W "$W" -H "$H" "$@" --export-pov "$out" "$scn" >"$T/export.log" 2>&1
}

# count PATTERN FILE: the number of lines of FILE matching PATTERN.
count() { grep -c -- "$1" "$2" || true; }

# The export itself needs no POV-Ray.
export_pov "$data/box.scn" "$T/box.pov"
tap_result $? "box.scn exports"
tap_check "the export is a POV-Ray 3.7 scene" grep -q '^#version 3.7;' "$T/box.pov"
tap_check "one mesh2 per material (floor, box)" [ "$(count '^mesh2 {' "$T/box.pov")" -eq 2 ]
tap_check "the area light keeps the scene's 5 x 5 grid" grep -q '^	area_light <2, 0, 0>, <0, 0, 2>, 5, 5$' "$T/box.pov"
export_pov "$data/box.scn" "$T/box17.pov" --pov-samples 17
tap_check "--pov-samples 17 sets a 17 x 17 grid" grep -q '^	area_light <2, 0, 0>, <0, 0, 2>, 17, 17$' "$T/box17.pov"
export_pov "$data/box.scn" "$T/nodir/box.pov"
st=$?
tap_check "an unwritable path is an output error (exit 5)" [ "$st" -eq 5 ]
tap_check "... that names the file" grep -q "nodir/box.pov" "$T/export.log"
tap_check "... and leaves no file" [ ! -e "$T/nodir" ]

# pen SCENE OUT.exr ARGS...: renders a scene in penumbra at W x H.
pen() {
	scn=$1 out=$2
	shift 2
	"$PENUMBRA" -q -W "$W" -H "$H" "$@" -o "$out" "$scn" >"$T/pen.log" 2>&1
}

# diff_of A B FIELD: one number of penumbra --compare A B (rmse, mean_abs, ...).
diff_of() {
	"$PENUMBRA" --compare "$1" "$2" | sed -n "s/^$3: \([^ ]*\).*/\1/p"
}

# over_of A B: the number of pixels that differ by more than 0.01.
over_of() {
	"$PENUMBRA" --compare "$1" "$2" | sed -n 's/^over_threshold: .*(\([0-9]*\) pixels.*/\1/p'
}

# lt A B: true when the number A is below the number B.
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 < b + 0) }'; }

# An area light with a side of one sample is, as POV-Ray samples it, a line
# light (a point light with both sides 1), under --light-model povray.
sed 's/<0, 0, 3>, 9, 1/<0, 0, 3e-5>, 9, 9/' "$data/grid-one.scn" >"$T/grid-thin.scn"
sed 's/<0, 0, 3>, 9, 1/<0, 0, 3>, 9, 9/' "$data/grid-one.scn" >"$T/grid-square.scn"
sed 's/area_light .*, 9, 1 }/}/' "$data/grid-one.scn" >"$T/grid-point.scn"
sed 's/9, 1 }/1, 1 }/' "$data/grid-one.scn" >"$T/grid-1x1.scn"
for name in grid-one grid-thin grid-square grid-point grid-1x1; do
	scn=$T/$name.scn
	[ "$name" = grid-one ] && scn=$data/grid-one.scn
	pen "$scn" "$T/$name.png" --light-model povray || tap_diag "$name: $(head -3 "$T/pen.log")"
done
thin=$(diff_of "$T/grid-one.png" "$T/grid-thin.png" rmse)
square=$(diff_of "$T/grid-one.png" "$T/grid-square.png" rmse)
tap_diag "grid-one.scn: rmse ${thin:-?} from a line light, ${square:-?} from the square"
tap_check "a 9 x 1 area light renders as a line light (rmse < 0.001)" lt "${thin:-1}" 0.001
tap_check "... not as the square its axes span (rmse > 0.004)" lt 0.004 "${square:-0}"
tap_check "a 1 x 1 area light renders as a point light at its centre" cmp -s "$T/grid-1x1.png" "$T/grid-point.png"
pen "$data/grid-one.scn" "$T/grid-phys.png"
pen "$T/grid-square.scn" "$T/grid-phys-square.png"
tap_check "... while the physical model keeps the square" cmp -s "$T/grid-phys.png" "$T/grid-phys-square.png"
export_pov "$data/grid-one.scn" "$T/grid-one17.pov" --light-model povray --pov-samples 17
tap_check "--pov-samples 17 keeps a side of 1 under --light-model povray" grep -q ', 17, 1$' "$T/grid-one17.pov"
export_pov "$data/grid-one.scn" "$T/grid-one-phys17.pov" --pov-samples 17
tap_check "... and makes it 17 x 17 for the physical model's square" grep -q ', 17, 17$' "$T/grid-one-phys17.pov"

# shadowless and emission are exported (no POV-Ray needed).
export_pov "$data/features.scn" "$T/features-x.pov" --light-model povray
tap_result $? "features.scn exports"
tap_check "the shadowless light is exported shadowless" [ "$(count '^	shadowless$' "$T/features-x.pov")" -eq 1 ]
tap_check "... and the emissions of both slabs" [ "$(count ' emission rgb <' "$T/features-x.pov")" -eq 2 ]

if [ -z "$povray" ]; then
	tap_skip "exported scenes render in POV-Ray" "povray not installed"
	tap_skip "POV-Ray converges to --light-model povray" "povray not installed"
	tap_done
fi

# pov FILE.pov OUT.exr: renders an exported scene in POV-Ray at W x H into a
# linear EXR, in the test directory (POV-Ray writes only below the current one).
pov() {
	(cd "$T" && "$povray" +W"$W" +H"$H" -A +WT2 -D +FE +O"$2" "$1") >"$T/pov.log" 2>&1
}

# pov_clean: true when POV-Ray's log has neither an error nor a warning.
pov_clean() {
	! grep -v 'Warning Stream' "$T/pov.log" | grep -q -i -E 'error|warning'
}


# Every scene of scenes/ exports and renders in POV-Ray without an error (at
# a tiny size: for the large meshes the time goes into POV-Ray's parse).
W=32 H=18
for scn in "$top_srcdir"/scenes/*.scn; do
	name=$(basename "$scn" .scn)
	if ! "$PENUMBRA" -q --check "$scn" >/dev/null 2>"$T/check.log"; then
		tap_skip "scenes/$name.scn renders in POV-Ray" "$(head -1 "$T/check.log")"
		continue
	fi
	export_pov "$scn" "$T/$name.pov" --pov-samples 2
	tap_result $? "scenes/$name.scn exports"
	pov "$name.pov" "$name.exr"
	st=$?
	[ "$st" -eq 0 ] || tap_diag "$(tail -5 "$T/pov.log")"
	tap_check "scenes/$name.scn renders in POV-Ray without edits" [ "$st" -eq 0 ]
	tap_check "... without errors or warnings" pov_clean
done

# A scene written with macros: POV-Ray reads it as it is, and penumbra's
# export of it (the scene as evaluated) renders without errors or warnings.
cp "$top_srcdir/tests/scn/same/macros.scn" "$T/macros.pov"
pov macros.pov macros-orig.exr
tap_result $? "tests/scn/same/macros.scn renders in POV-Ray as it is"
export_pov "$top_srcdir/tests/scn/same/macros.scn" "$T/macros-export.pov" --pov-samples 2
tap_result $? "tests/scn/same/macros.scn exports"
pov macros-export.pov macros-export.exr
tap_result $? "its export renders in POV-Ray"
tap_check "... without errors or warnings" pov_clean

# Macros, arrays, #switch and #break: POV-Ray prints the #debug line that
# penumbra prints (values computed by both from the same text).
"$PENUMBRA" --check "$data/directives.scn" >/dev/null 2>"$T/directives-pen.txt"
tap_result $? "directives.scn parses in penumbra"
cp "$data/directives.scn" "$T/directives.pov"
pov directives.pov directives.exr
tap_result $? "directives.scn renders in POV-Ray"
grep -E '^[0-9]' "$T/pov.log" >"$T/directives-pov.txt"
tap_diag "penumbra: $(cat "$T/directives-pen.txt"); POV-Ray: $(cat "$T/directives-pov.txt")"
tap_check "... and both print the same values" cmp -s "$T/directives-pen.txt" "$T/directives-pov.txt"

# POV-Ray's float and vector functions (vrotate, vaxis_rotate, div, select,
# the hyperbolic ones, bitwise_*, the string ones): both print the same lines.
"$PENUMBRA" --check "$data/functions.scn" >/dev/null 2>"$T/functions-pen.txt"
tap_result $? "functions.scn parses in penumbra"
cp "$data/functions.scn" "$T/functions.pov"
pov functions.pov functions.exr
tap_result $? "functions.scn renders in POV-Ray"
grep -E '^[0-9]' "$T/pov.log" >"$T/functions-pov.txt"
cmp -s "$T/functions-pen.txt" "$T/functions-pov.txt" ||
	tap_diag "$(diff "$T/functions-pen.txt" "$T/functions-pov.txt" | head -10)"
tap_check "... and both print the same 10 lines" cmp -s "$T/functions-pen.txt" "$T/functions-pov.txt"
tap_check "... all of them" [ "$(wc -l <"$T/functions-pov.txt")" -eq 10 ]

# no_image: objects the camera does not see cast their shadows. The export
# (penumbra's triangles, with no_image) renders in POV-Ray as in penumbra,
# and POV-Ray's render of the scene as written differs only at the shadow
# edges of the tessellated shapes; without no_image, the image is another.
W=160 H=90
pen "$data/no-image.scn" "$T/no-image-pen.exr" --light-model povray
tap_result $? "no-image.scn renders in penumbra"
export_pov "$data/no-image.scn" "$T/no-image.pov" --light-model povray
pov no-image.pov no-image-pov.exr
tap_result $? "its export renders in POV-Ray"
tap_check "... without errors or warnings" pov_clean
over=$(over_of "$T/no-image-pen.exr" "$T/no-image-pov.exr")
tap_diag "no-image.scn, export: ${over:-?} pixels differ"
tap_check "no-image.scn: POV-Ray hides and shadows as penumbra does (0 pixels differ)" [ "${over:--1}" -eq 0 ]
cp "$data/no-image.scn" "$T/no-image-orig.pov"
pov no-image-orig.pov no-image-orig.exr
tap_result $? "no-image.scn renders in POV-Ray as it is"
over=$(over_of "$T/no-image-pen.exr" "$T/no-image-orig.exr")
sed 's/ no_image off//; s/ no_image//' "$data/no-image.scn" >"$T/seen.scn"
pen "$T/seen.scn" "$T/seen-pen.exr" --light-model povray
seen=$(over_of "$T/no-image-pen.exr" "$T/seen-pen.exr")
tap_diag "no-image.scn as it is: ${over:-?} pixels differ in POV-Ray; without no_image ${seen:-?}"
tap_check "... and POV-Ray's own render is close to penumbra's (< 100 pixels differ)" [ "${over:-100}" -lt 100 ]
tap_check "... while without no_image more than 1000 pixels differ" [ "${seen:-0}" -gt 1000 ]

# A shadowless area light, declared and moved by the light_source naming it,
# and finish emission: POV-Ray's render of the scene as written and of its
# export match penumbra's povray model to 0.01 at every pixel (the shadowless
# light has no sampled shadow); without shadowless, or without emission,
# penumbra's image is another.
pen "$data/features.scn" "$T/features-pen.exr" --light-model povray
tap_result $? "features.scn renders in penumbra"
cp "$data/features.scn" "$T/features-orig.pov"
pov features-orig.pov features-orig.exr
tap_result $? "features.scn renders in POV-Ray as it is"
tap_check "... without errors or warnings" pov_clean
export_pov "$data/features.scn" "$T/features.pov" --light-model povray
pov features.pov features-pov.exr
tap_result $? "its export renders in POV-Ray"
tap_check "... without errors or warnings" pov_clean
orig=$(over_of "$T/features-pen.exr" "$T/features-orig.exr")
exported=$(over_of "$T/features-pen.exr" "$T/features-pov.exr")
tap_diag "features.scn: ${orig:-?} pixels differ from POV-Ray's render as written, ${exported:-?} from its export (max abs $(diff_of "$T/features-pen.exr" "$T/features-orig.exr" max_abs))"
tap_check "features.scn: POV-Ray's shadowless light and emission render as penumbra's (0 pixels differ)" [ "${orig:--1}" -eq 0 ]
tap_check "... and so does the export (0 pixels differ)" [ "${exported:--1}" -eq 0 ]
sed 's/ shadowless//' "$data/features.scn" >"$T/shadowed.scn"
sed 's/ emission [^}]*//' "$data/features.scn" >"$T/dull.scn"
pen "$T/shadowed.scn" "$T/shadowed.exr" --light-model povray
pen "$T/dull.scn" "$T/dull.exr" --light-model povray
shadowed=$(over_of "$T/features-pen.exr" "$T/shadowed.exr")
dull=$(over_of "$T/features-pen.exr" "$T/dull.exr")
tap_diag "without shadowless ${shadowed:-?} pixels differ, without emission ${dull:-?}"
tap_check "... while without shadowless more than 1000 pixels differ" [ "${shadowed:-0}" -gt 1000 ]
tap_check "... and without emission more than 1000" [ "${dull:-0}" -gt 1000 ]
export_pov "$data/features.scn" "$T/features-phys.pov"
pov features-phys.pov features-phys.exr
tap_result $? "features.scn's physical export renders in POV-Ray"
tap_check "... without errors or warnings" pov_clean

# The camera lines up: silhouettes lit by ambient light alone come out the
# same in both renderers, at 16:9 and at another aspect.
for size in 160x90 120x100; do
	W=${size%x*} H=${size#*x}
	export_pov "$data/camera.scn" "$T/camera.pov"
	pov camera.pov camera-pov.exr
	tap_result $? "camera.scn renders in POV-Ray at $size"
	pen "$data/camera.scn" "$T/camera-pen.exr"
	over=$(over_of "$T/camera-pen.exr" "$T/camera-pov.exr")
	tap_diag "camera.scn at $size: ${over:-?} pixels differ"
	tap_check "the exported camera lines up with penumbra's at $size" [ "${over:--1}" -eq 0 ]
done

# The orthographic camera, sized by look_at's distance (alone or with angle)
# or by right and up: its export lines up pixel for pixel, and POV-Ray's
# render of the scene as written differs only at the sphere's silhouette (a
# wrong size or origin differs by thousands of pixels).
W=160 H=120
n=0
for items in "orthographic" "orthographic angle 30" "orthographic right x*4 up y*3"; do
	n=$((n + 1))
	sed "s/camera {/camera { $items/; s/angle 40//" "$data/camera.scn" >"$T/ortho$n.pov"
	export_pov "$T/ortho$n.pov" "$T/ortho$n-export.pov"
	pov "ortho$n-export.pov" "ortho$n-export.exr"
	tap_result $? "camera.scn as '$items' exports and renders in POV-Ray"
	pov "ortho$n.pov" "ortho$n-orig.exr"
	pen "$T/ortho$n.pov" "$T/ortho$n-pen.exr"
	over=$(over_of "$T/ortho$n-pen.exr" "$T/ortho$n-export.exr")
	orig=$(over_of "$T/ortho$n-pen.exr" "$T/ortho$n-orig.exr")
	tap_diag "camera.scn as '$items': ${over:-?} pixels of the export, ${orig:-?} of the scene differ"
	tap_check "... the export lines up with penumbra's camera" [ "${over:--1}" -eq 0 ]
	tap_check "... and POV-Ray frames the scene as penumbra does (< 100 pixels differ)" [ "${orig:-100}" -lt 100 ]
done
W=160 H=90

# Tori, lathes (cubic, Bezier, quadratic), a sor and prisms (holes, an
# island, a conic sweep), each at tessellation 256: POV-Ray's own objects, the
# exported meshes rendered in POV-Ray, and penumbra's render come out the same
# but for pixels on the silhouettes (a wrong point, spline or sweep differs by
# a hundred pixels or more).
cp "$data/shapes.inc" "$T/shapes.inc"
printf 'global_settings { tessellation 256 }\n#include "shapes.inc"\n' >"$T/shapes.scn"
(cd "$T" && "$povray" +Ishapes.inc +W"$W" +H"$H" -A +WT2 -D +FE +Oshapes-native.exr) >"$T/pov.log" 2>&1
tap_result $? "shapes.inc renders in POV-Ray as its own objects"
export_pov "$T/shapes.scn" "$T/shapes.pov"
tap_result $? "shapes.scn exports"
pov shapes.pov shapes-mesh.exr
tap_result $? "the exported shapes render in POV-Ray"
tap_check "... without errors or warnings" pov_clean
pen "$T/shapes.scn" "$T/shapes-pen.exr"
mesh_over=$(over_of "$T/shapes-native.exr" "$T/shapes-mesh.exr")
pen_over=$(over_of "$T/shapes-native.exr" "$T/shapes-pen.exr")
tap_diag "shapes: ${mesh_over:-?} pixels of the exported meshes, ${pen_over:-?} of penumbra's render differ from POV-Ray's objects"
tap_check "the exported shapes match POV-Ray's objects (at most 10 pixels differ)" [ "${mesh_over:-999}" -le 10 ]
tap_check "penumbra's shapes match POV-Ray's objects (at most 10 pixels differ)" [ "${pen_over:-999}" -le 10 ]

# POV-Ray's area lights at 9 x 9 and 17 x 17 against penumbra's exact
# visible fraction under POV-Ray's light model.
for name in box sphere; do
	pen "$data/$name.scn" "$T/$name-pen.exr" --light-model povray
	tap_result $? "$name.scn renders with --light-model povray"
	for n in 9 17; do
		export_pov "$data/$name.scn" "$T/$name$n.pov" --light-model povray --pov-samples "$n"
		pov "$name$n.pov" "$name$n.exr" || tap_diag "$(tail -5 "$T/pov.log")"
		eval "rmse$n=\$(diff_of \"\$T/$name-pen.exr\" \"\$T/$name$n.exr\" rmse)"
		eval "mean$n=\$(diff_of \"\$T/$name-pen.exr\" \"\$T/$name$n.exr\" mean_abs)"
	done
	tap_diag "$name.scn: rmse 9x9 ${rmse9:-?} 17x17 ${rmse17:-?}; mean abs 9x9 ${mean9:-?} 17x17 ${mean17:-?}"
	tap_check "$name.scn: POV-Ray at 9 x 9 is close to penumbra (rmse < 0.005)" lt "${rmse9:-1}" 0.005
	tap_check "$name.scn: ... and closer at 17 x 17 (rmse)" lt "${rmse17:-1}" "${rmse9:-0}"
	tap_check "$name.scn: ... and closer at 17 x 17 (mean abs)" lt "${mean17:-1}" "${mean9:-0}"
done

# Every kind of light and area_light option: the export renders cleanly in
# both light models, and POV-Ray's circular, oriented, jittered area light and
# point-light clusters stay close to penumbra's povray model.
for model in povray physical; do
	export_pov "$data/lights.scn" "$T/lights-$model.pov" --light-model "$model"
	pov "lights-$model.pov" "lights-$model.exr"
	tap_result $? "lights.scn renders in POV-Ray ($model light model)"
	tap_check "... without errors or warnings" pov_clean
done
pen "$data/lights.scn" "$T/lights-pen.exr" --light-model povray
rmse=$(diff_of "$T/lights-pen.exr" "$T/lights-povray.exr" rmse)
tap_diag "lights.scn, povray model: rmse ${rmse:-?} (image mean about 0.5)"
tap_check "lights.scn: POV-Ray is close to penumbra (rmse < 0.005)" lt "${rmse:-1}" 0.005

# The physical model's export (colour L A / pi, 1/d^2 fading, the emitter's
# cosine as a spotlight) approximates penumbra's default render: to a few
# percent here, where both images' mean is about 0.03.
for name in box sphere; do
	pen "$data/$name.scn" "$T/$name-phys.exr"
	export_pov "$data/$name.scn" "$T/$name-phys.pov" --pov-samples 17
	pov "$name-phys.pov" "$name-phys-pov.exr" || tap_diag "$(tail -5 "$T/pov.log")"
	rmse=$(diff_of "$T/$name-phys.exr" "$T/$name-phys-pov.exr" rmse)
	tap_diag "$name.scn, physical model: rmse ${rmse:-?}"
	tap_check "$name.scn: the physical export is close to penumbra's render (rmse < 0.004)" lt "${rmse:-1}" 0.004
done

tap_done
