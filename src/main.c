/* main.c: the penumbra command line, a thin driver over the renderer. */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "check.h"
#include "compare.h"
#include "config.h"
#include "image.h"
#include "light.h"
#include "pool.h"
#include "pov.h"
#include "render.h"
#include "sdl.h"
#include "stats.h"
#include "status.h"

#define MAIN_MAX_OUTPUTS 16
#define MAIN_MAX_INCLUDES 64

/* Everything the command line asked for. */
typedef struct main_args {
	const char *scene;
	const char *outputs[MAIN_MAX_OUTPUTS];
	int noutputs;
	const char *includes[MAIN_MAX_INCLUDES];
	int nincludes;
	render_opts ro;
	img_write_opts wo;
	bool check, stats, quiet, compare;
	const char *compare_with;  /* --compare: the second image (scene is the first) */
	const char *diff_png, *channel, *mask;
	double threshold;
	bool threshold_given;
	int progress; /* -1: when stderr is a terminal */
	const char *stats_json;
	const char *trace_path; /* --trace-queries */
	bool trace_pixel;       /* --trace-pixel given */
	const char *export_pov;
	int pov_samples;
	const char *mode_name;
	bool samples_given, estimator_given; /* -s, --estimator: for warnings outside the stochastic mode */
} main_args;

/* Set by SIGINT and SIGTERM; the render stops at the next tile. */
static volatile sig_atomic_t main_interrupted;

/* Records an interruption. */
static void main_on_signal(int sig)
{
	(void)sig;
	main_interrupted = 1;
}

/* The long options; every one is documented in penumbra(1). */
static const struct option main_options[] = {
	{ "output", required_argument, NULL, 'o' },
	{ "width", required_argument, NULL, 'W' },
	{ "height", required_argument, NULL, 'H' },
	{ "mode", required_argument, NULL, 'm' },
	{ "samples", required_argument, NULL, 's' },
	{ "estimator", required_argument, NULL, 'E' },
	{ "light-model", required_argument, NULL, 'L' },
	{ "threads", required_argument, NULL, 't' },
	{ "seed", required_argument, NULL, 'S' },
	{ "aa", required_argument, NULL, 'A' },
	{ "tile", required_argument, NULL, 'T' },
	{ "trace-queries", required_argument, NULL, 'Q' },
	{ "trace-pixel", required_argument, NULL, 'K' },
	{ "include-dir", required_argument, NULL, 'I' },
	{ "exposure", required_argument, NULL, 'e' },
	{ "half", no_argument, NULL, 'h' + 256 },
	{ "check", no_argument, NULL, 'c' },
	{ "stats", no_argument, NULL, 'x' },
	{ "stats-json", required_argument, NULL, 'j' },
	{ "quiet", no_argument, NULL, 'q' },
	{ "progress", no_argument, NULL, 'p' },
	{ "no-progress", no_argument, NULL, 'P' },
	{ "export-pov", required_argument, NULL, 'X' },
	{ "pov-samples", required_argument, NULL, 'N' },
	{ "compare", no_argument, NULL, 'C' },
	{ "diff-png", required_argument, NULL, 'D' },
	{ "channel", required_argument, NULL, 'n' },
	{ "mask", required_argument, NULL, 'M' },
	{ "threshold", required_argument, NULL, 'r' },
	{ "version", no_argument, NULL, 'V' },
	{ "help", no_argument, NULL, 'h' },
	{ NULL, 0, NULL, 0 }
};

