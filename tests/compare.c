/* tests/compare.c: image comparison on images of known differences, and the heat map. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <png.h>

#include "compare.h"
#include "tap.h"

#define W 4
#define H 2

/* Image a: every component 0.5. */
static img *flat(unsigned channels)
{
	img *im = img_new(W, H, channels);
	for (int i = 0; i < W * H * 3; i++)
		im->rgb[i] = 0.5f;
	return im;
}

/* Image b: a with three components changed by amounts exact in binary:
 * pixel 0 R +0.125, pixel 3 G -0.25, pixel 5 (x 1, y 1) B +0.375. */
static img *changed(void)
{
	img *im = flat(IMG_RGB);
	im->rgb[0] += 0.125f;
	im->rgb[3 * 3 + 1] -= 0.25f;
	im->rgb[3 * 5 + 2] += 0.375f;
	return im;
}

/* The numbers of a comparison of the two test images. */
static void test_numbers(void)
{
	img *a = flat(IMG_RGB), *b = changed();
	cmp_opts o = cmp_defaults();
	cmp_result r;
	char err[256];
	o.threshold = 0.2;
	tap_ok(cmp_images(a, b, &o, &r, err, sizeof err) == 0, "two 4x2 images compare");
	double sumsq = 0.125 * 0.125 + 0.25 * 0.25 + 0.375 * 0.375; /* 0.21875 over 24 components */
	tap_close(r.rmse, sqrt(sumsq / 24), 1e-12, "RMSE is sqrt(0.21875 / 24) = 0.0954703");
	tap_close(r.psnr, 20.4026318, 1e-8, "PSNR is -20 log10(RMSE) = 20.4026318 dB (peak 1.0)");
	tap_close(r.mean_abs, 0.75 / 24, 1e-12, "mean |d| is 0.75 / 24");
	tap_ok(r.max_abs == 0.375 && r.max_x == 1 && r.max_y == 1, "max |d| is 0.375 at (1, 1)");
	tap_ok(r.pixels == 8 && r.over == 2 && r.share_over == 0.25, "2 of 8 pixels differ by more than 0.2");
	o.channel = "G";
	cmp_images(a, b, &o, &r, err, sizeof err);
	tap_close(r.rmse, sqrt(0.0625 / 8), 1e-12, "channel G alone: RMSE sqrt(0.0625 / 8)");
	tap_ok(r.max_abs == 0.25 && r.max_x == 3 && r.max_y == 0 && r.components == 1,
	       "channel G alone: max 0.25 at (3, 0), one component");
	cmp_result same;
	cmp_images(a, a, &o, &same, err, sizeof err);
	tap_ok(same.rmse == 0 && isinf(same.psnr) && same.over == 0 && same.max_abs == 0,
	       "an image against itself: RMSE 0, PSNR inf");
	img_free(a);
	img_free(b);
}

/* A mask leaves pixels out of the numbers. */
static void test_mask(void)
{
	img *a = flat(IMG_RGB), *b = changed(), *mask = img_new(W, H, IMG_RGB);
	for (int i = 0; i < W * H; i++)
		mask->rgb[3 * i] = i == 5 ? 0.0f : 1.0f;
	cmp_opts o = cmp_defaults();
	o.mask = mask;
	cmp_result r;
	char err[256];
	int rc = cmp_images(a, b, &o, &r, err, sizeof err);
	tap_ok(rc == 0 && r.pixels == 7 && r.masked == 1, "the mask leaves out pixel (1, 1)");
	tap_close(r.rmse, sqrt((0.125 * 0.125 + 0.25 * 0.25) / 21), 1e-12, "masked RMSE over 21 components");
	tap_ok(r.max_abs == 0.25, "masked max |d| is 0.25");
	for (int i = 0; i < W * H; i++)
		mask->rgb[3 * i] = 0;
	tap_ok(cmp_images(a, b, &o, &r, err, sizeof err) == -1 && strstr(err, "no pixel"),
	       "a mask leaving nothing is an error: %s", err);
	img *small = img_new(2, 2, IMG_RGB);
	o.mask = small;
	tap_ok(cmp_images(a, b, &o, &r, err, sizeof err) == -1 && strstr(err, "mask"),
	       "a mask of another size is an error: %s", err);
	img_free(small);
	img_free(mask);
	img_free(a);
	img_free(b);
}

