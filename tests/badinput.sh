# badinput.sh: the bad-input table: broken scenes, models and command lines.
# Each case runs penumbra once and checks its exit status, its error text (a
# substring; with a leading ^ the start of the first line of stderr; with a
# leading = the start of the one error line, there being no other) and that no
# output file (nor a temporary one) was left; then SIGINT and SIGTERM during
# a render. Every case runs under a 1 GiB address-space limit (an allocation
# limit for a sanitizer build), so a file announcing 10^12 faces cannot make
# penumbra allocate for them.
. "$top_srcdir/tests/setup.sh"
. "$top_srcdir/tests/tap.sh"

IN=$T/in  # the cases run here: the data files, and inputs made below
OUT=$T/out # every case writes its image here; it must stay empty
mkdir -p "$IN" "$OUT"
cp "$top_srcdir"/tests/badinput/* "$IN"/
cd "$IN" || exit 1

# Inputs too big or too binary to keep as files.
awk 'BEGIN { for (i = 0; i < 100000; i++) printf "union { "; print "" }' >braces.scn
awk 'BEGIN { for (i = 0; i < 100000; i++) printf "{"; print "" }' >brackets.scn
head -c 4096 "$PENUMBRA" >elf.scn
i=0
while [ $i -lt 70 ]; do
	echo "#include \"deep$((i + 1)).inc\"" >deep$i.inc
	i=$((i + 1))
done
: >deep70.inc
echo '#include "deep0.inc"' >deep.scn
: >afile
mkdir adir adir.png

# A sanitizer build cannot run under ulimit -v: it gets an allocation limit instead.
sanitized=no
if command -v ldd >/dev/null 2>&1 && ldd "$PENUMBRA" 2>/dev/null | grep -q 'libasan'; then
	sanitized=yes
	ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}allocator_may_return_null=1:max_allocation_size_mb=1024
	export ASAN_OPTIONS
fi
TIMEOUT=
command -v timeout >/dev/null 2>&1 && TIMEOUT="timeout 120"

# limited CMD...: runs CMD under the memory limit of the table (and a time limit).
limited() {
	if [ "$sanitized" = yes ]; then
		$TIMEOUT "$@"
	else
		(ulimit -v 1048576 && exec $TIMEOUT "$@")
	fi
}

# leftovers: lists what a case left in the output directory and new files in the input one.
leftovers() {
	ls -A "$OUT"
	ls -A "$IN" | sort | comm -13 "$T/in-files" -
}

# check_text TEXT FILE: TEXT is in FILE, or with a leading ^ starts FILE's
# first line, or with a leading = starts its only line with ': error: '.
check_text() {
	case $1 in
	^*) case $(head -n 1 "$2") in "${1#^}"*) true ;; *) false ;; esac ;;
	=*) [ "$(grep -c ': error: ' "$2")" -eq 1 ] &&
		case $(grep ': error: ' "$2") in "${1#=}"*) true ;; *) false ;; esac ;;
	*) grep -qF -- "$1" "$2" ;;
	esac
}

# bad NAME STATUS TEXT TODO ARGS...: one case of the table (see the top of the file).
# A non-empty TODO marks a known failure of penumbra, reported as TODO until fixed.
# The image goes to $OUT/NAME.png, unless ARGS name their own outputs.
bad() {
	name=$1 want=$2 text=$3 todo=$4
	shift 4
	ls -A "$IN" | sort >"$T/in-files"
	output="-o $OUT/$name.png"
	case " $* " in *" -o "*) output= ;; esac
	# shellcheck disable=SC2086 # the arguments of a case are words
	limited "$PENUMBRA" -t 2 -W 16 -H 16 --no-progress $output "$@" >"$T/stdout" 2>"$T/stderr"
	got=$?
	left=$(leftovers)
	why=
	if [ "$want" -eq 0 ]; then
		[ -s "$OUT/$name.png" ] || why="no image written"
		rm -f "$OUT/$name.png"
		left=$(leftovers)
	fi
	[ "$got" -eq "$want" ] || why="exit $got, want $want"
	check_text "$text" "$T/stderr" || why="${why:+$why; }error text not found: $text"
	[ -z "$left" ] || why="${why:+$why; }files left: $(echo $left)"
	rm -rf "${OUT:?}"/* "${OUT:?}"/.[!.]*
	for f in $(ls -A "$IN" | sort | comm -13 "$T/in-files" -); do rm -rf "${IN:?}/$f"; done
	desc="$name: exit $want, '$text', no file left"
	[ -n "$todo" ] && desc="$desc # TODO $todo"
	if [ -n "$why" ]; then
		tap_diag "$name: $why; stderr: $(head -n 3 "$T/stderr" | cut -c 1-160)"
		tap_n=$((tap_n + 1))
		echo "not ok $tap_n - $desc"
		[ -n "$todo" ] || tap_failed=$((tap_failed + 1))
	else
		tap_result 0 "$desc"
	fi
}

# The table: name | exit status | error text | known failure | arguments (words).
# Scene text
table='
truncated  | 3 | ^truncated.scn:2:56: error: unexpected end of file | | truncated.scn
elf        | 3 | ^elf.scn:1:1: error: stray byte 0x7f (is this a text file?) | | elf.scn
nul-byte   | 3 | ^nul.scn:2:16: error: stray byte 0x00 (is this a text file?) | | nul.scn
braces     | 6 | nested too deeply (more than 10000 levels | | braces.scn
brackets   | 3 | ^brackets.scn:1:1: error: unexpected '"'{'"' | | brackets.scn
recursive  | 3 | self.inc:1:10: error: include cycle: '"'self.inc'"' is already being read | | recursive.scn
deep-inc   | 6 | error: #include nested more than 64 deep | | deep.scn
while      | 6 | ^while.scn:2:1: error: the #while loop ran more than 1000000 times (the limit) | | while.scn
while-true | 3 | ^while-true.scn:3:1: error: the #while loop never ends: its condition is true and reads no identifier | | while-true.scn
while-stuck | 3 | ^while-stuck.scn:3:1: error: the #while loop never ends: an iteration changed no identifier | | while-stuck.scn
while-break-never | 3 | ^while-break-never.scn:2:1: error: the #while loop never ends: an iteration changed no identifier | | while-break-never.scn
while-late | 0 | ^while-late: 5 iterations | | while-late.scn
macro-args | 6 | ^macro-args.scn:2:21: error: macro calls inside the arguments of macro calls nested more than 64 deep | | macro-args.scn
macro-deep | 6 | ^macro-deep.scn:2:35: error: macro calls nested more than 1000 deep (the limit), at this call of '"'Deeper'"' | | macro-deep.scn
macro-forever | 6 | ^macro-forever.scn:2:42: error: the macros of the scene read more than 20000000 tokens in all (the limit) | | macro-forever.scn
array-huge | 6 | ^array-huge.scn:2:29: error: an array of more than 4194304 elements (the limit) | | array-huge.scn
array-many | 6 | ^array-many.scn:3:14: error: arrays of more than 4194304 elements held at once (the limit) | | array-many.scn
macro-loop | 6 | ^macro-loop.scn:2:29: error: the #for loop ran more than 1000000 times (the limit) | | macro-loop.scn
infinite   | 3 | ^inf.scn:1:21: error: number too large: 1e999 | | inf.scn
nan        | 3 | ^nan.scn:1:26: error: sqrt of a negative number (-1) | | nan.scn
exp        | 3 | ^exp.scn:1:21: error: exp is not a finite number (overflow) | | exp.scn
zerodiv    | 3 | ^zerodiv.scn:1:22: error: division by zero | | zerodiv.scn
overflow   | 3 | overflow.scn:2: | | overflow.scn
comment    | 3 | ^comment.scn:2:1: error: unterminated comment | | comment.scn
string     | 3 | ^string.scn:2:14: error: unterminated string | | string.scn
ident      | 3 | ^ident.scn:2:13: error: undeclared identifier '"'Radius'"' | | ident.scn
superellipsoid | 3 | ^superellipsoid.scn:2:1: error: '"'superellipsoid'"' is not supported by penumbra | | superellipsoid.scn
no-include | 4 | ^noinc.scn:2:10: error: cannot find include file '"'no such file.inc'"' | | noinc.scn
inc-dir    | 4 | cannot read include file '"'.'"': not a regular file | | incdir.scn
error-dir  | 3 | ^error.scn:2:1: error: #error: stop here | | error.scn
many       | 3 | penumbra: too many errors (20); stopping | | many.scn
camera     | 3 | ^camera.scn:1:1: error: camera location and look_at must be different points | | camera.scn
cam-angle0 | 3 | ^cam-angle0.scn:2:46: error: the camera angle must be between 0 and 180 degrees, got 0 | | cam-angle0.scn
cam-angle180 | 3 | ^cam-angle180.scn:5:9: error: the camera angle must be between 0 and 180 degrees, got 180 | | cam-angle180.scn
cam-up     | 3 | ^cam-up.scn:2:1: error: camera up must not be parallel to direction | | cam-up.scn
cam-plane  | 3 | ^cam-plane.scn:2:3: error: camera right, up and direction must not lie in one plane | | cam-plane.scn
cam-check  | 3 | ^camera.scn:1:1: error: camera location and look_at must be different points | | --check camera.scn
# Lights and geometry
sor-axis   | 3 | =sor-axis.scn:2:1: error: the curve of the sor crosses or touches itself, or lies on the y axis | | sor-axis.scn
prism-point | 3 | =prism-point.scn:2:1: error: outline 1 of the prism has 1 point, fewer than 3 | | prism-point.scn
zero-area  | 3 | the axes of the area light are parallel or zero: it has no area | | parallel.scn
collinear  | 3 | ^collinear.scn:2:1: error: the polygon_light has no area | | collinear.scn
two-verts  | 3 | ^two.scn:2:1: error: the polygon_light needs at least 3 points, got 2 | | two.scn
nonplanar  | 3 | error: the polygon_light is not planar | | nonplanar.scn
bowtie     | 3 | error: the polygon_light is not a simple polygon (its edges cross | | bowtie.scn
grid-zero  | 3 | for the first size of the area light, got 0 | | grid.scn
degenerate | 0 | ^penumbra: warning: 2 triangles of zero area skipped | | degenerate.scn
deg-model  | 0 | ^penumbra: warning: 2 triangles of zero area skipped | | degmesh.scn
# User-style broken scenes: one mistake each, one error (= mode) at its place
u-typo     | 3 | =u-typo.scn:3:38: error: unexpected identifier '"'"'area_ligth'"'"'; did you mean '"'"'area_light'"'"'? | | u-typo.scn
u-eof      | 3 | =u-eof.scn:9:1: error: unexpected end of file: the '"'"'{'"'"' of u-eof.scn:6:9 is not closed | | u-eof.scn
u-brace    | 3 | =u-brace.scn:6:1: error: unexpected '"'"'box'"'"': the '"'"'{'"'"' of u-brace.scn:4:8 is not closed | | u-brace.scn
u-string   | 3 | =u-string.scn:5:36: error: expected a 3-component vector for scale, got a string | | u-string.scn
u-include  | 4 | =u-parts.inc:3:10: error: cannot find include file '"'"'wheels.inc'"'"' | | u-include.scn
u-vec2     | 3 | =u-vec2.scn:4:37: error: expected a 3-component vector for translate, got a 2-component vector | | u-vec2.scn
u-cam2d    | 3 | =u-cam2d.scn:2:19: error: expected a 3-component vector for location, got a 2-component vector | | u-cam2d.scn
u-div      | 3 | =u-div.scn:3:18: error: division by zero | | u-div.scn
u-colour   | 3 | =u-colour.scn:3:36: error: expected a float or a 3-component vector for rgb, got a 2-component vector | | u-colour.scn
u-model    | 4 | =u-model.scn:4:13: error: cannot load the model: u-models/x.off: cannot open: No such file or directory | | u-model.scn
u-macro    | 3 | =u-macro.scn:6:1: error: undefined macro '"'"'Psot'"'"'; did you mean '"'"'Post'"'"'? | | u-macro.scn
u-macro-arg | 3 | =u-macro-arg.scn:2:32: error: '"'"'+'"'"' between a 2-component vector and a 3-component vector | | u-macro-arg.scn
u-macro-call | 3 | u-macro-arg.scn:5:1: note: in the call of macro '"'"'Post'"'"' here | | u-macro-arg.scn
u-camera   | 3 | =u-camera.scn:2:1: error: camera location is too far from the origin: its squared distance is beyond the range of numbers | | u-camera.scn
u-quote    | 3 | =u-quote.scn:2:10: error: undeclared identifier '"'"'colors'"'"': a file name or a text goes in double quotes ("colors.inc") | | u-quote.scn
u-declare  | 3 | =u-declare.scn:2:17: error: unexpected number 0.5; expected '"'"'='"'"' | | u-declare.scn
u-if       | 3 | =u-if.scn:5:5: error: unexpected identifier '"'"'Detail'"'"'; expected '"'"'('"'"' | | u-if.scn
u-mesh2    | 3 | =u-mesh2.scn:5:20: error: vertex_vectors announces 4 items but lists 3 | | u-mesh2.scn
u-inverse  | 3 | =u-inverse.scn:5:3: error: '"'"'inverse'"'"' is not supported by penumbra | | u-inverse.scn
u-mesh-tex | 3 | =u-mesh-tex.scn:5:46: error: a texture per mesh triangle is not supported by penumbra (the mesh'"'"'s own texture, after its triangles, is) | | u-mesh-tex.scn
u-light    | 3 | =u-light.scn:3:16: error: a light_source needs a colour after its position, as in light_source { <0, 10, 0> color rgb <1, 1, 1> } | | u-light.scn
u-light2   | 3 | =u-light2.scn:3:16: error: a light_source needs a colour after its position, as in light_source { <0, 10, 0> color rgb <1, 1, 1> } | | u-light2.scn
u-grey     | 3 | =u-grey.scn:4:24: error: the colour of the pigment has filter 0.5 and transmit 0.5, which penumbra does not support (a float gives all five components of a POV-Ray colour, as in '"'"'color 0.5'"'"'); write rgb 0.5 for an opaque grey | | u-grey.scn
u-gamma    | 3 | =u-gamma.scn:2:33: error: assumed_gamma 2.2 is not supported: penumbra'"'"'s colours are linear, as with assumed_gamma 1 (POV-Ray 3.7 takes this scene'"'"'s colours as gamma 2.2 values) | | u-gamma.scn
# Model files
missing    | 4 | ^missing.scn:2:13: error: cannot load the model: missing.obj: cannot open: No such file or directory | | missing.scn
obj-range  | 4 | ^range.scn:2:13: error: cannot load the model: range.obj:5: vertex index 9 out of range (3 defined so far) | | range.scn
ply-faces  | 4 | huge.ply:8: element '"'face'"' count 1000000000000 needs more than the 9 bytes that follow | | hugeply.scn
ply-verts  | 4 | huge-bin.ply:3: element '"'vertex'"' count 1000000000000 needs more than | | hugebin.scn
off-faces  | 4 | huge.off:3: vertex count 3 and face count 1000000000000 need more than | | hugeoff.scn
obj-huge-index | 4 | ^hugeidx.scn:2:13: error: cannot load the model: hugeidx.obj:5: vertex index 99999999999999999999 out of range (3 defined so far) | | hugeidx.scn
off-huge-index | 4 | ^hugeoffidx.scn:2:13: error: cannot load the model: hugeidx.off:7: a vertex index is too large: 99999999999999999999 | | hugeoffidx.scn
obj-nan    | 4 | nan.obj:2: a vertex coordinate is not finite | | nanobj.scn
ply-version | 4 | =plyversion.scn:2:13: error: cannot load the model: v2.ply:2: unknown PLY format version '"'"'2.0'"'"' (penumbra reads version 1.0) | | plyversion.scn
off-more-faces | 0 | ^moreoff.scn:2:13: warning: more.off:8: more lines after the 1 face that the header announces, ignored (is the face count right?) | | moreoff.scn
dev-zero   | 4 | cannot load the model: /dev/zero: cannot read: not a regular file | | devzero.scn
# Command line and files
no-scene   | 4 | cannot read scene file '"'nope.scn'"': No such file or directory | | nope.scn
scene-dir  | 4 | cannot read scene file '"'adir'"': not a regular file | | adir
width-0    | 2 | ^penumbra: --width: '"'0'"' is not a whole number in 1..2147483647 | | -W 0 ok.scn
exposure-hex | 2 | ^penumbra: --exposure: '"'0x1p1'"' is not a number in -64..64 | | --exposure 0x1p1 ok.scn
huge-image | 2 | ^penumbra: image size 1000000x1000000 is beyond the limits | | -W 1000000 -H 1000000 ok.scn
under-file | 5 | ^penumbra: cannot write afile/sub/out.png: | | -o afile/sub/out.png ok.scn
under-proc | 5 | ^penumbra: cannot write /proc/penumbra-out.png: | | -o /proc/penumbra-out.png ok.scn
format     | 2 | has no known image extension (.exr, .png, .pfm) | | -o x.tga ok.scn
no-value   | 2 | option requires an argument -- '"'W'"' | | ok.scn -W
no-value-long | 2 | option '"'--output'"' requires an argument | | ok.scn --output
stats-json | 5 | ^penumbra: cannot write afile/s.json: | | --stats-json afile/s.json ok.scn
stats-dir  | 5 | ^penumbra: cannot write adir: Is a directory | | --stats-json adir ok.scn
trace-out  | 5 | ^penumbra: cannot write afile/x.png: | | --trace-pixel 1,1 --trace-queries ../out/q.txt -o afile/x.png ok.scn
out-dir    | 5 | ^penumbra: cannot write adir.png: Is a directory | | -o ../out/first.png -o adir.png ok.scn
second-out | 5 | ^penumbra: cannot write afile/x.pfm: | | -o ../out/first.png -o afile/x.pfm ok.scn
'

echo "$table" | while IFS='|' read -r name want text todo args; do
	case $name in '' | '#'*) continue ;; esac
	name=$(echo $name) want=$(echo $want) todo=$(echo $todo)
	text=${text# } text=${text% }
	# shellcheck disable=SC2086
	bad "$name" "$want" "$text" "$todo" $args
	echo "$tap_n $tap_failed" >"$T/tally"
done
read -r tap_n tap_failed <"$T/tally"

# interrupt SIGNAL: a render stopped by SIGNAL once it shows progress: 130, no file.
interrupt() {
	sig=$1
	rm -f "$T/stderr"
	"$PENUMBRA" -t 2 -W 2048 -H 2048 --aa 4 -m stochastic -s 256 --progress -o "$OUT/int.png" -o "$OUT/int.exr" \
		ok.scn 2>"$T/stderr" &
	pid=$!
	i=0
	while [ $i -lt 600 ] && ! grep -q '%' "$T/stderr" 2>/dev/null; do
		sleep 0.1
		i=$((i + 1))
	done
	kill -s "$sig" $pid
	wait $pid
	got=$?
	[ "$got" -eq 130 ] || tap_diag "$sig: exit $got; stderr: $(tr '\r' '\n' <"$T/stderr" | tail -n 2)"
	tap_result $([ "$got" -eq 130 ]; echo $?) "$sig during a render: exit 130"
	tap_check "$sig during a render: 'no output written'" grep -q 'interrupted; no output written' "$T/stderr"
	left=$(ls -A "$OUT")
	[ -z "$left" ] || tap_diag "$sig: files left: $left"
	tap_check "$sig during a render: no file left" test -z "$left"
	rm -rf "${OUT:?}"/*
}
interrupt INT
interrupt TERM

tap_done