/* Prints the usage text (the same options as penumbra(1)). */
static void main_usage(FILE *f)
{
	fputs("Usage: penumbra [OPTIONS] SCENE\n"
	      "       penumbra --compare [--channel C] [--mask M] [--diff-png OUT] IMAGE1 IMAGE2\n"
	      "Render a .scn scene with exact soft shadows from polygonal area lights.\n\n"
	      "  -o, --output FILE       write the image to FILE (.exr, .png or .pfm; may repeat)\n"
	      "  -W, --width N           image width in pixels (default 1280)\n"
	      "  -H, --height N          image height in pixels (default 720)\n"
	      "  -m, --mode MODE         exact (default), stochastic or unshadowed\n"
	      "  -s, --samples N         stochastic: shadow rays per point and light\n"
	      "      --estimator NAME    stochastic: area (default), solid-angle or ratio\n"
	      "      --light-model NAME  physical (default: Lambertian emitters) or povray\n"
	      "  -t, --threads N         worker threads (default: all cores)\n"
	      "      --seed N            seed of all random choices (default 0)\n"
	      "      --aa N              N x N primary samples per pixel, box filter (default 1)\n"
	      "      --tile N            screen tile side in pixels for receiver groups (default 32)\n"
	      "      --trace-queries FILE  exact: one line per query of the trees of --trace-pixel\n"
	      "      --trace-pixel X,Y   the pixel whose trees --trace-queries follows\n"
	      "  -I, --include-dir DIR   search DIR for #include files (may repeat)\n"
	      "      --exposure EV       scale by 2^EV before 8-bit output (default 0)\n"
	      "      --half              write EXR channels as half floats\n"
	      "      --check             parse the scene, print a summary and exit\n"
	      "      --stats             print times, memory and counters on stderr\n"
	      "      --stats-json FILE   write the same figures as JSON to FILE\n"
	      "  -q, --quiet             print only errors\n"
	      "      --progress          show a progress bar on stderr\n"
	      "      --no-progress       never show a progress bar\n"
	      "      --export-pov FILE   write the scene for POV-Ray 3.7 instead of rendering\n"
	      "      --pov-samples N     with --export-pov: N x N grid for every area light\n"
	      "      --compare           compare two images (EXR, PNG, PFM): RMSE, PSNR, differences\n"
	      "      --diff-png FILE     with --compare: write a heat map of the difference\n"
	      "      --channel NAME      with --compare: compare one channel (R, V, albedo, N, Z, ...)\n"
	      "      --mask FILE         with --compare: compare only where the mask image is white\n"
	      "      --threshold T       with --compare: a pixel differs above T (default 0.01)\n"
	      "  -V, --version           print the version and exit\n"
	      "  -h, --help              print this help and exit\n",
	      f);
}

/* Reports a usage error and returns the usage exit code. */
static int main_usage_error(const char *fmt, const char *arg)
{
	fprintf(stderr, "penumbra: ");
	fprintf(stderr, fmt, arg);
	fprintf(stderr, "\nTry 'penumbra --help' for more information.\n");
	return PN_EXIT_USAGE;
}

/* The end of the decimal digits at s. */
static const char *main_digits(const char *s)
{
	while (*s >= '0' && *s <= '9')
		s++;
	return s;
}

/* True when the whole of s is a decimal number: [+-]digits, and with real
 * [+-]digits[.digits] or [+-].digits, then [(e|E)[+-]digits] (no blanks,
 * no hexadecimal, no inf or nan, as strtol and strtod would take). */
static bool main_number_syntax(const char *s, bool real)
{
	s += *s == '+' || *s == '-';
	const char *p = main_digits(s);
	bool digits = p > s;
	if (!real)
		return digits && !*p;
	if (*p == '.') {
		const char *q = main_digits(p + 1);
		digits = digits || q > p + 1;
		p = q;
	}
	if (digits && (*p == 'e' || *p == 'E')) {
		const char *e = p + 1 + (p[1] == '+' || p[1] == '-');
		p = main_digits(e);
		digits = p > e;
	}
	return digits && !*p;
}

/* Parses a whole decimal integer in [lo, hi]; false when it is not one. */
static bool main_int(const char *s, long lo, long hi, long *out)
{
	char *end;
	errno = 0;
	if (!main_number_syntax(s, false))
		return false;
	long v = strtol(s, &end, 10);
	if (errno || end == s || *end || v < lo || v > hi)
		return false;
	*out = v;
	return true;
}

/* Parses a finite real number; false when it is not one. */
static bool main_real(const char *s, double *out)
{
	char *end;
	errno = 0;
	if (!main_number_syntax(s, true))
		return false;
	double v = strtod(s, &end);
	if (errno || end == s || *end || !isfinite(v))
		return false;
	*out = v;
	return true;
}

