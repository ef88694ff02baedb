/* compare.c: differences between two images, and their heat map. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "compare.h"
#include "io_png.h"

/* A channel cmp_opts.channel may name: components first .. first+count-1 of
 * an image channel. */
typedef struct cmp_channel {
	const char *name;
	unsigned channel;
	int first, count;
} cmp_channel;

static const cmp_channel cmp_channels[] = {
	{ "RGB", IMG_RGB, 0, 3 },       { "R", IMG_RGB, 0, 1 },
	{ "G", IMG_RGB, 1, 1 },         { "B", IMG_RGB, 2, 1 },
	{ "V", IMG_VIS, 0, 1 },         { "albedo", IMG_ALBEDO, 0, 3 },
	{ "albedo.R", IMG_ALBEDO, 0, 1 }, { "albedo.G", IMG_ALBEDO, 1, 1 },
	{ "albedo.B", IMG_ALBEDO, 2, 1 }, { "N", IMG_NORMAL, 0, 3 },
	{ "N.X", IMG_NORMAL, 0, 1 },    { "N.Y", IMG_NORMAL, 1, 1 },
	{ "N.Z", IMG_NORMAL, 2, 1 },    { "Z", IMG_DEPTH, 0, 1 },
};

/* The compared components of one image: pixel i, component k is
 * base[i * stride + k], k < count. */
typedef struct cmp_view {
	const float *base;
	int stride, count;
} cmp_view;

/* Everything one comparison reads: both views and the mask. */
typedef struct cmp_setup {
	const cmp_channel *ch;
	cmp_view a, b;
	const img *mask;
	size_t npix;
} cmp_setup;

/* The difference of one pixel: its largest absolute component difference,
 * the sums over its finite components, and whether any was not finite. */
typedef struct cmp_pixel {
	double max_abs, sum_sq, sum_abs;
	int finite_count;
	bool nonfinite;
} cmp_pixel;

/* Options with the defaults. */
cmp_opts cmp_defaults(void)
{
	return (cmp_opts){ .channel = NULL, .mask = NULL, .threshold = 0.01, .heat_max = 0 };
}

/* The table entry of a channel name (NULL means RGB); NULL when unknown. */
static const cmp_channel *cmp_find_channel(const char *name)
{
	if (!name)
		name = "RGB";
	for (size_t i = 0; i < sizeof cmp_channels / sizeof cmp_channels[0]; i++)
		if (strcmp(cmp_channels[i].name, name) == 0)
			return &cmp_channels[i];
	return NULL;
}

/* True when name is a channel cmp_opts.channel accepts. */
bool cmp_channel_known(const char *name)
{
	return name && cmp_find_channel(name) != NULL;
}

/* The view of one channel of im. */
static cmp_view cmp_view_of(const img *im, const cmp_channel *ch)
{
	int stride = img_channel_components(ch->channel);
	return (cmp_view){ img_channel_data(im, ch->channel) + ch->first, stride, ch->count };
}

/* Checks sizes, channel and mask, and fills in the setup; -1 with a message. */
static int cmp_prepare(const img *a, const img *b, const cmp_opts *o, cmp_setup *s, char *err,
		       size_t errlen)
{
	const char *name = o && o->channel ? o->channel : "RGB";
	if (!a || !b) {
		snprintf(err, errlen, "no image to compare");
		return -1;
	}
	if (a->width != b->width || a->height != b->height) {
		snprintf(err, errlen, "the images differ in size: %dx%d and %dx%d", a->width, a->height,
			 b->width, b->height);
		return -1;
	}
	if (!(s->ch = cmp_find_channel(name))) {
		snprintf(err, errlen, "unknown channel '%s' (RGB, R, G, B, V, albedo[.R|.G|.B], "
			 "N[.X|.Y|.Z], Z)", name);
		return -1;
	}
	if (!img_channel_data(a, s->ch->channel) || !img_channel_data(b, s->ch->channel)) {
		snprintf(err, errlen, "the %s image has no channel %s",
			 img_channel_data(a, s->ch->channel) ? "second" : "first", name);
		return -1;
	}
	s->mask = o ? o->mask : NULL;
	if (s->mask && (s->mask->width != a->width || s->mask->height != a->height || !s->mask->rgb)) {
		snprintf(err, errlen, "the mask is %dx%d, the images %dx%d", s->mask->width,
			 s->mask->height, a->width, a->height);
		return -1;
	}
	s->a = cmp_view_of(a, s->ch);
	s->b = cmp_view_of(b, s->ch);
	s->npix = (size_t)a->width * (size_t)a->height;
	return 0;
}

/* True when the mask leaves pixel i in the comparison. */
static bool cmp_in_mask(const cmp_setup *s, size_t i)
{
	return !s->mask || s->mask->rgb[3 * i] >= 0.5f;
}

/* The difference b - a of pixel i. */
static cmp_pixel cmp_diff_pixel(const cmp_setup *s, size_t i)
{
	cmp_pixel p = { 0 };
	for (int k = 0; k < s->a.count; k++) {
		double va = s->a.base[i * (size_t)s->a.stride + (size_t)k];
		double vb = s->b.base[i * (size_t)s->b.stride + (size_t)k];
		if (isinf(va) && va == vb)
			continue; /* the same infinity (a Z channel's background): no difference */
		if (!isfinite(va) || !isfinite(vb)) {
			p.nonfinite = true;
			continue;
		}
		double d = fabs(vb - va);
		p.sum_sq += d * d;
		p.sum_abs += d;
		p.finite_count++;
		if (d > p.max_abs)
			p.max_abs = d;
	}
	return p;
}

