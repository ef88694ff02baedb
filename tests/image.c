/* tests/image.c: the EXR, PNG and PFM writers, read back through OpenEXRCore and
 * libpng themselves, img_read, and the failures of img_write. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openexr.h>
#include <png.h>

#include "image.h"
#include "tap.h"

#define W 29
#define H 37 /* more than one 16-line ZIP chunk */

static char dir[64];   /* the private directory of this run */
static char path[256]; /* scratch path buffer */

/* A path inside the private directory. */
static const char *in_dir(const char *name)
{
	snprintf(path, sizeof path, "%s/%s", dir, name);
	return path;
}

/* A reproducible pseudo-random number in [0, 1) from a counter. */
static double hash01(uint32_t i)
{
	i ^= i >> 16, i *= 0x7feb352d, i ^= i >> 15, i *= 0x846ca68b, i ^= i >> 16;
	return i / 4294967296.0;
}

/* An image with every channel, filled with values of varied sign and size. */
static img *sample_image(unsigned channels)
{
	img *im = img_new(W, H, channels);
	for (int i = 0; i < W * H * 3; i++) {
		if (im->rgb)
			im->rgb[i] = (float)(hash01(i) * 1.2 - 0.1);
		if (im->albedo)
			im->albedo[i] = (float)hash01(i + 100000);
		if (im->normal)
			im->normal[i] = (float)(hash01(i + 200000) * 2 - 1);
	}
	for (int i = 0; i < W * H; i++) {
		if (im->vis)
			im->vis[i] = (float)hash01(i + 300000);
		if (im->depth)
			im->depth[i] = (float)(1 + 1000 * hash01(i + 400000));
	}
	return im;
}

/* How many floats of n differ from the reference beyond tol(ref). */
static int count_off(const float *got, const float *want, size_t n, bool half)
{
	int bad = 0;
	for (size_t i = 0; i < n; i++) {
		double tol = half ? fmax(fabs(want[i]) * ldexp(1, -11), ldexp(1, -24)) : 0;
		if (!(fabs((double)got[i] - want[i]) <= tol))
			bad++;
	}
	return bad;
}

/* The channel names and types of an EXR file, through OpenEXRCore directly. */
static int exr_channels(const char *file, char *names, size_t n, exr_pixel_type_t *type,
			exr_compression_t *comp)
{
	exr_context_t ctx;
	const exr_attr_chlist_t *cl;
	exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
	if (exr_start_read(&ctx, file, &init) != EXR_ERR_SUCCESS)
		return -1;
	int rc = exr_get_channels(ctx, 0, &cl) == EXR_ERR_SUCCESS &&
			 exr_get_compression(ctx, 0, comp) == EXR_ERR_SUCCESS ? 0 : -1;
	names[0] = 0;
	for (int i = 0; rc == 0 && i < cl->num_channels; i++) {
		snprintf(names + strlen(names), n - strlen(names), "%s%s", i ? " " : "",
			 cl->entries[i].name.str);
		if (i > 0 && cl->entries[i].pixel_type != *type)
			rc = -1;
		*type = cl->entries[i].pixel_type;
	}
	exr_finish(&ctx);
	return rc;
}

/* One channel of an EXR file as floats, decoded by OpenEXRCore directly. */
static float *exr_channel_values(const char *file, const char *name)
{
	exr_context_t ctx;
	exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
	int32_t lines;
	float *out = calloc(W * H, sizeof *out);
	if (exr_start_read(&ctx, file, &init) != EXR_ERR_SUCCESS)
		return free(out), NULL;
	exr_get_scanlines_per_chunk(ctx, 0, &lines);
	exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
	int ok = 1;
	for (int y = 0; y < H && ok; y += lines) {
		exr_chunk_info_t ci;
		ok = exr_read_scanline_chunk_info(ctx, 0, y, &ci) == EXR_ERR_SUCCESS &&
		     (y ? exr_decoding_update(ctx, 0, &ci, &dec) : exr_decoding_initialize(ctx, 0, &ci, &dec)) ==
			     EXR_ERR_SUCCESS;
		for (int c = 0; ok && c < dec.channel_count; c++) {
			bool want = strcmp(dec.channels[c].channel_name, name) == 0;
			dec.channels[c].decode_to_ptr = want ? (uint8_t *)(out + y * W) : NULL;
			dec.channels[c].user_pixel_stride = 4;
			dec.channels[c].user_line_stride = 4 * W;
			dec.channels[c].user_bytes_per_element = 4;
			dec.channels[c].user_data_type = EXR_PIXEL_FLOAT;
		}
		if (ok && y == 0)
			ok = exr_decoding_choose_default_routines(ctx, 0, &dec) == EXR_ERR_SUCCESS;
		ok = ok && exr_decoding_run(ctx, 0, &dec) == EXR_ERR_SUCCESS;
	}
	exr_decoding_destroy(ctx, &dec);
	exr_finish(&ctx);
	if (!ok)
		return free(out), NULL;
	return out;
}