/* Applies an option that takes an integer value. */
static int main_int_option(int opt, const char *arg, main_args *a)
{
	long v;
	const char *name = opt == 'W' ? "--width" : opt == 'H' ? "--height" : opt == 's' ? "--samples" :
			   opt == 't' ? "--threads" : opt == 'A' ? "--aa" : opt == 'T' ? "--tile" : "--seed";
	long hi = opt == 'S' ? LONG_MAX : opt == 's' ? 1 << 20 : opt == 't' ? 1024 : INT_MAX;
	if (!main_int(arg, opt == 'S' ? 0 : 1, hi, &v)) {
		char msg[96];
		snprintf(msg, sizeof msg, "%s: '%%s' is not a whole number in 1..%ld", name, hi);
		if (opt == 'S')
			snprintf(msg, sizeof msg, "%s: '%%s' is not a non-negative whole number", name);
		return main_usage_error(msg, arg);
	}
	switch (opt) {
	case 'W': a->ro.width = (int)v; break;
	case 'H': a->ro.height = (int)v; break;
	case 's': a->ro.stoch.samples = (int)v, a->samples_given = true; break;
	case 't': a->ro.threads = (int)v; break;
	case 'A': a->ro.aa = (int)v; break;
	case 'T': a->ro.tile = (int)v; break;
	default: a->ro.seed = (uint64_t)v, a->ro.stoch.seed = (uint64_t)v; break;
	}
	return 0;
}

/* Applies --mode. */
static int main_mode_option(const char *arg, main_args *a)
{
	if (!strcmp(arg, "exact"))
		a->ro.mode = RENDER_EXACT;
	else if (!strcmp(arg, "stochastic"))
		a->ro.mode = RENDER_STOCHASTIC;
	else if (!strcmp(arg, "unshadowed"))
		a->ro.mode = RENDER_UNSHADOWED;
	else
		return main_usage_error("--mode: '%s' is not one of exact, stochastic, unshadowed", arg);
	a->mode_name = arg;
	return 0;
}

/* Applies --estimator. */
static int main_estimator_option(const char *arg, main_args *a)
{
	if (!strcmp(arg, "area"))
		a->ro.stoch.estimator = STOCH_AREA;
	else if (!strcmp(arg, "solid-angle"))
		a->ro.stoch.estimator = STOCH_SOLID_ANGLE;
	else if (!strcmp(arg, "ratio"))
		a->ro.stoch.estimator = STOCH_RATIO;
	else
		return main_usage_error("--estimator: '%s' is not one of area, solid-angle, ratio", arg);
	a->estimator_given = true;
	return 0;
}

/* Applies --light-model. */
static int main_light_model_option(const char *arg, main_args *a)
{
	if (!strcmp(arg, "physical"))
		a->ro.light_model = RENDER_LIGHT_PHYSICAL;
	else if (!strcmp(arg, "povray"))
		a->ro.light_model = RENDER_LIGHT_POVRAY;
	else
		return main_usage_error("--light-model: '%s' is not one of physical, povray", arg);
	return 0;
}

/* Applies --trace-pixel X,Y: two whole numbers from 0, nothing else. */
static int main_trace_pixel_option(const char *arg, main_args *a)
{
	const char *comma = strchr(arg, ',');
	char xs[32];
	long x, y;
	size_t n = comma ? (size_t)(comma - arg) : 0;
	if (n < sizeof xs)
		memcpy(xs, arg, n), xs[n] = 0;
	if (!comma || n >= sizeof xs || !main_int(xs, 0, INT_MAX, &x) || !main_int(comma + 1, 0, INT_MAX, &y))
		return main_usage_error("--trace-pixel: '%s' is not X,Y (two whole numbers from 0)", arg);
	a->ro.trace_x = (int)x, a->ro.trace_y = (int)y, a->trace_pixel = true;
	return 0;
}