/* Adds one compared pixel to the result and the running sums. */
static void cmp_add_pixel(cmp_result *r, const cmp_pixel *p, size_t i, int width, double sums[3])
{
	r->pixels++;
	sums[0] += p->sum_sq;
	sums[1] += p->sum_abs;
	sums[2] += p->finite_count;
	if (p->nonfinite)
		r->nonfinite++;
	if (p->nonfinite || p->max_abs > r->threshold)
		r->over++;
	if (p->max_abs > r->max_abs || r->max_x < 0) {
		r->max_abs = p->max_abs;
		r->max_x = (int)(i % (size_t)width);
		r->max_y = (int)(i / (size_t)width);
	}
}

/* Turns the sums into the means, RMSE, PSNR and share. */
static void cmp_finish(cmp_result *r, const double sums[3])
{
	double n = sums[2];
	r->rmse = n > 0 ? sqrt(sums[0] / n) : 0;
	r->mean_abs = n > 0 ? sums[1] / n : 0;
	r->psnr = r->rmse > 0 ? -20.0 * log10(r->rmse) : INFINITY;
	r->share_over = r->pixels > 0 ? (double)r->over / (double)r->pixels : 0;
}

/* Compares a with b. */
int cmp_images(const img *a, const img *b, const cmp_opts *o, cmp_result *r, char *err, size_t errlen)
{
	cmp_setup s;
	if (cmp_prepare(a, b, o, &s, err, errlen) != 0)
		return -1;
	*r = (cmp_result){ .width = a->width, .height = a->height, .components = s.ch->count,
			   .max_x = -1, .max_y = -1, .threshold = o ? o->threshold : 0.01 };
	snprintf(r->channel, sizeof r->channel, "%s", s.ch->name);
	double sums[3] = { 0, 0, 0 };
	for (size_t i = 0; i < s.npix; i++) {
		if (!cmp_in_mask(&s, i)) {
			r->masked++;
			continue;
		}
		cmp_pixel p = cmp_diff_pixel(&s, i);
		cmp_add_pixel(r, &p, i, a->width, sums);
	}
	if (r->pixels == 0) {
		snprintf(err, errlen, "the mask leaves no pixel to compare");
		return -1;
	}
	cmp_finish(r, sums);
	return 0;
}

/* The linear value whose 8-bit sRGB code is that of the encoded value e in
 * [0, 1], so that the PNG writer stores exactly round(255 e). */
static float cmp_display(double e)
{
	e = e < 0 ? 0 : e > 1 ? 1 : e;
	return (float)io_png_srgb_decode(lround(255.0 * e) / 255.0);
}

/* Colours heat map pixel i: the ramp at t, or the marks for masked-out and
 * non-finite pixels. */
static void cmp_colour(float *px, bool masked, bool nonfinite, double t)
{
	if (masked) {
		px[0] = px[1] = cmp_display(0), px[2] = cmp_display(0.25);
		return;
	}
	if (nonfinite) {
		px[0] = px[2] = cmp_display(1), px[1] = cmp_display(0);
		return;
	}
	t = t < 0 ? 0 : t > 1 ? 1 : t;
	px[0] = cmp_display(3 * t);
	px[1] = cmp_display(3 * t - 1);
	px[2] = cmp_display(3 * t - 2);
}

/* The difference shown at the top of the ramp: heat_max, or the largest difference. */
static double cmp_heat_scale(const cmp_setup *s, const cmp_opts *o)
{
	if (o && o->heat_max > 0)
		return o->heat_max;
	double top = 0;
	for (size_t i = 0; i < s->npix; i++)
		if (cmp_in_mask(s, i)) {
			cmp_pixel p = cmp_diff_pixel(s, i);
			top = p.max_abs > top ? p.max_abs : top;
		}
	return top;
}

/* Writes the heat map of |b - a| to png_path. */
int cmp_heatmap(const img *a, const img *b, const cmp_opts *o, const char *png_path, char *err,
		size_t errlen)
{
	cmp_setup s;
	if (cmp_prepare(a, b, o, &s, err, errlen) != 0)
		return -1;
	img *heat = img_new(a->width, a->height, IMG_RGB);
	if (!heat) {
		snprintf(err, errlen, "out of memory");
		return -1;
	}
	double scale = cmp_heat_scale(&s, o);
	for (size_t i = 0; i < s.npix; i++) {
		bool in = cmp_in_mask(&s, i);
		cmp_pixel p = in ? cmp_diff_pixel(&s, i) : (cmp_pixel){ 0 };
		cmp_colour(heat->rgb + 3 * i, !in, p.nonfinite, scale > 0 ? p.max_abs / scale : 0);
	}
	img_write_opts wo = { .half = false, .exposure = 0 };
	int rc = img_write(heat, png_path, &wo, err, errlen);
	img_free(heat);
	return rc;
}

/* Prints the result, one "name: value" line per number. */
void cmp_print(const cmp_result *r, FILE *f)
{
	fprintf(f, "channel: %s\n", r->channel);
	fprintf(f, "size: %dx%d\n", r->width, r->height);
	fprintf(f, "pixels: %ld\n", r->pixels);
	fprintf(f, "masked: %ld\n", r->masked);
	fprintf(f, "nonfinite: %ld\n", r->nonfinite);
	fprintf(f, "rmse: %.6g\n", r->rmse);
	if (isinf(r->psnr))
		fprintf(f, "psnr: inf dB (peak 1.0)\n");
	else
		fprintf(f, "psnr: %.2f dB (peak 1.0)\n", r->psnr);
	fprintf(f, "mean_abs: %.6g\n", r->mean_abs);
	fprintf(f, "max_abs: %.6g at %d,%d\n", r->max_abs, r->max_x, r->max_y);
	fprintf(f, "over_threshold: %.4f%% (%ld pixels over %g)\n", 100.0 * r->share_over, r->over,
		r->threshold);
}