/* Errors: sizes, channels; and non-finite values. */
static void test_errors(void)
{
	img *a = flat(IMG_RGB), *b = changed(), *c = img_new(W + 1, H, IMG_RGB);
	img *v = flat(IMG_RGB | IMG_VIS);
	cmp_opts o = cmp_defaults();
	cmp_result r;
	char err[256];
	tap_ok(cmp_images(a, c, &o, &r, err, sizeof err) == -1 && strstr(err, "4x2 and 5x2"),
	       "different sizes: %s", err);
	o.channel = "V";
	tap_ok(cmp_images(a, v, &o, &r, err, sizeof err) == -1 && strstr(err, "first image has no channel V"),
	       "a missing channel: %s", err);
	o.channel = "Q";
	tap_ok(cmp_images(a, b, &o, &r, err, sizeof err) == -1 && strstr(err, "unknown channel 'Q'"),
	       "an unknown channel: %s", err);
	tap_ok(cmp_channel_known("albedo.G") && cmp_channel_known("N") && !cmp_channel_known("Q") &&
		       !cmp_channel_known(NULL),
	       "cmp_channel_known");
	o.channel = NULL;
	b->rgb[3 * 6] = NAN;
	int rc = cmp_images(a, b, &o, &r, err, sizeof err);
	tap_ok(rc == 0 && r.nonfinite == 1 && r.over == 4, "a NaN pixel counts as differing (threshold 0.01)");
	tap_close(r.rmse, sqrt(0.21875 / 23), 1e-12, "the NaN component is left out of the RMSE");
	a->rgb[3 * 2 + 1] = b->rgb[3 * 2 + 1] = INFINITY;
	rc = cmp_images(a, b, &o, &r, err, sizeof err);
	tap_ok(rc == 0 && r.nonfinite == 1 && r.over == 4,
	       "the same infinity in both images is no difference (a Z channel's background)");
	b->rgb[3 * 2 + 1] = -INFINITY;
	rc = cmp_images(a, b, &o, &r, err, sizeof err);
	tap_ok(rc == 0 && r.nonfinite == 2 && r.over == 5, "opposite infinities differ");
	img_free(a);
	img_free(b);
	img_free(c);
	img_free(v);
}

/* Reads an 8-bit RGB PNG with libpng's simplified reader. */
static unsigned char *read_png(const char *file, int *w, int *h)
{
	png_image pi;
	memset(&pi, 0, sizeof pi);
	pi.version = PNG_IMAGE_VERSION;
	if (!png_image_begin_read_from_file(&pi, file))
		return NULL;
	pi.format = PNG_FORMAT_RGB;
	unsigned char *px = malloc(PNG_IMAGE_SIZE(pi));
	if (!png_image_finish_read(&pi, NULL, px, 0, NULL)) {
		free(px);
		return NULL;
	}
	*w = (int)pi.width, *h = (int)pi.height;
	return px;
}

/* True when pixel i of px has the given 8-bit colour. */
static bool rgb_is(const unsigned char *px, int i, int r, int g, int b)
{
	return px[3 * i] == r && px[3 * i + 1] == g && px[3 * i + 2] == b;
}