/* Applies one option; returns 0, -1 to exit successfully, or an exit code. */
static int main_option(int opt, const char *arg, main_args *a)
{
	double v;
	switch (opt) {
	case 'o':
		if (a->noutputs == MAIN_MAX_OUTPUTS)
			return main_usage_error("%s: too many outputs", "--output");
		if (!img_format_known(arg))
			return main_usage_error("--output: '%s' has no known image extension (.exr, .png, .pfm)", arg);
		a->outputs[a->noutputs++] = arg;
		return 0;
	case 'W': case 'H': case 's': case 't': case 'A': case 'T': case 'S':
		return main_int_option(opt, arg, a);
	case 'm':
		return main_mode_option(arg, a);
	case 'E':
		return main_estimator_option(arg, a);
	case 'L':
		return main_light_model_option(arg, a);
	case 'I':
		if (a->nincludes == MAIN_MAX_INCLUDES)
			return main_usage_error("%s: too many include directories", "--include-dir");
		a->includes[a->nincludes++] = arg;
		return 0;
	case 'e':
		if (!main_real(arg, &v) || fabs(v) > 64)
			return main_usage_error("--exposure: '%s' is not a number in -64..64", arg);
		a->wo.exposure = v;
		return 0;
	case 'h' + 256: a->wo.half = true; return 0;
	case 'c': a->check = true; return 0;
	case 'x': a->stats = true; return 0;
	case 'j': a->stats_json = arg; return 0;
	case 'Q': a->trace_path = arg; return 0;
	case 'K':
		return main_trace_pixel_option(arg, a);
	case 'q': a->quiet = true; return 0;
	case 'C': a->compare = true; return 0;
	case 'X': a->export_pov = arg; return 0;
	case 'N': {
		long n;
		if (!main_int(arg, 1, 1024, &n))
			return main_usage_error("--pov-samples: '%s' is not a whole number in 1..1024", arg);
		a->pov_samples = (int)n;
		return 0;
	}
	case 'D':
		if (!img_format_known(arg))
			return main_usage_error("--diff-png: '%s' has no known image extension (.png, .exr, .pfm)", arg);
		a->diff_png = arg;
		return 0;
	case 'n': a->channel = arg; return 0;
	case 'M': a->mask = arg; return 0;
	case 'r':
		if (!main_real(arg, &v) || v < 0)
			return main_usage_error("--threshold: '%s' is not a non-negative number", arg);
		a->threshold = v;
		a->threshold_given = true;
		return 0;
	case 'p': a->progress = 1; return 0;
	case 'P': a->progress = 0; return 0;
	case 'V': printf("penumbra %s\n", PACKAGE_VERSION); return -1;
	case 'h': main_usage(stdout); return -1;
	default: fprintf(stderr, "Try 'penumbra --help' for more information.\n"); return PN_EXIT_USAGE;
	}
}

/* The default output name: the scene's base name with .png, in the current directory. */
static const char *main_default_output(const char *scene_path, char *buf, size_t n)
{
	const char *base = strrchr(scene_path, '/');
	base = base ? base + 1 : scene_path;
	const char *dot = strrchr(base, '.');
	int len = dot && dot != base ? (int)(dot - base) : (int)strlen(base);
	snprintf(buf, n, "%.*s.png", len, base);
	return buf;
}

/* True when path names the file of status st (it exists and is that file). */
static bool main_same_file(const char *path, const struct stat *st)
{
	struct stat sb;
	return path && stat(path, &sb) == 0 && sb.st_dev == st->st_dev && sb.st_ino == st->st_ino;
}

/* Refuses an output that would overwrite the scene file (a swapped or
 * repeated name on the command line, or the default output of a scene
 * whose name ends in .png); 0, or the usage exit code. */
static int main_check_clobber(const main_args *a)
{
	struct stat sst;
	if (stat(a->scene, &sst) != 0)
		return 0;
	char def[4096];
	if (a->noutputs == 0 && !a->check && !a->export_pov &&
	    main_same_file(main_default_output(a->scene, def, sizeof def), &sst))
		return main_usage_error("the default output '%s' is the scene file: name another with -o", def);
	const char *named[MAIN_MAX_OUTPUTS + 3] = { a->stats_json, a->trace_path, a->export_pov };
	const char *opt[] = { "--stats-json", "--trace-queries", "--export-pov", "--output" };
	for (int i = 0; i < a->noutputs; i++)
		named[3 + i] = a->outputs[i];
	for (int i = 0; i < 3 + a->noutputs; i++)
		if (main_same_file(named[i], &sst)) {
			char msg[64];
			snprintf(msg, sizeof msg, "%s: '%%s' is the scene file", opt[i < 3 ? i : 3]);
			return main_usage_error(msg, named[i]);
		}
	return 0;
}

/* Refuses the options of --compare without it, and -o with it (which would
 * write nothing): 0, or the usage exit code. */
static int main_check_mode_options(const main_args *a)
{
	const char *cmp_only = a->diff_png ? "--diff-png" : a->mask ? "--mask" : a->channel ? "--channel"
			     : a->threshold_given ? "--threshold" : NULL;
	if (!a->compare && cmp_only)
		return main_usage_error("%s works only with --compare", cmp_only);
	if (a->compare && a->noutputs)
		return main_usage_error("%s", "--output does nothing with --compare (a heat map is --diff-png FILE)");
	return 0;
}

