/* compare.h: differences between two images, and their heat map [cmp_]. */
#ifndef PENUMBRA_COMPARE_H
#define PENUMBRA_COMPARE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "image.h"

/* What to compare and how. */
typedef struct cmp_opts {
	/* The channel compared, by its EXR name: NULL or "RGB" for the beauty
	 * (R G B together), "R" "G" "B", "V", "albedo" or "albedo.R" .G .B,
	 * "N" or "N.X" .Y .Z, "Z". Both images must hold it. */
	const char *channel;
	/* Pixels whose mask R is below 0.5 are left out; NULL compares all. */
	const img *mask;
	/* A pixel differs when the largest absolute difference of its
	 * components exceeds this. */
	double threshold;
	/* Heat map: the difference shown at the top of the ramp; 0 or less
	 * uses the largest difference of the images. */
	double heat_max;
} cmp_opts;

/* Numbers of one comparison. Differences are b - a, taken per component of
 * the compared pixels; components holding NaN or an infinity in either
 * image are not in the sums, and their pixels count as differing. */
typedef struct cmp_result {
	int width, height;
	char channel[16];     /* the channel compared */
	int components;       /* components per pixel of that channel: 1 or 3 */
	long pixels;          /* pixels compared (not masked out) */
	long masked;          /* pixels left out by the mask */
	long nonfinite;       /* compared pixels with a NaN or infinity in a or b (but the
			       * same infinity in both, which counts as equal) */
	double rmse;          /* root of the mean squared difference */
	double psnr;          /* 20 log10(1 / rmse) in dB: peak 1.0, meant for linear
				 images in [0, 1]; +inf when the images are equal */
	double mean_abs;      /* mean absolute difference */
	double max_abs;       /* largest absolute difference */
	int max_x, max_y;     /* a pixel where it occurs (-1 when none compared) */
	double threshold;     /* as in the options */
	long over;            /* pixels that differ by more than the threshold */
	double share_over;    /* over / pixels (0 when no pixel is compared) */
} cmp_result;

/* Options with the defaults: RGB, no mask, threshold 0.01, heat map scaled
 * to the largest difference. */
cmp_opts cmp_defaults(void);

/* True when name is a channel cmp_opts.channel accepts. */
bool cmp_channel_known(const char *name);

/* Compares a with b. Different sizes, a channel either image lacks, or a
 * mask of another size are errors: -1 with a message in err; 0 on success. */
int cmp_images(const img *a, const img *b, const cmp_opts *o, cmp_result *r, char *err, size_t errlen);

/* Writes to png_path an 8-bit PNG heat map of |b - a| per pixel (the largest
 * over the compared components), through img_write, so nothing is left at
 * png_path on failure. Ramp ("hot"): with t = |d| / heat_max clamped to
 * [0, 1], the sRGB-encoded colour is (3t, 3t - 1, 3t - 2) clamped to [0, 1]:
 * black, red, yellow, white. Masked-out pixels are dark blue (0, 0, 0.25),
 * pixels with a NaN or infinity magenta (1, 0, 1). 0, or -1 with a message. */
int cmp_heatmap(const img *a, const img *b, const cmp_opts *o, const char *png_path, char *err,
		size_t errlen);

/* Prints the result, one "name: value" line per number. */
void cmp_print(const cmp_result *r, FILE *f);

#endif
