/* shading.c: pixel values of small scenes parsed from text and rendered in
 * every mode: finish emission (POV-Ray 3.7: the pigment times the emission,
 * lights aside, not scaled by ambient_light) and shadowless lights (lit as
 * if nothing blocked them, V = 1). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "render.h"
#include "sdl.h"
#include "status.h"
#include "handscene.h"
#include "tap.h"

#define SHADING_W 24
#define SHADING_H 16

/* A floor, a slab above it (casting a shadow unless BLOCKER says otherwise)
 * and an area light whose items are LIGHT; two printf arguments. */
#define SHADING_BLOCKER_SCENE \
	"camera { location <0, 5, -6> look_at <0, 0, 0> angle 50 }\n" \
	"light_source { <0, 4, 0> color rgb <1, 0.9, 0.8> area_light <2, 0, 0>, <0, 0, 2>, 4, 4 %s }\n" \
	"plane { y, 0 pigment { rgb 0.8 } finish { diffuse 1 ambient 0 } }\n" \
	"box { <-0.6, 1, -0.6>, <0.6, 1.2, 0.6> pigment { rgb <0.8, 0.3, 0.2> } %s }\n"


/* Renders text at SHADING_W x SHADING_H in a mode and light model; NULL on failure. */
static img *shading_render(const char *text, render_mode mode, render_light_model model)
{
	scene s;
	img *im = NULL;
	char err[256];
	if (hand_parse(text, &s) != PN_EXIT_OK)
		return NULL;
	render_opts o = render_defaults();
	o.width = SHADING_W, o.height = SHADING_H, o.threads = 1, o.mode = mode, o.light_model = model;
	o.stoch.samples = 16;
	if (render_image(&s, &o, &im, NULL, err, sizeof err) != PN_EXIT_OK)
		tap_diag("render: %s", err);
	scene_free(&s);
	return im;
}

/* The largest difference of every pixel's colour from want[3]. */
static double shading_off_by(const img *im, const double want[3])
{
	double d = 0;
	for (size_t i = 0; i < (size_t)SHADING_W * SHADING_H; i++)
		for (int ch = 0; ch < 3; ch++)
			d = fmax(d, fabs(im->rgb[3 * i + ch] - want[ch]));
	return d;
}

/* The largest difference between two images' colours. */
static double shading_diff(const img *a, const img *b)
{
	double d = 0;
	for (size_t i = 0; i < 3 * (size_t)SHADING_W * SHADING_H; i++)
		d = fmax(d, fabs(a->rgb[i] - b->rgb[i]));
	return d;
}

/* The smallest V of an image. */
static double shading_min_v(const img *im)
{
	double v = INFINITY;
	for (size_t i = 0; i < (size_t)SHADING_W * SHADING_H; i++)
		v = fmin(v, im->vis[i]);
	return v;
}

/* Emission without lights: the pigment times (ambient * ambient_light +
 * emission), a float or a colour, in every mode. */
static void test_emission(void)
{
	static const struct {
		const char *finish;
		double want[3];
	} cases[] = {
		{ "ambient 0.2 emission 0.6", { 0.5 * 0.7, 0.25 * 0.7, 1 * 0.7 } },
		{ "ambient 0 emission rgb <1, 0.5, 0.2>", { 0.5, 0.125, 0.2 } },
		{ "ambient 0.2", { 0.05, 0.025, 0.1 } },
	};
	const char *fmt = "camera { location <0, 0, -5> look_at <0, 0, 0> angle 30 }\n"
			  "global_settings { ambient_light rgb 0.5 }\n"
			  "box { <-10, -10, 0>, <10, 10, 1> pigment { rgb <0.5, 0.25, 1> } finish { %s } }\n";
	for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++)
		for (int mode = RENDER_EXACT; mode <= RENDER_UNSHADOWED; mode++) {
			char text[512];
			snprintf(text, sizeof text, fmt, cases[k].finish);
			img *im = shading_render(text, (render_mode)mode, RENDER_LIGHT_PHYSICAL);
			double d = im ? shading_off_by(im, cases[k].want) : INFINITY;
			tap_ok(d < 1e-6, "finish { %s } in mode %d: every pixel <%g, %g, %g> (off by %g)", cases[k].finish,
			       mode, cases[k].want[0], cases[k].want[1], cases[k].want[2], d);
			img_free(im);
		}
}