/* True when some image the run writes has extension ext (no -o: SCENE.png). */
static bool main_writes(const main_args *a, const char *ext)
{
	if (a->noutputs == 0)
		return strcmp(ext, ".png") == 0;
	for (int i = 0; i < a->noutputs; i++) {
		const char *dot = strrchr(a->outputs[i], '.');
		if (dot && strcasecmp(dot, ext) == 0)
			return true;
	}
	return false;
}

/* Warns about options that the run asked for will not use (scripts may pass
 * them whatever the mode, so they are not usage errors). */
static void main_warn_unused(const main_args *a)
{
	bool render = !a->check && !a->export_pov, stochastic = a->ro.mode == RENDER_STOCHASTIC;
	const char *opts[] = { a->samples_given ? "--samples" : NULL, a->estimator_given ? "--estimator" : NULL };
	for (int i = 0; i < 2; i++)
		if (render && !stochastic && opts[i])
			fprintf(stderr, "penumbra: warning: %s applies only to --mode stochastic; ignored in %s mode\n",
				opts[i], a->mode_name);
	if (a->pov_samples && !a->export_pov)
		fputs("penumbra: warning: --pov-samples applies only to --export-pov; ignored\n", stderr);
	if (render && a->wo.half && !main_writes(a, ".exr"))
		fputs("penumbra: warning: --half applies only to EXR output; ignored\n", stderr);
	if (render && a->wo.exposure != 0 && !main_writes(a, ".png"))
		fputs("penumbra: warning: --exposure applies only to 8-bit PNG output; ignored\n", stderr);
	if (render && a->trace_path && a->ro.mode != RENDER_EXACT)
		fprintf(stderr, "penumbra: warning: --trace-queries follows the trees of --mode exact; in %s mode %s "
			"holds no query\n", a->mode_name, a->trace_path);
}

/* Parses the command line (options and the scene in any order). */
static int main_parse_args(int argc, char **argv, main_args *a)
{
	a->ro = render_defaults();
	a->progress = -1;
	a->mode_name = "exact";
	a->threshold = cmp_defaults().threshold;
	int opt;
	opterr = 1;
	while ((opt = getopt_long(argc, argv, "o:W:H:m:s:t:I:qVh", main_options, NULL)) != -1) {
		int rc = main_option(opt, optarg, a);
		if (rc)
			return rc;
	}
	int rc = main_check_mode_options(a);
	if (rc)
		return rc;
	if (a->compare) {
		if (argc - optind != 2)
			return main_usage_error("%s", "--compare takes exactly two images");
		a->scene = argv[optind];
		a->compare_with = argv[optind + 1];
		return 0;
	}
	if (optind >= argc)
		return main_usage_error("%s", "no scene file given");
	if (optind + 1 < argc)
		return main_usage_error("more than one scene file given ('%s' ...)", argv[optind + 1]);
	a->scene = argv[optind];
	if (main_check_clobber(a))
		return PN_EXIT_USAGE;
	if (!img_size_ok(a->ro.width, a->ro.height)) {
		char size[64];
		snprintf(size, sizeof size, "%dx%d", a->ro.width, a->ro.height);
		return main_usage_error("image size %s is beyond the limits (32768 per side, 2^27 pixels)", size);
	}
	char err[256];
	rc = render_check_opts(&a->ro, err, sizeof err);
	if (rc == PN_EXIT_USAGE)
		return main_usage_error("%s", err);
	if (rc != PN_EXIT_OK) {
		fprintf(stderr, "penumbra: %s\n", err);
		return rc;
	}
	if (!a->trace_path != !a->trace_pixel)
		return main_usage_error("%s", "--trace-queries and --trace-pixel go together");
	if (a->trace_pixel && (a->ro.trace_x >= a->ro.width || a->ro.trace_y >= a->ro.height)) {
		char px[64];
		snprintf(px, sizeof px, "%d,%d", a->ro.trace_x, a->ro.trace_y);
		return main_usage_error("--trace-pixel: %s is outside the image", px);
	}
	return 0;
}

/* Seconds on a monotonic clock. */
static double main_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* State of the progress bar. */
typedef struct main_progress {
	double start, last;
	bool shown;
} main_progress;

