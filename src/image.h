/* image.h: float framebuffers with channels, and their writers and readers [img_]. */
#ifndef PENUMBRA_IMAGE_H
#define PENUMBRA_IMAGE_H

#include <stdbool.h>
#include <stddef.h>

/* Channels an image may hold. */
enum img_channel {
	IMG_RGB = 1u << 0,    /* beauty, linear RGB */
	IMG_VIS = 1u << 1,    /* V: shadowing factor, 1 where unoccluded */
	IMG_ALBEDO = 1u << 2, /* albedo RGB */
	IMG_NORMAL = 1u << 3, /* N: normal XYZ */
	IMG_DEPTH = 1u << 4   /* Z: distance along the primary ray */
};

/* An image: row-major from the top-left, each present channel its own array. */
typedef struct img {
	int width, height;
	unsigned channels;
	float *rgb;    /* 3 floats per pixel */
	float *vis;    /* 1 */
	float *albedo; /* 3 */
	float *normal; /* 3 */
	float *depth;  /* 1 */
} img;

/* Limits on the size of an image: they bound what a corrupt file can allocate. */
#define IMG_MAX_SIDE 32768
#define IMG_MAX_PIXELS (1L << 27)

/* Options of the writers. */
typedef struct img_write_opts {
	bool half;       /* EXR: half floats instead of 32-bit floats */
	double exposure; /* EV applied before 8-bit quantisation (PNG) */
	int threads;     /* EXR: chunks compressed in parallel (0 or 1: one thread) */
} img_write_opts;

/* Allocates a zeroed image with the given channels; NULL when out of memory
 * or when the size is beyond the limits. */
img *img_new(int width, int height, unsigned channels);
/* True when width x height is within the limits above (both at least 1). */
bool img_size_ok(int width, int height);
/* The array of one channel (one IMG_ bit) of im, NULL when im lacks it. */
float *img_channel_data(const img *im, unsigned channel);
/* How many floats per pixel one channel (one IMG_ bit) holds: 1 or 3. */
int img_channel_components(unsigned channel);
/* Frees an image. */
void img_free(img *im);
/* True when the extension of path names a format img_write knows (.exr .png .pfm). */
bool img_format_known(const char *path);
/* Writes im to path, format by extension, through a temporary file renamed on
 * success (no partial file is ever left); 0, or -1 with a message in err. */
int img_write(const img *im, const char *path, const img_write_opts *o, char *err, size_t errlen);
/* Reads an EXR, PNG or PFM image, format by its first bytes. channel NULL reads
 * RGB, and from an EXR also every channel above that the file holds; a channel
 * name reads that one channel as a grey RGB image (EXR: any channel, or a layer
 * such as albedo or N whose three channels become RGB; PNG, PFM: R, G or B).
 * NULL with a message in err on failure. PNG is decoded from sRGB to linear. */
img *img_read(const char *path, const char *channel, char *err, size_t errlen);

#endif