/* Component k of one channel of im, as a plain array of W*H floats. */
static float *plane(const img *im, unsigned channel, int k)
{
	int nc = img_channel_components(channel);
	const float *src = img_channel_data(im, channel);
	float *out = malloc(W * H * sizeof *out);
	for (int i = 0; i < W * H; i++)
		out[i] = src[i * nc + k];
	return out;
}

/* Checks one channel of an EXR file, decoded by OpenEXRCore, against im. */
static void check_exr_channel(const char *file, const char *name, const img *im, unsigned ch, int k,
			      bool half)
{
	float *got = exr_channel_values(file, name), *want = plane(im, ch, k);
	int bad = got ? count_off(got, want, W * H, half) : -1;
	tap_ok(bad == 0, "EXR %s %s: OpenEXRCore reads back %s values (%d off)", half ? "half" : "float",
	       name, half ? "half-precision" : "identical", bad);
	free(got);
	free(want);
}

/* The EXR writer, in float and half, checked with OpenEXRCore and img_read. */
static void test_exr(bool half)
{
	const char *all = "B G N.X N.Y N.Z R V Z albedo.B albedo.G albedo.R";
	static const struct { const char *name; unsigned ch; int k; } chans[] = {
		{ "R", IMG_RGB, 0 }, { "G", IMG_RGB, 1 }, { "B", IMG_RGB, 2 }, { "V", IMG_VIS, 0 },
		{ "albedo.R", IMG_ALBEDO, 0 }, { "albedo.B", IMG_ALBEDO, 2 }, { "N.X", IMG_NORMAL, 0 },
		{ "N.Z", IMG_NORMAL, 2 }, { "Z", IMG_DEPTH, 0 },
	};
	char err[512], names[256];
	unsigned every = IMG_RGB | IMG_VIS | IMG_ALBEDO | IMG_NORMAL | IMG_DEPTH;
	img *im = sample_image(every);
	img_write_opts o = { .half = half };
	const char *file = in_dir(half ? "half.exr" : "float.exr");
	char fname[256];
	snprintf(fname, sizeof fname, "%s", file);
	tap_ok(img_write(im, fname, &o, err, sizeof err) == 0, "EXR %s written", half ? "half" : "float");
	exr_pixel_type_t type = EXR_PIXEL_LAST_TYPE;
	exr_compression_t comp = EXR_COMPRESSION_LAST_TYPE;
	int rc = exr_channels(fname, names, sizeof names, &type, &comp);
	tap_ok(rc == 0 && strcmp(names, all) == 0, "EXR channels are %s (got %s)", all, names);
	tap_ok(type == (half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT) && comp == EXR_COMPRESSION_ZIP,
	       "EXR channels are %s, ZIP compressed", half ? "half" : "float");
	for (size_t i = 0; i < sizeof chans / sizeof chans[0]; i++)
		check_exr_channel(fname, chans[i].name, im, chans[i].ch, chans[i].k, half);
	img *back = img_read(fname, NULL, err, sizeof err);
	tap_ok(back && back->channels == every, "img_read finds every channel in the EXR");
	int bad = back ? count_off(back->rgb, im->rgb, W * H * 3, half) +
				 count_off(back->vis, im->vis, W * H, half) +
				 count_off(back->albedo, im->albedo, W * H * 3, half) +
				 count_off(back->normal, im->normal, W * H * 3, half) +
				 count_off(back->depth, im->depth, W * H, half)
		       : -1;
	tap_ok(bad == 0, "img_read of the %s EXR matches every channel (%d off)", half ? "half" : "float", bad);
	img_free(back);
	img_free(im);
}

/* The bytes of a whole file into *len (malloc'd), NULL when it cannot be read. */
static unsigned char *file_bytes(const char *file, size_t *len)
{
	FILE *f = fopen(file, "rb");
	unsigned char *buf = NULL;
	long n = -1;
	if (f && fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0 &&
	    (buf = malloc((size_t)n + 1)) && fread(buf, 1, (size_t)n, f) != (size_t)n) {
		free(buf);
		buf = NULL;
	}
	if (f)
		fclose(f);
	*len = n < 0 ? 0 : (size_t)n;
	return buf;
}