/* Redraws the progress bar, at most ten times a second (called from any thread). */
static void main_progress_update(void *ctx, size_t done, size_t total)
{
	main_progress *p = ctx;
	double now = main_now();
	if (done < total && now - p->last < 0.1)
		return;
	p->last = now;
	p->shown = true;
	double frac = total ? (double)done / (double)total : 1.0, el = now - p->start;
	double eta = frac > 0 ? el * (1 - frac) / frac : 0;
	int bar = (int)(frac * 40);
	char line[128];
	int n = snprintf(line, sizeof line, "\r[%.*s%*s] %3d%%  %.1fs elapsed, ETA %.1fs ", bar,
			 "========================================", 40 - bar, "", (int)(frac * 100), el, eta);
	fwrite(line, 1, (size_t)n, stderr);
}

/* The name under which output `path` is written before the final rename: a
 * hidden file beside it that keeps its extension (which names the format). */
static void main_staging_name(const char *path, int i, char *buf, size_t n)
{
	const char *slash = strrchr(path, '/');
	int dirlen = slash ? (int)(slash - path + 1) : 0;
	snprintf(buf, n, "%.*s.penumbra-%ld-%d-%s", dirlen, path, (long)getpid(), i, path + dirlen);
}

/* The files of a run, written under staging names and renamed once all are. */
typedef struct main_staged {
	const char *final[MAIN_MAX_OUTPUTS + 2]; /* the images, --stats-json, --trace-queries */
	char name[MAIN_MAX_OUTPUTS + 2][4200];
	int n;
	char default_output[4096]; /* the image's name when no -o is given */
} main_staged;

/* Writes every requested image to its staging name (recorded in st). Returns an exit code. */
static int main_stage_outputs(main_args *a, const img *im, main_staged *st)
{
	char err[512];
	if (a->noutputs == 0)
		a->outputs[a->noutputs++] = main_default_output(a->scene, st->default_output, sizeof st->default_output);
	for (int i = 0; i < a->noutputs; i++) {
		char *stage = st->name[st->n];
		main_staging_name(a->outputs[i], i, stage, sizeof st->name[0]);
		st->final[st->n++] = a->outputs[i];
		if (img_write(im, stage, &a->wo, err, sizeof err) != 0) {
			char *at = strstr(err, stage);  /* name the output, not its staging name */
			if (at)
				fprintf(stderr, "penumbra: %.*s%s%s\n", (int)(at - err), err, a->outputs[i],
					at + strlen(stage));
			else
				fprintf(stderr, "penumbra: %s\n", err);
			return PN_EXIT_OUTPUT;
		}
	}
	return PN_EXIT_OK;
}

/* Renames the staged files to their names, or after a failure (rc) removes
 * them, so a failed run leaves none of them behind. Returns the exit code. */
static int main_commit_outputs(main_staged *st, int rc)
{
	struct stat sb;
	for (int i = 0; i < st->n && rc == PN_EXIT_OK; i++)
		if (stat(st->final[i], &sb) == 0 && S_ISDIR(sb.st_mode)) { /* before any rename */
			fprintf(stderr, "penumbra: cannot write %s: %s\n", st->final[i], strerror(EISDIR));
			rc = PN_EXIT_OUTPUT;
		}
	for (int i = 0; i < st->n && rc == PN_EXIT_OK; i++)
		if (rename(st->name[i], st->final[i]) != 0) {
			fprintf(stderr, "penumbra: cannot write %s: %s\n", st->final[i], strerror(errno));
			rc = PN_EXIT_OUTPUT;
		}
	if (rc != PN_EXIT_OK)
		for (int i = 0; i < st->n; i++)
			unlink(st->name[i]);
	return rc;
}

/* Writes the --stats report, and the --stats-json one to a staging name in st. */
static int main_report(const main_args *a, const scene *s, const render_stats *rs, double tparse, double twrite,
		       double t0, main_staged *st)
{
	stats_run run = { a->scene, a->mode_name, a->ro.width, a->ro.height, a->ro.aa, a->ro.threads,
			  tparse, twrite, main_now() - t0, stats_peak_rss(), s, rs };
	if (a->stats)
		stats_print(&run, stderr);
	if (a->stats_json) {
		main_staging_name(a->stats_json, MAIN_MAX_OUTPUTS, st->name[st->n], sizeof st->name[0]);
		FILE *f = fopen(st->name[st->n], "w");
		if (f)
			st->final[st->n++] = a->stats_json;
		if (!f) {
			fprintf(stderr, "penumbra: cannot write %s: %s\n", a->stats_json, strerror(errno));
			return PN_EXIT_OUTPUT;
		}
		stats_print_json(&run, f);
		if (fclose(f) != 0) {
			fprintf(stderr, "penumbra: cannot write %s: %s\n", a->stats_json, strerror(errno));
			return PN_EXIT_OUTPUT;
		}
	}
	return PN_EXIT_OK;
}

