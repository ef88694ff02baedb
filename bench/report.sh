#!/bin/sh
# report.sh: writes report.md, results.tsv, summary.tsv and the plots of a
# benchmark run from the measurements bench/run left in its work folder.
# Called by bench/run with its settings in the environment (out, work,
# results, bars, skipped, stopped, width, height, threads, runs, quick, elapsed,
# have_gnuplot, GNUPLOT, PENUMBRA, top, main_scenes, sweep_lights,
# sweep_size, budget).
set -u

summary=$work/summary.tsv
report=$out/report.md.part

# The paper's figures (1280x720, 4 threads of a Core i7 920 at 2.67 GHz):
# scene, its case, triangles, seconds, MB.
paper='trex T-Rex 26K 6.5 19
sponza Sponza+Neptune 115K 7 16
conference Conference 282K 6 20
soda Soda_Hall 2.147M 5 20'

# median_table: one row per (scene, mode, estimator, samples): the median of
# the times and of the peak memory over the runs, the other columns of run 1.
median_table() {
	awk -F'\t' 'NR == 1 { print $0 "\truns"; next }
	{
		k = $1 "\t" $2 "\t" $3 "\t" $4
		if (!(k in nrun)) order[++nk] = k
		r = ++nrun[k]
		for (c = 8; c <= 12; c++) v[k, c, r] = $c
		v[k, 19, r] = $19
		if ($5 == 1) first[k] = $0
		else if (!(k in first)) first[k] = $0
	}
	function median(k, c,    n, i, j, t, a) {
		n = nrun[k]
		for (i = 1; i <= n; i++) a[i] = v[k, c, i] + 0
		for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j - 1] > a[j]; j--) { t = a[j]; a[j] = a[j - 1]; a[j - 1] = t }
		return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
	}
	END {
		for (i = 1; i <= nk; i++) {
			k = order[i]
			split(first[k], f, "\t")
			for (c = 8; c <= 12; c++) f[c] = median(k, c)
			f[19] = median(k, 19)
			line = f[1]
			for (c = 2; c <= 19; c++) line = line "\t" f[c]
			print line "\t" nrun[k]
		}
	}' "$results"
}

# get SCENE MODE ESTIMATOR SAMPLES COLUMN: one column of the summary, or "".
get() {
	awk -F'\t' -v s="$1" -v m="$2" -v e="$3" -v n="$4" -v c="$5" \
		'$1 == s && $2 == m && $3 == e && $4 == n { print $c; exit }' "$summary"
}

# bar_get SCENE ESTIMATOR COLUMN: one column of the quality-bar results.
bar_get() {
	awk -F'\t' -v s="$1" -v e="$2" -v c="$3" '$1 == s && $2 == e { print $c; exit }' "$bars"
}

# fmt FORMAT VALUE: printf of a number, "–" when it is missing.
fmt() {
	awk -v f="$1" -v x="${2:-}" 'BEGIN { if (x == "" || x == "-" || x == "nan") print "–"; else printf f "\n", x }'
}

# mb BYTES: bytes as MB with one decimal.
mb() {
	awk -v x="${1:-}" 'BEGIN { if (x == "" || x == "-" || x == "nan") print "–"; else printf "%.1f\n", x / 1048576 }'
}

# ratio A B: A / B with two decimals.
ratio() {
	awk -v a="${1:-}" -v b="${2:-}" 'BEGIN { if (a == "" || b == "" || b + 0 == 0 || a == "-" || b == "-") print "–";
		else printf "%.2f\n", a / b }'
}

# present SCENE: true when the scene was measured.
present() {
	[ -n "$(get "$1" exact - 0 10)" ]
}