/* Chunks compressed in 1, 2, 3 or 8 threads (one round of chunks or several,
 * a last chunk of fewer lines) give the same bytes, which read back exactly. */
static void test_exr_threads(bool half)
{
	enum { TW = 61, TH = 403 }; /* 26 chunks of 16 lines, the last of 3 */
	static const int threads[] = { 1, 2, 3, 8 };
	unsigned every = IMG_RGB | IMG_VIS | IMG_ALBEDO | IMG_NORMAL | IMG_DEPTH;
	img *im = img_new(TW, TH, every);
	for (int i = 0; i < TW * TH * 3; i++) {
		im->rgb[i] = (float)(i % 977 < 300 ? 0.25 : hash01(i));
		im->albedo[i] = (float)hash01(i + 7);
		im->normal[i] = (float)(2 * hash01(i + 11) - 1);
	}
	for (int i = 0; i < TW * TH; i++)
		im->vis[i] = (float)hash01(i + 13), im->depth[i] = (float)(1 + 100 * hash01(i + 17));
	char err[512], file[256];
	unsigned char *first = NULL;
	size_t first_len = 0;
	int differ = 0, wrote = 0;
	for (size_t k = 0; k < sizeof threads / sizeof threads[0]; k++) {
		img_write_opts o = { .half = half, .threads = threads[k] };
		snprintf(file, sizeof file, "%s", in_dir("threads.exr"));
		wrote += img_write(im, file, &o, err, sizeof err) == 0;
		size_t len;
		unsigned char *got = file_bytes(file, &len);
		if (!first)
			first = got, first_len = len;
		else
			differ += !got || len != first_len || memcmp(got, first, len) != 0, free(got);
	}
	tap_ok(wrote == 4 && differ == 0 && first_len > 0,
	       "EXR %s %dx%d: the same %zu bytes from 1, 2, 3 and 8 threads (%d differ)", half ? "half" : "float",
	       TW, TH, first_len, differ);
	img *back = img_read(file, NULL, err, sizeof err);
	int bad = back ? count_off(back->rgb, im->rgb, TW * TH * 3, half) +
				 count_off(back->albedo, im->albedo, TW * TH * 3, half) +
				 count_off(back->normal, im->normal, TW * TH * 3, half) +
				 count_off(back->vis, im->vis, TW * TH, half) + count_off(back->depth, im->depth, TW * TH, half)
		       : -1;
	tap_ok(bad == 0, "EXR %s from 8 threads reads back %s (%d off)", half ? "half" : "float",
	       half ? "to half precision" : "exactly", bad);
	img_free(back);
	free(first);
	img_free(im);
}

/* An EXR of RGB only has exactly R G B, and img_read names missing channels. */
static void test_exr_channels(void)
{
	char err[512], names[128];
	img *im = sample_image(IMG_RGB | IMG_NORMAL | IMG_VIS);
	char file[256];
	snprintf(file, sizeof file, "%s", in_dir("rgbnv.exr"));
	img_write_opts o = { 0 };
	img *rgb = sample_image(IMG_RGB);
	char rgbfile[256];
	snprintf(rgbfile, sizeof rgbfile, "%s", in_dir("rgb.exr"));
	exr_pixel_type_t type;
	exr_compression_t comp;
	int rc = img_write(rgb, rgbfile, &o, err, sizeof err) ||
		 exr_channels(rgbfile, names, sizeof names, &type, &comp);
	tap_ok(rc == 0 && strcmp(names, "B G R") == 0, "an RGB image gives an EXR of B G R only (%s)", names);
	img *back = img_read(rgbfile, NULL, err, sizeof err);
	tap_ok(back && back->channels == IMG_RGB, "img_read of it gives RGB only");
	img_free(back);
	rc = img_write(im, file, &o, err, sizeof err);
	img *n = rc ? NULL : img_read(file, "N", err, sizeof err);
	float *ny = plane(im, IMG_NORMAL, 1), *got = n ? plane(n, IMG_RGB, 1) : NULL;
	tap_ok(n && n->channels == IMG_RGB && got && count_off(got, ny, W * H, false) == 0,
	       "img_read of layer N gives N.X N.Y N.Z as RGB");
	free(got);
	img_free(n);
	img *v = img_read(file, "V", err, sizeof err);
	int bad = v ? 0 : -1;
	for (int i = 0; v && i < W * H; i++)
		bad += v->rgb[3 * i] != im->vis[i] || v->rgb[3 * i + 1] != im->vis[i] || v->rgb[3 * i + 2] != im->vis[i];
	tap_ok(bad == 0, "img_read of channel V gives it as grey RGB (%d off)", bad);
	img_free(v);
	img *none = img_read(file, "albedo", err, sizeof err);
	tap_ok(!none && strstr(err, "'albedo'") && strstr(err, "N.Y"),
	       "img_read of a missing layer fails naming it and the file's channels: %s", err);
	free(ny);
	img_free(rgb);
	img_free(im);
}