/* Installs the interruption handlers. */
static void main_catch_signals(void)
{
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = main_on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
}

/* Reads one image to compare (a channel outside cmp's names is read alone). */
static img *main_read_image(const main_args *a, const char *path)
{
	char err[512];
	const char *ch = a->channel && !cmp_channel_known(a->channel) ? a->channel : NULL;
	img *im = img_read(path, ch, err, sizeof err);
	if (!im)
		fprintf(stderr, "penumbra: %s\n", err);
	return im;
}

/* --compare: prints the differences of two images, writes the heat map. */
static int main_compare(const main_args *a)
{
	char err[512];
	cmp_opts o = cmp_defaults();
	o.threshold = a->threshold;
	o.channel = a->channel && cmp_channel_known(a->channel) ? a->channel : NULL;
	img *x = main_read_image(a, a->scene), *y = x ? main_read_image(a, a->compare_with) : NULL;
	img *m = y && a->mask ? main_read_image(a, a->mask) : NULL;
	int rc = !x || !y || (a->mask && !m) ? PN_EXIT_INPUT : PN_EXIT_OK;
	cmp_result r;
	o.mask = m;
	if (rc == PN_EXIT_OK && cmp_images(x, y, &o, &r, err, sizeof err) != 0) {
		fprintf(stderr, "penumbra: %s\n", err);
		rc = PN_EXIT_INPUT;
	}
	if (rc == PN_EXIT_OK)
		cmp_print(&r, stdout);
	if (rc == PN_EXIT_OK && a->diff_png && cmp_heatmap(x, y, &o, a->diff_png, err, sizeof err) != 0) {
		fprintf(stderr, "penumbra: %s\n", err);
		rc = PN_EXIT_OUTPUT;
	}
	img_free(x), img_free(y), img_free(m);
	return rc;
}

/* Appends the library directories searched after the -I ones: each entry of
 * $PENUMBRA_INCLUDE (colon-separated), the installed library, and the source
 * tree's scenes/include for an uninstalled build. */
static void main_library_dirs(main_args *a, char *env_copy)
{
	for (char *dir = env_copy ? strtok(env_copy, ":") : NULL; dir; dir = strtok(NULL, ":"))
		if (*dir && a->nincludes < MAIN_MAX_INCLUDES)
			a->includes[a->nincludes++] = dir;
#ifdef PENUMBRA_LIBRARY_DIR
	if (a->nincludes < MAIN_MAX_INCLUDES)
		a->includes[a->nincludes++] = PENUMBRA_LIBRARY_DIR;
#endif
#ifdef PENUMBRA_SOURCE_LIBRARY_DIR
	if (a->nincludes < MAIN_MAX_INCLUDES)
		a->includes[a->nincludes++] = PENUMBRA_SOURCE_LIBRARY_DIR;
#endif
}

/* Opens the --trace-queries file, under a staging name in st, with its header line. */
static int main_open_trace(main_args *a, main_staged *st)
{
	main_staging_name(a->trace_path, MAIN_MAX_OUTPUTS + 1, st->name[st->n], sizeof st->name[0]);
	a->ro.trace = fopen(st->name[st->n], "w");
	if (a->ro.trace)
		st->final[st->n++] = a->trace_path;
	if (!a->ro.trace) {
		fprintf(stderr, "penumbra: cannot write %s: %s\n", a->trace_path, strerror(errno));
		return PN_EXIT_OUTPUT;
	}
	fprintf(a->ro.trace, "# pixel %d,%d: light pass query nodes bytes microseconds fragments\n", a->ro.trace_x,
		a->ro.trace_y);
	return PN_EXIT_OK;
}

/* Closes the --trace-queries file; the errno of its failure, or 0. */
static int main_close_trace(main_args *a)
{
	int e = a->ro.trace && fclose(a->ro.trace) != 0 ? errno : 0;
	a->ro.trace = NULL;
	return e;
}