# machine: the machine, the date and the commit, as Markdown lines.
machine() {
	cpu=$(awk -F': *' '/^model name/ { print $2; exit }' /proc/cpuinfo 2>/dev/null)
	cores=$(grep -c '^processor' /proc/cpuinfo 2>/dev/null)
	mem=$(awk '/^MemTotal/ { printf "%.1f GB", $2 / 1048576 }' /proc/meminfo 2>/dev/null)
	commit=$(cd "$top" && git rev-parse --short HEAD 2>/dev/null)
	# (the files the report writes into its folder are not local changes)
	rel=$(realpath --relative-to="$top" "$out" 2>/dev/null || echo "$out")
	dirty=$(cd "$top" && git status --porcelain --untracked-files=no 2>/dev/null | awk -v d="$rel/" '
		{ p = $NF; f = substr(p, length(d) + 1) }
		substr(p, 1, length(d)) == d && f !~ /\// && (f ~ /\.(tsv|png)$/ || f == "report.md") { next }
		{ n++ } END { exit !n }' && echo ", with local changes")
	echo "- Date: $(date -u '+%Y-%m-%d %H:%M UTC')"
	echo "- Commit: ${commit:-unknown}${dirty:-}; $("$PENUMBRA" --version 2>/dev/null | head -n 1)"
	echo "- CPU: ${cpu:-unknown}, $cores logical processors in /proc/cpuinfo, nproc $(nproc 2>/dev/null); memory ${mem:-unknown}"
	echo "- Settings: ${width}x$height, 1 primary ray per pixel, $threads threads, median of $runs run(s);" \
		"benchmark wall time $elapsed s"
}

# exact_table: the exact mode per main scene.
exact_table() {
	echo "| scene | triangles | lights | parse s | BVH s | render s | shadow s | total s | peak RSS MB | tree MB per thread | tree nodes per group | occluders per group | unshadowed total s |"
	echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
	for s in $main_scenes; do
		present "$s" || continue
		ren=$(get "$s" exact - 0 10) floor=$(get "$s" unshadowed - 0 10)
		echo "| $s | $(get "$s" exact - 0 6) | $(get "$s" exact - 0 7) | $(fmt %.2f "$(get "$s" exact - 0 8)") |" \
			"$(fmt %.2f "$(get "$s" exact - 0 9)") | $(fmt %.2f "$ren") |" \
			"$(awk -v a="$ren" -v b="$floor" 'BEGIN { printf "%.2f", a - b }') | $(fmt %.2f "$(get "$s" exact - 0 11)") |" \
			"$(mb "$(get "$s" exact - 0 12)") | $(mb "$(get "$s" exact - 0 13)") | $(fmt %.0f "$(get "$s" exact - 0 14)") |" \
			"$(fmt %.1f "$(get "$s" exact - 0 15)") | $(fmt %.2f "$(get "$s" unshadowed - 0 11)") |"
	done
}

# stochastic_table: every stochastic measurement of the main scenes.
stochastic_table() {
	echo "| scene | estimator | samples | runs | render s | total s | peak RSS MB | shadow rays M/s | RMSE | PSNR dB | render / exact render |"
	echo "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
	awk -F'\t' 'NR > 1 && $2 == "stochastic"' "$summary" | sort -t'	' -k1,1 -k3,3 -k4,4n | while IFS='	' read -r s m e n r tri l tp tb tr tt rss tree nodes occ rays rmse psnr cpu nr; do
		case " $main_scenes " in *" $s "*) ;; *) continue ;; esac
		echo "| $s | $e | $n | $nr | $(fmt %.2f "$tr") | $(fmt %.2f "$tt") | $(mb "$rss") |" \
			"$(awk -v r="$rays" -v t="$tr" 'BEGIN { if (t > 0) printf "%.1f", r / t / 1e6; else print "–" }') |" \
			"$(fmt %.5f "$rmse") | $(fmt %.2f "$psnr") | $(ratio "$tr" "$(get "$s" exact - 0 10)") |"
	done
}