/* Encodes one chunk of the Y plane (starting at row, col) with OpenEXRCore. */
static int encode_y(exr_context_t ctx, exr_chunk_info_t *ci, exr_encode_pipeline_t *enc, bool first,
		    const float *y, int row, int col)
{
	if ((first ? exr_encoding_initialize(ctx, 0, ci, enc) : exr_encoding_update(ctx, 0, ci, enc)) != 0)
		return -1;
	enc->channels[0].encode_from_ptr = (const uint8_t *)(y + row * W + col);
	enc->channels[0].user_pixel_stride = 4;
	enc->channels[0].user_line_stride = 4 * W;
	enc->channels[0].user_bytes_per_element = 4;
	enc->channels[0].user_data_type = EXR_PIXEL_FLOAT;
	if (first && exr_encoding_choose_default_routines(ctx, 0, enc) != 0)
		return -1;
	return exr_encoding_run(ctx, 0, enc) == 0 ? 0 : -1;
}

/* Writes with OpenEXRCore a half-float EXR of one channel Y, W x H, whose data
 * window starts at (5, -3), with Y(x, y) = x + 32 y (exact in half), in
 * scanlines or in 16x16 tiles. 0 on success. */
static int write_y_exr(const char *file, bool tiled)
{
	exr_context_t ctx;
	exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
	int part;
	exr_attr_box2i_t dw;
	dw.min.x = 5, dw.min.y = -3, dw.max.x = 5 + W - 1, dw.max.y = -3 + H - 1;
	int ok = exr_start_write(&ctx, file, EXR_WRITE_FILE_DIRECTLY, &init) == EXR_ERR_SUCCESS;
	ok = ok && exr_add_part(ctx, NULL, tiled ? EXR_STORAGE_TILED : EXR_STORAGE_SCANLINE, &part) == 0 &&
	     exr_initialize_required_attr_simple(ctx, part, W, H, EXR_COMPRESSION_ZIP) == 0 &&
	     exr_set_data_window(ctx, part, &dw) == 0 &&
	     exr_add_channel(ctx, part, "Y", EXR_PIXEL_HALF, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == 0 &&
	     (!tiled || exr_set_tile_descriptor(ctx, part, 16, 16, EXR_TILE_ONE_LEVEL, EXR_TILE_ROUND_DOWN) == 0) &&
	     exr_write_header(ctx) == 0;
	float *y = malloc(W * H * sizeof *y);
	for (int i = 0; i < W * H; i++)
		y[i] = (float)(i % W + 32 * (i / W));
	int32_t lines = 16;
	exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
	ok = ok && (tiled || exr_get_scanlines_per_chunk(ctx, part, &lines) == 0);
	bool first = true;
	for (int row = 0; ok && row < H; row += lines)
		for (int col = 0; ok && col < W; col += tiled ? 16 : W) {
			exr_chunk_info_t ci;
			ok = (tiled ? exr_write_tile_chunk_info(ctx, part, col / 16, row / 16, 0, 0, &ci)
				    : exr_write_scanline_chunk_info(ctx, part, dw.min.y + row, &ci)) == 0 &&
			     encode_y(ctx, &ci, &enc, first, y, row, col) == 0;
			first = false;
		}
	exr_encoding_destroy(ctx, &enc);
	free(y);
	return exr_finish(&ctx) == 0 && ok ? 0 : -1;
}

/* EXR files from elsewhere: a grey Y image with an offset data window; a tiled one. */
static void test_foreign_exr(void)
{
	char err[512], file[256];
	snprintf(file, sizeof file, "%s", in_dir("y.exr"));
	img *im = write_y_exr(file, false) == 0 ? img_read(file, NULL, err, sizeof err) : NULL;
	int bad = im && im->width == W && im->height == H ? 0 : -1;
	for (int i = 0; bad >= 0 && i < W * H; i++) {
		float want = (float)(i % W + 32 * (i / W));
		bad += im->rgb[3 * i] != want || im->rgb[3 * i + 1] != want || im->rgb[3 * i + 2] != want;
	}
	tap_ok(bad == 0, "a Y-only EXR with its data window at (5, -3) reads as grey, rows in place (%d off)", bad);
	img_free(im);
	snprintf(file, sizeof file, "%s", in_dir("tiled.exr"));
	int rc = write_y_exr(file, true);
	im = rc == 0 ? img_read(file, NULL, err, sizeof err) : NULL;
	tap_ok(rc == 0 && !im && strstr(err, "a tiled EXR"), "a tiled EXR is refused clearly: %s", err);
	img_free(im);
}

/* A 16-bit PNG (written by libpng, linear) reads through libpng's linear path. */
static void test_png16(void)
{
	char err[512], file[256];
	snprintf(file, sizeof file, "%s", in_dir("deep.png"));
	uint16_t px[W * H * 3];
	for (int i = 0; i < W * H * 3; i++)
		px[i] = (uint16_t)(i * 17 % 65536);
	png_image pi;
	memset(&pi, 0, sizeof pi);
	pi.version = PNG_IMAGE_VERSION;
	pi.width = W, pi.height = H, pi.format = PNG_FORMAT_LINEAR_RGB;
	int ok = png_image_write_to_file(&pi, file, 0, px, 0, NULL);
	img *im = ok ? img_read(file, NULL, err, sizeof err) : NULL;
	int bad = im ? 0 : -1;
	for (int i = 0; im && i < W * H * 3; i++)
		bad += fabs(im->rgb[i] - px[i] / 65535.0) > 1e-6;
	tap_ok(bad == 0, "a 16-bit linear PNG reads back to within 1e-6 (%d off)", bad);
	img_free(im);
}

/* The 8-bit sRGB code of a linear value, computed here from IEC 61966-2-1. */
static double srgb_code(double v)
{
	v = v < 0 ? 0 : v > 1 ? 1 : v;
	double e = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055;
	return 255 * e;
}

/* Reads an 8-bit RGB PNG with libpng's classic reader; reports its sRGB chunk. */
static unsigned char *png_bytes(const char *file, int *w, int *h, bool *srgb, int *depth_type)
{
	FILE *f = fopen(file, "rb");
	if (!f)
		return NULL;
	png_structp p = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
	png_infop info = png_create_info_struct(p);
	unsigned char *volatile px = NULL;
	if (setjmp(png_jmpbuf(p))) {
		png_destroy_read_struct(&p, &info, NULL);
		fclose(f);
		free(px);
		return NULL;
	}
	png_init_io(p, f);
	png_read_info(p, info);
	*w = (int)png_get_image_width(p, info);
	*h = (int)png_get_image_height(p, info);
	int intent;
	*srgb = png_get_sRGB(p, info, &intent) != 0;
	*depth_type = png_get_bit_depth(p, info) * 100 + png_get_color_type(p, info);
	px = malloc((size_t)*w * (size_t)*h * 3);
	for (int y = 0; y < *h; y++)
		png_read_row(p, px + (size_t)y * (size_t)*w * 3, NULL);
	png_read_end(p, NULL);
	png_destroy_read_struct(&p, &info, NULL);
	fclose(f);
	return px;
}

/* The PNG writer at exposure ev, checked with libpng's reader and img_read. */
static void test_png(double ev)
{
	char err[512], file[256];
	snprintf(file, sizeof file, "%s", in_dir(ev == 0 ? "ev0.png" : "ev.png"));
	img *im = sample_image(IMG_RGB);
	im->rgb[0] = NAN, im->rgb[1] = INFINITY, im->rgb[2] = -INFINITY;
	img_write_opts o = { .exposure = ev };
	tap_ok(img_write(im, file, &o, err, sizeof err) == 0, "PNG at %+g EV written", ev);
	int w = 0, h = 0, dt = 0;
	bool srgb = false;
	unsigned char *px = png_bytes(file, &w, &h, &srgb, &dt);
	tap_ok(px && w == W && h == H && dt == 800 + PNG_COLOR_TYPE_RGB && srgb,
	       "libpng reads an 8-bit RGB PNG of %dx%d with an sRGB chunk", W, H);
	int far = 0, exact = 0;
	for (int i = 3; px && i < W * H * 3; i++) {
		double code = srgb_code(im->rgb[i] * exp2(ev));
		far += fabs(px[i] - code) > 1.0;
		exact += px[i] == lround(code);
	}
	tap_ok(px && far == 0 && exact == W * H * 3 - 3,
	       "PNG at %+g EV: every byte is the rounded sRGB code (%d beyond one step, %d exact)", ev, far, exact);
	tap_ok(px && px[0] == 0 && px[1] == 255 && px[2] == 0, "PNG: NaN gives 0, +inf 255, -inf 0");
	img *back = img_read(file, NULL, err, sizeof err);
	int bad = back ? 0 : -1;
	for (int i = 3; back && i < W * H * 3; i++)
		bad += fabs(srgb_code(back->rgb[i]) - srgb_code(im->rgb[i] * exp2(ev))) > 1.0;
	tap_ok(bad == 0, "img_read of the PNG decodes sRGB to within one step (%d off)", bad);
	free(px);
	img_free(back);
	img_free(im);
}

/* Reads a whole small file. */
static size_t slurp(const char *file, unsigned char *buf, size_t n)
{
	FILE *f = fopen(file, "rb");
	if (!f)
		return 0;
	size_t got = fread(buf, 1, n, f);
	fclose(f);
	return got;
}

/* A little-endian float from 4 bytes. */
static float le_float(const unsigned char *b)
{
	uint32_t u = b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
	float v;
	memcpy(&v, &u, 4);
	return v;
}

/* The PFM writer: header, byte order, row order, size; and reading it back. */
static void test_pfm(void)
{
	static unsigned char buf[W * H * 12 + 64];
	char err[512], file[256];
	snprintf(file, sizeof file, "%s", in_dir("out.pfm"));
	img *im = sample_image(IMG_RGB);
	img_write_opts o = { 0 };
	tap_ok(img_write(im, file, &o, err, sizeof err) == 0, "PFM written");
	const char *head = "PF\n29 37\n-1.0\n";
	size_t hl = strlen(head), n = slurp(file, buf, sizeof buf);
	tap_ok(n == hl + W * H * 12 && memcmp(buf, head, hl) == 0, "PFM header is PF 29 37 -1.0, size %zu", n);
	const float *bottom = im->rgb + (size_t)(H - 1) * W * 3, *top = im->rgb;
	tap_ok(le_float(buf + hl) == bottom[0] && le_float(buf + hl + 8) == bottom[2] &&
		       le_float(buf + hl + (size_t)(H - 1) * W * 12 + 4) == top[1],
	       "PFM: little-endian floats, bottom row first");
	img *back = img_read(file, NULL, err, sizeof err);
	tap_ok(back && count_off(back->rgb, im->rgb, W * H * 3, false) == 0, "img_read of the PFM is exact");
	img_free(back);
	img_free(im);
}

/* Writes bytes to a file of the private directory. */
static void put_file(const char *name, const void *data, size_t n)
{
	FILE *f = fopen(in_dir(name), "wb");
	fwrite(data, 1, n, f);
	fclose(f);
}

/* A big-endian grey PFM and malformed PFMs. */
static void test_pfm_input(void)
{
	char err[512];
	unsigned char be[] = { 'P', 'f', '\n', '2', ' ', '1', '\n', '1', '.', '0', '\n',
			       0x3f, 0x80, 0, 0, 0xc0, 0x20, 0, 0 }; /* 1.0, -2.5 */
	put_file("grey.pfm", be, sizeof be);
	img *g = img_read(in_dir("grey.pfm"), NULL, err, sizeof err);
	tap_ok(g && g->width == 2 && g->height == 1 && g->rgb[0] == 1 && g->rgb[2] == 1 &&
		       g->rgb[3] == -2.5f && g->rgb[5] == -2.5f,
	       "a big-endian grey PFM reads as grey RGB");
	img_free(g);
	const char *trunc = "PF\n100 100\n-1\n0123";
	put_file("trunc.pfm", trunc, strlen(trunc));
	g = img_read(in_dir("trunc.pfm"), NULL, err, sizeof err);
	tap_ok(!g && strstr(err, "truncated") && strstr(err, "trunc.pfm"), "truncated PFM: %s", err);
	const char *huge = "PF\n40000 40000\n-1\n";
	put_file("huge.pfm", huge, strlen(huge));
	g = img_read(in_dir("huge.pfm"), NULL, err, sizeof err);
	tap_ok(!g && strstr(err, "width and height"), "PFM of absurd size: %s", err);
	const char *zero = "PF\n1 1\n0\n0123456789ab";
	put_file("zero.pfm", zero, strlen(zero));
	g = img_read(in_dir("zero.pfm"), NULL, err, sizeof err);
	tap_ok(!g && strstr(err, "scale"), "PFM with scale 0: %s", err);
}

/* Corrupt and truncated files of each format, and missing ones. */
static void test_bad_input(void)
{
	static unsigned char buf[1 << 16];
	char err[512];
	img *im = img_read(in_dir("missing.exr"), NULL, err, sizeof err);
	tap_ok(!im && strstr(err, "missing.exr") && strstr(err, strerror(ENOENT)), "missing file: %s", err);
	put_file("junk.png", "hello, world", 12);
	im = img_read(in_dir("junk.png"), NULL, err, sizeof err);
	tap_ok(!im && strstr(err, "not an EXR, PNG or PFM"), "file of unknown content: %s", err);
	size_t n = slurp(in_dir("float.exr"), buf, sizeof buf);
	put_file("cut.exr", buf, n / 2);
	im = img_read(in_dir("cut.exr"), NULL, err, sizeof err);
	tap_ok(n > 0 && !im && strstr(err, "cut.exr"), "truncated EXR fails: %s", err);
	n = slurp(in_dir("ev0.png"), buf, sizeof buf);
	put_file("cut.png", buf, n / 2);
	im = img_read(in_dir("cut.png"), NULL, err, sizeof err);
	tap_ok(n > 0 && !im && strstr(err, "cut.png"), "truncated PNG fails: %s", err);
	im = img_read(in_dir("ev0.png"), "V", err, sizeof err);
	tap_ok(!im && strstr(err, "'V'"), "asking a PNG for channel V fails: %s", err);
	im = img_read(in_dir("ev0.png"), "G", err, sizeof err);
	tap_ok(im && im->rgb[3 * 7] == im->rgb[3 * 7 + 1] && im->rgb[3 * 7 + 2] == im->rgb[3 * 7 + 1],
	       "asking a PNG for channel G gives it as grey");
	img_free(im);
}

/* Number of entries in the private directory. */
static int dir_entries(void)
{
	DIR *d = opendir(dir);
	int n = 0;
	for (struct dirent *e; d && (e = readdir(d));)
		n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
	if (d)
		closedir(d);
	return n;
}

/* Compares a file's content with a string. */
static bool file_is(const char *file, const char *text)
{
	unsigned char buf[64] = { 0 };
	size_t n = slurp(file, buf, sizeof buf - 1);
	return n == strlen(text) && memcmp(buf, text, n) == 0;
}

/* Write errors from a full disk, simulated by a file size limit: nothing is
 * left behind, an existing target is untouched. */
static void test_write_error(const char *name)
{
	char err[512], file[256];
	snprintf(file, sizeof file, "%s", in_dir(name));
	img *im = img_new(128, 128, IMG_RGB);
	for (int i = 0; i < 128 * 128 * 3; i++)
		im->rgb[i] = (float)hash01(i);
	struct rlimit old, small = { 4096, 0 };
	getrlimit(RLIMIT_FSIZE, &old);
	small.rlim_max = old.rlim_max;
	int before = dir_entries();
	img_write_opts o = { 0 };
	setrlimit(RLIMIT_FSIZE, &small);
	int rc = img_write(im, file, &o, err, sizeof err);
	setrlimit(RLIMIT_FSIZE, &old);
	tap_ok(rc == -1 && strstr(err, name) && strstr(err, strerror(EFBIG)), "%s: write error reported: %s", name, err);
	tap_ok(dir_entries() == before && access(file, F_OK) != 0, "%s: nothing left behind", name);
	put_file(name, "precious", 8);
	setrlimit(RLIMIT_FSIZE, &small);
	rc = img_write(im, file, &o, err, sizeof err);
	setrlimit(RLIMIT_FSIZE, &old);
	tap_ok(rc == -1 && file_is(file, "precious") && dir_entries() == before + 1,
	       "%s: an existing file is untouched by a failed write", name);
	unlink(file);
	img_free(im);
}

/* Bad targets: unknown extension, missing or unwritable directory, a directory. */
static void test_bad_targets(void)
{
	char err[512], file[256];
	img *im = sample_image(IMG_RGB);
	img_write_opts o = { 0 };
	int before = dir_entries();
	snprintf(file, sizeof file, "%s", in_dir("out.tiff"));
	tap_ok(img_write(im, file, &o, err, sizeof err) == -1 && strstr(err, "unknown image format") &&
		       strstr(err, "out.tiff") && dir_entries() == before,
	       "unknown extension: %s", err);
	snprintf(file, sizeof file, "%s", in_dir("no/such/dir/out.png"));
	tap_ok(img_write(im, file, &o, err, sizeof err) == -1 && strstr(err, "out.png") &&
		       strstr(err, strerror(ENOENT)),
	       "missing directory: %s", err);
	put_file("plain", "x", 1);
	snprintf(file, sizeof file, "%s", in_dir("plain/out.exr"));
	tap_ok(img_write(im, file, &o, err, sizeof err) == -1 && strstr(err, strerror(ENOTDIR)),
	       "a file where a directory should be: %s", err);
	snprintf(file, sizeof file, "%s", in_dir("sub.pfm"));
	mkdir(file, 0755);
	before = dir_entries();
	tap_ok(img_write(im, file, &o, err, sizeof err) == -1 && dir_entries() == before,
	       "a directory at the target: %s; nothing left", err);
	snprintf(file, sizeof file, "%s", in_dir("locked"));
	mkdir(file, 0500);
	snprintf(file, sizeof file, "%s", in_dir("locked/out.png"));
	if (geteuid() == 0)
		tap_ok(1, "unwritable directory # SKIP root may write anywhere");
	else
		tap_ok(img_write(im, file, &o, err, sizeof err) == -1 && strstr(err, strerror(EACCES)),
		       "unwritable directory: %s", err);
	img_free(im);
}

/* Format names, size limits, and the mode of written files. */
static void test_basics(void)
{
	tap_ok(img_format_known("a.EXR") && img_format_known("b.Png") && img_format_known("d/c.pfm") &&
		       !img_format_known("d.jpg") && !img_format_known("noext") &&
		       !img_format_known("dir.png/file"),
	       "img_format_known goes by extension, case-insensitive");
	img *a = img_new(0, 5, IMG_RGB), *b = img_new(IMG_MAX_SIDE + 1, 1, IMG_RGB);
	tap_ok(!a && !b && img_size_ok(IMG_MAX_SIDE, 1) && !img_size_ok(IMG_MAX_SIDE, IMG_MAX_SIDE),
	       "img_new refuses sizes beyond the limits");
	img *c = img_new(3, 2, IMG_VIS | IMG_DEPTH);
	tap_ok(c && !c->rgb && c->vis && c->depth && c->vis[5] == 0 && c->depth[5] == 0,
	       "img_new allocates the channels asked for, zeroed");
	img_free(c);
	char err[512];
	img *im = img_new(2, 2, IMG_RGB);
	struct stat st = { 0 };
	mode_t old = umask(027);
	int rc = img_write(im, in_dir("mode.png"), NULL, err, sizeof err);
	umask(old);
	if (rc == 0 && stat(in_dir("mode.png"), &st) != 0)
		rc = -1;
	tap_ok(rc == 0 && (st.st_mode & 0777) == 0640,
	       "written files get 0666 less the umask (0%o)", (unsigned)(st.st_mode & 0777));
	img_free(im);
}

/* Removes the private directory and what is left in it. */
static void cleanup(void)
{
	DIR *d = opendir(dir);
	char sub[512];
	for (struct dirent *e; d && (e = readdir(d));) {
		if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
			continue;
		snprintf(sub, sizeof sub, "%s/%s", dir, e->d_name);
		if (unlink(sub) != 0)
			rmdir(sub);
	}
	if (d)
		closedir(d);
	rmdir(dir);
}

int main(void)
{
	snprintf(dir, sizeof dir, "image-test.XXXXXX");
	if (!mkdtemp(dir)) {
		printf("Bail out! cannot create a directory here: %s\n", strerror(errno));
		return 1;
	}
	signal(SIGXFSZ, SIG_IGN);
	test_basics();
	test_exr(false);
	test_exr(true);
	test_exr_threads(false);
	test_exr_threads(true);
	test_exr_channels();
	test_png(0);
	test_png(-1.5);
	test_png16();
	test_foreign_exr();
	test_pfm();
	test_pfm_input();
	test_bad_input();
	test_bad_targets();
	test_write_error("full.exr");
	test_write_error("full.png");
	test_write_error("full.pfm");
	cleanup();
	return tap_done();
}
