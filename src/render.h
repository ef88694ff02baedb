/* render.h: one render of a scene into an image: primary rays, receiver
 * groups, an integrator per mode, shading, threads [render_]. */
#ifndef PENUMBRA_RENDER_H
#define PENUMBRA_RENDER_H

#include <signal.h>
#include <stdio.h>
#include <stdint.h>

#include "exact.h"
#include "image.h"
#include "scene.h"
#include "stochastic.h"

/* How shadows are computed (--mode). */
typedef enum render_mode {
	RENDER_EXACT,      /* exact visible part of each light (lazy visibility) */
	RENDER_STOCHASTIC, /* shadow rays */
	RENDER_UNSHADOWED  /* analytic lighting, no occlusion: the cost floor */
} render_mode;

/* How a light shades a point (--light-model). */
typedef enum render_light_model {
	RENDER_LIGHT_PHYSICAL, /* Lambertian emitter, radiance = colour; receiver rho*E/pi */
	RENDER_LIGHT_POVRAY    /* POV-Ray's area light model, with exact visibility */
} render_light_model;

/* Settings of one render. */
typedef struct render_opts {
	int width, height;
	int aa;        /* aa x aa primary samples per pixel, box filter */
	int threads;
	int tile;      /* side of a screen tile in pixels (receiver groups never span tiles) */
	render_mode mode;
	render_light_model light_model;
	stoch_opts stoch;
	uint64_t seed;
	unsigned channels; /* img_channel bits to fill */
	const volatile sig_atomic_t *cancel; /* render stops when *cancel becomes non-zero */
	void (*progress)(void *ctx, size_t done, size_t total); /* called after each tile, any thread */
	void *progress_ctx;
	FILE *trace;       /* exact mode: a line per query of the trees that serve... */
	int trace_x, trace_y; /* ... the first primary sample of this pixel */
} render_opts;

/* What a render measured. */
typedef struct render_stats {
	double time_bvh, time_render;   /* seconds */
	double cpu_render;              /* processor seconds of the render phase, all threads */
	size_t bvh_nodes, bvh_bytes;
	uint64_t tiles, groups, points, samples;
	exact_stats exact;
	stoch_stats stoch;
} render_stats;

/* Default options (1280x720, exact, one sample per pixel, all cores). */
render_opts render_defaults(void);
/* Checks o against the limits of the image size, --aa and --tile: PN_EXIT_OK,
 * or PN_EXIT_USAGE or PN_EXIT_RESOURCE with a message in err. */
int render_check_opts(const render_opts *o, char *err, size_t errlen);
/* Renders s into a new image *out (freed by the caller with img_free). Returns
 * PN_EXIT_OK or another PN_EXIT_ code with a message in err. */
int render_image(const scene *s, const render_opts *o, img **out, render_stats *st,
		 char *err, size_t errlen);

#endif