/* Emission adds to what the lights give: the lit image plus pigment * emission. */
static void test_emission_lit(void)
{
	char with[1024], without[1024];
	snprintf(with, sizeof with, SHADING_BLOCKER_SCENE, "", "finish { emission rgb <0.5, 0.25, 0> }");
	snprintf(without, sizeof without, SHADING_BLOCKER_SCENE, "", "");
	img *a = shading_render(with, RENDER_EXACT, RENDER_LIGHT_PHYSICAL);
	img *b = shading_render(without, RENDER_EXACT, RENDER_LIGHT_PHYSICAL);
	size_t changed = 0, wrong = 0;
	for (size_t i = 0; a && b && i < (size_t)SHADING_W * SHADING_H; i++) {
		double dr = a->rgb[3 * i] - b->rgb[3 * i], dg = a->rgb[3 * i + 1] - b->rgb[3 * i + 1];
		double db = a->rgb[3 * i + 2] - b->rgb[3 * i + 2];
		if (dr == 0 && dg == 0 && db == 0)
			continue;
		changed++;
		wrong += fabs(dr - 0.8 * 0.5) > 1e-6 || fabs(dg - 0.3 * 0.25) > 1e-6 || fabs(db) > 1e-6;
	}
	tap_ok(a && b && changed >= 8 && wrong == 0,
	       "emission on a lit slab adds pigment * emission where the slab is seen (%zu pixels, %zu wrong)",
	       changed, wrong);
	img_free(a);
	img_free(b);
}

/* A shadowless light over a blocker gives, in every mode and light model,
 * the image of the blocker with no_shadow under the same light unshadowed;
 * V is 1 everywhere; without shadowless the blocker's shadow shows. */
static void test_shadowless(void)
{
	char shadowless[1024], no_shadow[1024], shadowed[1024];
	snprintf(shadowless, sizeof shadowless, SHADING_BLOCKER_SCENE, "shadowless", "");
	snprintf(no_shadow, sizeof no_shadow, SHADING_BLOCKER_SCENE, "", "no_shadow");
	snprintf(shadowed, sizeof shadowed, SHADING_BLOCKER_SCENE, "", "");
	for (int model = RENDER_LIGHT_PHYSICAL; model <= RENDER_LIGHT_POVRAY; model++) {
		img *ref = shading_render(no_shadow, RENDER_UNSHADOWED, (render_light_model)model);
		for (int mode = RENDER_EXACT; mode <= RENDER_UNSHADOWED; mode++) {
			img *im = shading_render(shadowless, (render_mode)mode, (render_light_model)model);
			double d = im && ref ? shading_diff(im, ref) : INFINITY;
			tap_ok(d == 0, "shadowless, mode %d, model %d: the image without the blocker's shadow (off by %g)",
			       mode, model, d);
			double v = im ? shading_min_v(im) : 0;
			tap_ok(v == 1, "shadowless, mode %d, model %d: V is 1 everywhere (smallest %g)", mode, model, v);
			img_free(im);
		}
		img *sh = shading_render(shadowed, RENDER_EXACT, (render_light_model)model);
		double d = sh && ref ? shading_diff(sh, ref) : 0;
		tap_ok(d > 0.02 && sh && shading_min_v(sh) < 0.5,
		       "model %d: without shadowless the blocker's shadow shows (differs by %g)", model, d);
		img_free(sh);
		img_free(ref);
	}
}

int main(void)
{
	test_emission();
	test_emission_lit();
	test_shadowless();
	return tap_done();
}