# bar_table: the sample count at which each estimator reaches the bar.
bar_table() {
	echo "| scene | mean lit value | bar (RMSE below) | area: samples | area: render s | ratio: samples | ratio: render s | exact render s |"
	echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
	for s in $main_scenes; do
		present "$s" || continue
		row="| $s | $(fmt %.4f "$(bar_get "$s" area 3)") | $(fmt %.6f "$(bar_get "$s" area 4)") |"
		for e in area ratio; do
			n=$(bar_get "$s" "$e" 5)
			[ "$(bar_get "$s" "$e" 8)" = predicted ] && n="≈$n (predicted)"
			row="$row ${n:-–} | $(fmt %.2f "$(bar_get "$s" "$e" 6)") |"
		done
		echo "$row $(fmt %.2f "$(get "$s" exact - 0 10)") |"
	done
}

# goals_table: the goals of the exact-mode issue, as ratios of one run.
goals_table() {
	echo "| scene | exact / area-32 render (goal ≤ 1) | same in processor time | area at bar / exact render (goal ≥ 10) | ratio at bar / exact render | all trees at once MB (goal < 20) | paper: s, MB |"
	echo "| --- | ---: | ---: | ---: | ---: | ---: | --- |"
	for s in $main_scenes; do
		present "$s" || continue
		ex=$(get "$s" exact - 0 10)
		p=$(echo "$paper" | awk -v s="$s" '$1 == s { printf "%s %s: %s s, %s MB", $2, $3, $4, $5 }' | tr _ ' ')
		echo "| $s | $(ratio "$ex" "$(get "$s" stochastic area 32 10)") |" \
			"$(ratio "$(get "$s" exact - 0 19)" "$(get "$s" stochastic area 32 19)") | $(ratio "$(bar_get "$s" area 6)" "$ex") |" \
			"$(ratio "$(bar_get "$s" ratio 6)" "$ex") |" \
			"$(awk -v b="$(get "$s" exact - 0 13)" -v t="$threads" 'BEGIN { printf "%.1f", b * t / 1048576 }') | ${p:-–} |"
	done
}

# sweep_table TITLE SCENES...: the sweep scenes' exact and stochastic figures.
sweep_table() {
	echo "| $1 | exact render s | exact total s | area-32 render s | unshadowed render s | peak RSS MB | tree MB per thread | tree nodes per group |"
	echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
	shift
	for s in "$@"; do
		present "$s" || continue
		echo "| $s | $(fmt %.2f "$(get "$s" exact - 0 10)") | $(fmt %.2f "$(get "$s" exact - 0 11)") |" \
			"$(fmt %.2f "$(get "$s" stochastic area 32 10)") | $(fmt %.2f "$(get "$s" unshadowed - 0 10)") |" \
			"$(mb "$(get "$s" exact - 0 12)") | $(mb "$(get "$s" exact - 0 13)") | $(fmt %.0f "$(get "$s" exact - 0 14)") |"
	done
}

# sweep_data SCENES...: "x exact-render area32-render tree-MB rss-MB" per sweep
# scene, x from the scene (its lights, or its light's side from its name).
sweep_data() {
	for s in "$@"; do
		present "$s" || continue
		case $s in
		lights-*) x=$(get "$s" exact - 0 7) ;;
		lightsize-*) x=$(awk -v n="${s#lightsize-}" 'BEGIN { printf "%g", n / 100 }') ;;
		esac
		echo "$x $(get "$s" exact - 0 10) $(get "$s" stochastic area 32 10) $(get "$s" exact - 0 13) $(get "$s" exact - 0 12)"
	done
}