/* The heat map: colours of the documented ramp, marks, and its scale. */
static void test_heatmap(const char *file)
{
	img *a = flat(IMG_RGB), *b = changed(), *mask = img_new(W, H, IMG_RGB);
	cmp_opts o = cmp_defaults();
	char err[256];
	int w = 0, h = 0;
	tap_ok(cmp_heatmap(a, b, &o, file, err, sizeof err) == 0, "heat map written");
	unsigned char *px = read_png(file, &w, &h);
	tap_ok(px && w == W && h == H, "libpng reads the heat map, 4x2");
	tap_ok(px && rgb_is(px, 5, 255, 255, 255) && rgb_is(px, 1, 0, 0, 0), "largest difference white, none black");
	tap_ok(px && rgb_is(px, 0, 255, 0, 0) && rgb_is(px, 3, 255, 255, 0),
	       "a third of the largest is red, two thirds yellow");
	free(px);
	o.heat_max = 0.75;
	for (int i = 0; i < W * H; i++)
		mask->rgb[3 * i] = i == 3 ? 0.0f : 1.0f;
	o.mask = mask;
	b->rgb[3 * 7 + 1] = INFINITY;
	int rc = cmp_heatmap(a, b, &o, file, err, sizeof err);
	px = rc == 0 ? read_png(file, &w, &h) : NULL;
	tap_ok(px && rgb_is(px, 5, 255, 128, 0) && rgb_is(px, 0, 128, 0, 0),
	       "heat_max 0.75: 0.375 is (255, 128, 0), 0.125 is (128, 0, 0)");
	tap_ok(px && rgb_is(px, 3, 0, 0, 64) && rgb_is(px, 7, 255, 0, 255),
	       "masked pixel dark blue, infinite one magenta");
	free(px);
	img *c = img_new(1, 1, IMG_RGB);
	tap_ok(cmp_heatmap(a, c, &o, file, err, sizeof err) == -1, "heat map of different sizes fails");
	img_free(c);
	img_free(mask);
	img_free(a);
	img_free(b);
}

/* Images written as PFM and read back compare as in memory; cmp_print's lines. */
static void test_files_and_print(const char *pa, const char *pb)
{
	img *a = flat(IMG_RGB), *b = changed();
	img_write_opts wo = { 0 };
	char err[256];
	int rc = img_write(a, pa, &wo, err, sizeof err) | img_write(b, pb, &wo, err, sizeof err);
	img *ra = rc ? NULL : img_read(pa, NULL, err, sizeof err);
	img *rb = rc ? NULL : img_read(pb, NULL, err, sizeof err);
	cmp_opts o = cmp_defaults();
	cmp_result r = { 0 };
	rc = ra && rb ? cmp_images(ra, rb, &o, &r, err, sizeof err) : -1;
	tap_close(rc == 0 ? r.rmse : -1, sqrt(0.21875 / 24), 1e-12, "PFM files read back compare the same");
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);
	cmp_print(&r, f);
	fclose(f);
	tap_ok(text && strstr(text, "rmse: 0.0954703\n") && strstr(text, "psnr: 20.40 dB (peak 1.0)\n") &&
		       strstr(text, "max_abs: 0.375 at 1,1\n") &&
		       strstr(text, "over_threshold: 37.5000% (3 pixels over 0.01)\n"),
	       "cmp_print prints rmse, psnr, max_abs, over_threshold");
	if (text && !strstr(text, "rmse: 0.0954703"))
		tap_diag("%s", text);
	free(text);
	img_free(ra);
	img_free(rb);
	img_free(a);
	img_free(b);
}

int main(void)
{
	char dir[] = "compare-test.XXXXXX", f1[64], f2[64], f3[64];
	if (!mkdtemp(dir)) {
		printf("Bail out! cannot create a directory here: %s\n", strerror(errno));
		return 1;
	}
	snprintf(f1, sizeof f1, "%s/heat.png", dir);
	snprintf(f2, sizeof f2, "%s/a.pfm", dir);
	snprintf(f3, sizeof f3, "%s/b.pfm", dir);
	test_numbers();
	test_mask();
	test_errors();
	test_heatmap(f1);
	test_files_and_print(f2, f3);
	unlink(f1), unlink(f2), unlink(f3);
	rmdir(dir);
	return tap_done();
}