/* Renders the parsed scene s and writes its outputs; returns the exit code. */
static int main_render(main_args *a, const scene *s, double tparse, double t0)
{
	main_progress prog = { .start = main_now(), .last = 0 };
	bool show = a->progress == 1 || (a->progress < 0 && !a->quiet && isatty(2));
	if (show) {
		a->ro.progress = main_progress_update;
		a->ro.progress_ctx = &prog;
	}
	a->ro.cancel = &main_interrupted;
	main_catch_signals();
	img *im = NULL;
	render_stats rs;
	char err[512];
	main_staged st;
	st.n = 0;
	if (a->trace_path && main_open_trace(a, &st) != PN_EXIT_OK)
		return PN_EXIT_OUTPUT;
	int rc = render_image(s, &a->ro, &im, &rs, err, sizeof err);
	int trace_err = main_close_trace(a);
	if (prog.shown)
		fputc('\n', stderr);
	if (rc != PN_EXIT_OK)
		fprintf(stderr, "penumbra: %s: %s\n", a->scene, err);
	else if (trace_err)
		fprintf(stderr, "penumbra: cannot write %s: %s\n", a->trace_path, strerror(trace_err));
	if (rc != PN_EXIT_OK || trace_err) {
		img_free(im);
		return main_commit_outputs(&st, rc != PN_EXIT_OK ? rc : PN_EXIT_OUTPUT);
	}
	double tw = main_now();
	rc = main_interrupted ? PN_EXIT_INTERRUPTED : main_stage_outputs(a, im, &st);
	tw = main_now() - tw;
	if (rc == PN_EXIT_OK)
		rc = main_report(a, s, &rs, tparse, tw, t0, &st);
	img_free(im);
	return main_commit_outputs(&st, rc);
}

/* Under POV-Ray's light model, shapes the area lights as POV-Ray's grids
 * sample them (light_pov_grid); returns an exit code. */
static int main_pov_lights(const main_args *a, scene *s)
{
	if (a->ro.light_model != RENDER_LIGHT_POVRAY)
		return PN_EXIT_OK;
	for (size_t i = 0; i < s->nlights; i++)
		if (light_pov_grid(&s->lights[i]) != 0) {
			fprintf(stderr, "penumbra: out of memory\n");
			return PN_EXIT_RESOURCE;
		}
	return PN_EXIT_OK;
}

/* Parses, renders and writes; returns the exit code. */
static int main_run(main_args *a)
{
	double t0 = main_now();
	const char *env = getenv("PENUMBRA_INCLUDE");
	char *env_copy = env ? strdup(env) : NULL;
	main_library_dirs(a, env_copy);
	sdl_opts so = { a->includes, (size_t)a->nincludes, stderr, a->quiet, 20, a->ro.width, a->ro.height };
	scene s = { 0 };
	int rc = sdl_load_file(a->scene, &so, &s);
	free(env_copy);
	double tparse = main_now() - t0;
	if (rc != PN_EXIT_OK)
		return rc;
	if (a->check) {
		check_print(&s, stdout);
		scene_free(&s);
		return PN_EXIT_OK;
	}
	if (a->export_pov) {
		char err[512];
		pov_opts po = { a->ro.width, a->ro.height, a->pov_samples, a->ro.light_model == RENDER_LIGHT_POVRAY };
		rc = pov_export(&s, &po, a->export_pov, err, sizeof err);
		if (rc != PN_EXIT_OK)
			fprintf(stderr, "penumbra: %s\n", err);
		scene_free(&s);
		return rc;
	}
	v3 d;
	if (scene_far_offset(&s, &d)) /* the same picture, with the precision of a scene at the origin */
		scene_translate(&s, d);
	rc = main_pov_lights(a, &s);
	if (rc == PN_EXIT_OK)
		rc = main_render(a, &s, tparse, t0);
	scene_free(&s);
	return rc;
}

/* Entry point. */
int main(int argc, char **argv)
{
	main_args a;
	memset(&a, 0, sizeof a);
	int rc = main_parse_args(argc, argv, &a);
	if (rc)
		return rc < 0 ? PN_EXIT_OK : rc;
	if (!a.compare && !a.quiet)
		main_warn_unused(&a);
	if (!a.ro.threads)
		a.ro.threads = pool_cpu_count();
	a.wo.threads = a.ro.threads;
	rc = a.compare ? main_compare(&a) : main_run(&a);
	if (rc == PN_EXIT_INTERRUPTED && !a.quiet)
		fprintf(stderr, "penumbra: interrupted; no output written\n");
	return rc;
}