# plots: every plot that gnuplot can draw from the data; lists them in $work/plots.
plots() {
	: >"$work/plots"
	[ "$have_gnuplot" -eq 1 ] || return 0
	gp() { "$GNUPLOT" "$@" 2>>"$work/gnuplot.log"; }
	term="set terminal pngcairo size 1000,560 font ',11'"

	# Render time per mode per scene.
	for s in $main_scenes; do
		present "$s" || continue
		echo "$s $(get "$s" unshadowed - 0 10) $(get "$s" exact - 0 10) $(get "$s" stochastic area 32 10)" \
			"$(get "$s" stochastic area 256 10) $(get "$s" stochastic ratio 32 10) $(get "$s" stochastic ratio 256 10)"
	done >"$work/modes.dat"
	if [ -s "$work/modes.dat" ] && gp -e "$term; set output '$out/time-per-mode.png';
		set title 'Render phase per mode (median wall time; parse and BVH excluded)';
		set style data histograms; set style histogram clustered gap 1; set style fill solid 0.85 border -1;
		set logscale y; set ylabel 'seconds'; set grid ytics; set key top left;
		plot '$work/modes.dat' using 2:xtic(1) title 'unshadowed', '' using 3 title 'exact',
		'' using 4 title 'area 32', '' using 5 title 'area 256', '' using 6 title 'ratio 32', '' using 7 title 'ratio 256'"
	then echo "time-per-mode.png Render time per mode and scene" >>"$work/plots"; fi

	# RMSE against time, one panel per scene.
	n=0
	cmd=""
	for s in $main_scenes; do
		present "$s" || continue
		for e in area ratio; do
			awk -F'\t' -v s="$s" -v e="$e" 'NR > 1 && $1 == s && $2 == "stochastic" && $3 == e && $17 != "-" {
				print $4, $10, $17 }' "$summary" | sort -n >"$work/rmse-$s-$e.dat"
		done
		ex=$(get "$s" exact - 0 10) bar=$(bar_get "$s" area 4)
		xr=$(cat "$work/rmse-$s-area.dat" "$work/rmse-$s-ratio.dat" | awk -v ex="$ex" '
			BEGIN { lo = hi = ex } $2 < lo { lo = $2 } $2 > hi { hi = $2 } END { printf "[%g:%g]", lo / 1.6, hi * 1.6 }')
		n=$((n + 1))
		cmd="$cmd set title '$s'; set xrange $xr; set arrow 1 from $ex, graph 0 to $ex, graph 1 nohead lw 2 lc rgb 'black';
			set label 1 'exact' at $ex, graph 0.92 offset 0.5, 0;
			plot '$work/rmse-$s-area.dat' using 2:3 with linespoints pt 7 title 'area',
			'$work/rmse-$s-ratio.dat' using 2:3 with linespoints pt 5 title 'ratio',
			${bar:-0} with lines dt 2 lc rgb 'gray30' title 'bar';"
	done
	if [ "$n" -gt 0 ]; then
		cols=$(( n < 3 ? n : 3 )) rows=$(( (n + 2) / 3 ))
		gp -e "set terminal pngcairo size $((cols * 420 + 200)),$((rows * 340 + 30)) font ',10'; set output '$out/rmse-time.png';
			set multiplot layout $rows,$cols title 'Stochastic RMSE against exact vs render time (exact: RMSE 0)';
			set logscale xy; set xlabel 'render s'; set ylabel 'RMSE'; set grid; set key bottom left; $cmd
			unset multiplot" && echo "rmse-time.png RMSE against render time" >>"$work/plots"
	fi

	# Sweeps: time and memory against the number of lights and the light size.
	for sw in lights size; do
		if [ "$sw" = lights ]; then
			sweep_data $sweep_lights >"$work/sweep-$sw.dat"
			xl='number of lights' t='Time and memory against the number of lights (same total power)'
		else
			sweep_data $sweep_size >"$work/sweep-$sw.dat"
			xl='light side (power kept)' t='Time and memory against the size of the light'
		fi
		[ -s "$work/sweep-$sw.dat" ] || continue
		gp -e "$term; set output '$out/sweep-$sw.png'; set title '$t';
			set logscale x 2; set xlabel '$xl'; set ylabel 'render seconds'; set y2label 'MB'; set y2tics; set ytics nomirror;
			set yrange [0:*]; set y2range [0:*]; set grid; set key top left;
			plot '$work/sweep-$sw.dat' using 1:2 axes x1y1 with linespoints pt 7 lw 2 title 'exact render',
			'' using 1:3 axes x1y1 with linespoints pt 5 title 'area 32 render',
			'' using 1:(\$4 / 1048576) axes x1y2 with linespoints pt 9 dt 2 title 'tree MB per thread',
			'' using 1:(\$5 / 1048576) axes x1y2 with linespoints pt 11 dt 3 title 'peak RSS MB'" &&
			echo "sweep-$sw.png $t" >>"$work/plots"
	done

	# Crops: exact beside stochastic at 32 samples.
	[ -f "$work/crops.txt" ] && while read -r s x y cw ch cnt; do
		d=$work/$s
		[ -f "$d/crop-exact.png" ] || continue
		gp -e "set terminal pngcairo size $((3 * (cw * 3 + 16))),$((ch * 3 + 70)) font ',11'; set output '$out/crops-$s.png';
			set multiplot layout 1,3 margins 0.005, 0.995, 0.01, $(awk -v h="$ch" 'BEGIN { printf "%.3f", 1 - 60 / (3 * h + 70) }') spacing 0.01
				title '$s: pixels $x..$((x + cw - 1)) x $y..$((y + ch - 1)), enlarged 3 times';
			unset border; unset tics; unset key; set size ratio -1;
			set title 'exact'; plot '$d/crop-exact.png' binary filetype=png with rgbimage;
			set title 'area, 32 samples'; plot '$d/crop-area-32.png' binary filetype=png with rgbimage;
			set title 'ratio, 32 samples'; plot '$d/crop-ratio-32.png' binary filetype=png with rgbimage;
			unset multiplot" && echo "crops-$s.png $s: exact and 32-sample penumbrae" >>"$work/plots"
	done <"$work/crops.txt"

	# The growth graph: per-query cost and tree size within the traced pass
	# that served the most queries.
	if [ -s "$work/growth.txt" ]; then
		read -r gs gpx <"$work/growth.txt"
		awk '!/^#/ { n[$1 " " $2]++ } END { for (k in n) print n[k], k }' "$work/$gs/trace.txt" | sort -rn | head -n 1 >"$work/growth-pass.txt"
		read -r gn gl gpass <"$work/growth-pass.txt"
		awk -v l="$gl" -v p="$gpass" '!/^#/ && $1 == l && $2 == p { print $3, $4, $5, $6, $7 }' "$work/$gs/trace.txt" >"$work/growth.dat"
		[ -s "$work/growth.dat" ] && gp -e "$term; set output '$out/growth.png';
			set title '$gs, pixel $gpx: one tree, $gn queries in order';
			set xlabel 'query'; set ylabel 'microseconds per query'; set y2label 'tree nodes';
			set logscale y; set ytics nomirror; set y2tics; set key top left;
			plot '$work/growth.dat' using 1:4 axes x1y1 with points pt 7 ps 0.4 lc rgb '#c03030' title 'cost of the query',
			'' using 1:2 axes x1y2 with lines lw 2 lc rgb '#208020' title 'tree nodes after it'" &&
			echo "growth.png The growth graph: cost per query and tree size within one group" >>"$work/plots"
	fi

	# The scenes, as rendered by the exact mode.
	n=0
	cmd=""
	ends=$(printf '%s\n%s\n' "$sweep_lights" "$sweep_size" | awk 'NF { print $1, (NF > 1 ? $NF : "") }')
	for s in $main_scenes $ends; do
		[ -f "$work/thumb-$s.png" ] || continue
		n=$((n + 1))
		cmd="$cmd set title '$s'; plot '$work/thumb-$s.png' binary filetype=png with rgbimage;"
	done
	if [ "$n" -gt 0 ]; then
		cols=$(( n < 3 ? n : 3 )) rows=$(( (n + 2) / 3 ))
		gp -e "set terminal pngcairo size $((cols * (width / 4 + 20))),$((rows * (height / 4 + 30))) font ',10';
			set output '$out/scenes.png'; set multiplot layout $rows,$cols;
			unset border; unset tics; unset key; set size ratio -1; set lmargin 0.5; set rmargin 0.5; set bmargin 0.5;
			$cmd unset multiplot" && echo "scenes.png The scenes (exact mode)" >>"$work/plots"
	fi
}

median_table >"$summary" || exit 1
plots

{
	echo "# penumbra benchmark report"
	echo
	echo "Written by \`bench/run$([ "$quick" -eq 1 ] && echo ' --quick')\`; the raw measurements are in"
	echo "\`results.tsv\` (every run), \`summary.tsv\` (medians) and \`bar.tsv\` (quality bar)."
	echo
	machine
	echo
	echo "Times are wall-clock seconds from \`penumbra --stats-json\`: *parse* reads the scene, *BVH*"
	echo "builds the hierarchy, *render* is the image phase (primary rays, visibility, shading),"
	echo "*shadow* is the exact render minus the unshadowed render (the cost of visibility alone),"
	echo "*total* includes writing the images. *Peak RSS* is the process's peak resident memory;"
	echo "*tree MB per thread* is the largest lazy visibility tree (the exact mode's only extra"
	echo "memory) held at once by one worker, so all trees at once take at most threads times that."
	echo "RMSE and PSNR compare each stochastic image with the exact one over RGB (\`penumbra --compare\`)."
	echo
	echo "## Exact mode"
	echo
	exact_table
	echo
	echo "## Stochastic mode"
	echo
	echo "Stochastic rows at other sample counts than 32, 256 and 512 are the single renders of the"
	echo "quality-bar search."
	echo
	stochastic_table
	echo
	echo "## Quality bar"
	echo
	echo "The bar is the exact-mode issue's: RMSE against exact below 1/255 of the mean lit value"
	echo "(the mean RGB component of the exact image over pixels hit by a primary ray with V > 0)."
	echo "The search starts at the power of two that 1/√N predicts from the largest measured count"
	echo "and halves or doubles until the smallest passing power of two is found; a count whose render"
	echo "would take longer than $budget s is not rendered, and the count and time 1/√N predicts are"
	echo "given instead (marked *predicted*)."
	echo
	bar_table
	echo
	echo "## Goals, as ratios of one run"
	echo
	goals_table
	echo
	echo "## Sweeps"
	echo
	echo "The same room (scenes/include/sweep-room.inc, 8K triangles) under 1 to 16 lights of the"
	echo "same total power, and under one light of growing side and constant power."
	echo
	sweep_table lights $sweep_lights
	echo
	sweep_table "light side" $sweep_size
	echo
	echo "## Plots"
	echo
	while read -r f caption; do
		echo "![$caption]($f)"
		echo
	done <"$work/plots"
	[ "$have_gnuplot" -eq 1 ] || { echo "gnuplot is not installed: no plots."; echo; }
	if [ -s "$work/growth.dat" ]; then
		echo "The growth graph follows the trees that served one pixel in the penumbra-richest window"
		echo "(\`--trace-pixel\` and \`--trace-queries\`, one thread): the first queries grow the tree, later"
		echo "ones mostly walk it, as in the paper's figure."
	fi
	if [ -s "$skipped" ] || [ -s "$stopped" ]; then
		echo
		echo "## Left out"
		echo
		sed 's/^/- /' "$skipped" "$stopped"
	fi
} >"$report" || exit 1

cp "$results" "$out/results.tsv" && cp "$summary" "$out/summary.tsv" && cp "$bars" "$out/bar.tsv" &&
	mv "$report" "$out/report.md"
