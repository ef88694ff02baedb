/* meshio.c: the OBJ, OFF and PLY importers load real files with the right
 * counts and coordinates, and every kind of bad input gives its message. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "meshio.h"
#include "status.h"
#include "tap.h"

static char data_dir[4096];
static char tmp_dir[64];

/* The path of a file in tests/data/meshes. */
static const char *data_path(const char *name)
{
	static char path[4200];
	snprintf(path, sizeof path, "%s/%s", data_dir, name);
	return path;
}

/* Loads a file of tests/data/meshes; fails the run when it does not load. */
static int load_data(const char *name, mesh_data *m)
{
	char err[512];
	int e = mesh_load(data_path(name), m, err, sizeof err);
	if (e)
		tap_diag("%s: %s", name, err);
	return e;
}

/* Loads the text as a file called name; returns the code, message in err. */
static int load_text(const char *name, const char *text, size_t len, mesh_data *m, char *err, size_t errlen)
{
	char *buf = malloc(len + 1);
	memcpy(buf, text, len);
	int e = mesh_load_buffer(name, buf, len, m, err, errlen);
	free(buf);
	return e;
}

/* Checks that text, loaded as name, fails with the code and exact message. */
static void expect_error(const char *name, const char *text, int code, const char *want)
{
	mesh_data m;
	char err[512];
	int e = load_text(name, text, strlen(text), &m, err, sizeof err);
	bool ok = e == code && strcmp(err, want) == 0 && m.ntri == 0 && m.pos == NULL;
	if (!ok)
		tap_diag("got code %d \"%s\"; want %d \"%s\"", e, err, code, want);
	tap_ok(ok, "error: %s", want);
	mesh_data_free(&m);
}

/* True when position k of m is (x, y, z) exactly. */
static bool pos_is(const mesh_data *m, size_t k, double x, double y, double z)
{
	return k < m->npos && m->pos[k].x == x && m->pos[k].y == y && m->pos[k].z == z;
}

/* True when triangle t of m has the position indices a, b, c. */
static bool tri_is(const mesh_data *m, size_t t, uint32_t a, uint32_t b, uint32_t c)
{
	return t < m->ntri && m->tri[t][0] == a && m->tri[t][1] == b && m->tri[t][2] == c;
}

/* True when triangle t of m has the normal indices a, b, c. */
static bool tri_nrm_is(const mesh_data *m, size_t t, uint32_t a, uint32_t b, uint32_t c)
{
	return m->tri_nrm && t < m->ntri && m->tri_nrm[t][0] == a && m->tri_nrm[t][1] == b && m->tri_nrm[t][2] == c;
}

/* Signed volume enclosed by the triangles (divergence theorem). */
static double mesh_volume(const mesh_data *m)
{
	double s = 0;
	for (size_t t = 0; t < m->ntri; t++)
		s += v3_dot(m->pos[m->tri[t][0]], v3_cross(m->pos[m->tri[t][1]], m->pos[m->tri[t][2]]));
	return s / 6;
}

/* Total area, and the number of triangles whose normal has a negative z. */
static double mesh_area(const mesh_data *m, size_t *down)
{
	double s = 0;
	*down = 0;
	for (size_t t = 0; t < m->ntri; t++) {
		v3 a = m->pos[m->tri[t][0]];
		v3 n = v3_cross(v3_sub(m->pos[m->tri[t][1]], a), v3_sub(m->pos[m->tri[t][2]], a));
		s += v3_len(n) / 2;
		*down += n.z < 0;
	}
	return s;
}

/* Every index form of OBJ, negative indices, continuations, ignored statements. */
static void test_obj_forms(void)
{
	mesh_data m;
	uint32_t N = SCENE_NONE;
	if (!tap_ok(load_data("forms.obj", &m) == PN_EXIT_OK, "forms.obj loads"))
		return;
	tap_ok(m.npos == 5 && m.nnrm == 2 && m.ntri == 7 && m.degenerate == 0,
	       "forms.obj: 5 positions, 2 normals, 7 triangles (got %zu, %zu, %zu)", m.npos, m.nnrm, m.ntri);
	tap_ok(tri_is(&m, 0, 0, 1, 2) && tri_nrm_is(&m, 0, N, N, N), "OBJ form v");
	tap_ok(tri_is(&m, 1, 0, 2, 3) && tri_nrm_is(&m, 1, N, N, N), "OBJ form v/vt");
	tap_ok(tri_is(&m, 2, 0, 1, 2) && tri_nrm_is(&m, 2, 0, 0, 1), "OBJ form v//vn");
	tap_ok(tri_is(&m, 3, 0, 2, 3) && tri_nrm_is(&m, 3, 0, 0, 1), "OBJ form v/vt/vn");
	tap_ok(tri_is(&m, 4, 0, 1, 3), "OBJ negative vertex indices");
	tap_ok(tri_is(&m, 5, 0, 2, 3) && tri_nrm_is(&m, 5, 0, 1, 0), "OBJ negative vertex and normal indices");
	tap_ok(pos_is(&m, 4, 2.5, 0.25, -0.1) && tri_is(&m, 6, 1, 4, 2), "OBJ backslash continuations");
	tap_ok(m.nrm[1].x == 0 && m.nrm[1].y == 0 && m.nrm[1].z == 1, "OBJ normals are normalised");
	mesh_data_free(&m);
}

/* Quads and n-gons, convex and concave, and a degenerate face. */
static void test_obj_ngons(void)
{
	mesh_data m;
	size_t down;
	if (!tap_ok(load_data("ngon.obj", &m) == PN_EXIT_OK, "ngon.obj loads"))
		return;
	tap_ok(m.npos == 11 && m.ntri == 7 && m.degenerate == 1,
	       "ngon.obj: 11 positions, 7 triangles, 1 degenerate (got %zu, %zu, %zu)", m.npos, m.ntri, m.degenerate);
	tap_close(mesh_area(&m, &down), 12.5, 1e-12, "n-gon triangles cover the faces' area exactly");
	tap_ok(down == 0, "n-gon triangles keep the faces' winding (%zu flipped)", down);
	mesh_data_free(&m);

	const char *quads = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\r\nf 1 2 3 4\r\nf 4 3 2 1\n";
	char err[512];
	int e = load_text("quads.obj", quads, strlen(quads), &m, err, sizeof err);
	tap_ok(e == 0 && m.ntri == 4 && tri_is(&m, 0, 0, 1, 2) && tri_is(&m, 1, 0, 2, 3) && tri_is(&m, 2, 3, 2, 1),
	       "OBJ quads (CRLF lines) split into two triangles each");
	mesh_data_free(&m);
}

/* The OFF headers that writers produce: the edge count left out (after an
 * integer coordinate too), on a line of its own, the keyword left out,
 * counts on the keyword's line, comments and blank lines between. */
static void test_off_variants(void)
{
	static const struct {
		const char *text, *what;
	} cases[] = {
		{ "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "no edge count" },
		{ "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0.5 0.5 0.5\n", "no edge count, a face colour" },
		{ "OFF 3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "counts on the keyword's line, no edge count" },
		{ "OFF\n3\n1\n0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "each count on a line of its own" },
		{ "3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "no keyword" },
		{ "3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "no keyword, no edge count" },
		{ "# made by hand\n\nOFF # keyword\n\n# counts\n3 1 # no edges\n\n0 0 0\n# a comment\n1 0 0\n\n0 1 0\n"
		  "3 0 1 2 # a face\n", "comments and blank lines" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		mesh_data m;
		char err[512] = "";
		int e = load_text("v.off", cases[i].text, strlen(cases[i].text), &m, err, sizeof err);
		bool ok = e == 0 && m.npos == 3 && m.ntri == 1 && pos_is(&m, 0, 0, 0, 0) && pos_is(&m, 2, 0, 1, 0) &&
			  tri_is(&m, 0, 0, 1, 2) && err[0] == 0;
		if (!ok)
			tap_diag("%s: code %d \"%s\"", cases[i].what, e, err);
		tap_ok(ok, "OFF: %s", cases[i].what);
		mesh_data_free(&m);
	}
}

/* Face lines after the announced count: the mesh of the announced faces,
 * and a warning at the first line after them. */
static void test_off_trailing(void)
{
	const char *text = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n\n# more\n3 0 2 1\n";
	mesh_data m;
	char err[512];
	int e = load_text("more.off", text, strlen(text), &m, err, sizeof err);
	tap_ok(e == 0 && m.ntri == 1 && tri_is(&m, 0, 0, 1, 2), "OFF: faces after the count are left out");
	tap_ok(strncmp(err, "more.off:9: more lines after the 1 face that the header announces", 65) == 0,
	       "OFF: and a warning names the line after the faces");
	if (strncmp(err, "more.off:9:", 11) != 0)
		tap_diag("got \"%s\"", err);
	mesh_data_free(&m);
}

/* The unit cube from quads in OFF: watertight and of volume 1. */
static void test_off(void)
{
	mesh_data m;
	if (tap_ok(load_data("cube.off", &m) == PN_EXIT_OK, "cube.off loads")) {
		tap_ok(m.npos == 8 && m.ntri == 12 && pos_is(&m, 7, 1, 1, 1) && m.tri_nrm == NULL,
		       "cube.off: 8 positions, 12 triangles, no normals");
		tap_close(mesh_volume(&m), 1.0, 1e-15, "cube.off encloses volume 1");
		mesh_data_free(&m);
	}
	if (tap_ok(load_data("colour.off", &m) == PN_EXIT_OK, "COFF with vertex and face colours loads")) {
		tap_ok(m.npos == 4 && m.ntri == 4 && pos_is(&m, 3, 0, 0, 1) && tri_is(&m, 3, 1, 2, 3),
		       "COFF: colours skipped, 4 positions and 4 triangles");
		tap_close(mesh_volume(&m), 1.0 / 6, 1e-15, "COFF tetrahedron encloses volume 1/6");
		mesh_data_free(&m);
	}
	if (tap_ok(load_data("normals.off", &m) == PN_EXIT_OK, "NOFF loads")) {
		double s = 1 / sqrt(3.0);
		tap_ok(m.nnrm == 4 && tri_nrm_is(&m, 0, 0, 2, 1) && fabs(m.nrm[0].x + s) < 1e-15 &&
		       m.nrm[1].x == 1, "NOFF: per-vertex normals, normalised");
		mesh_data_free(&m);
	}
	const char *one_line = "OFF 3 1 0\n0 0 0  1 0 0  0 1 0\n3 0 1 2\n";
	char err[512];
	int e = load_text("oneline.off", one_line, strlen(one_line), &m, err, sizeof err);
	tap_ok(e == 0 && m.ntri == 1 && pos_is(&m, 2, 0, 1, 0), "OFF: counts on the header line, vertices on one line");
	mesh_data_free(&m);
	test_off_variants();
	test_off_trailing();
}

/* Checks m against the tetrahedron of tetra.ply (positions and faces). */
static bool is_tetra(const mesh_data *m)
{
	return m->npos == 4 && m->ntri == 4 && pos_is(m, 0, 0, 0, 0) && pos_is(m, 1, 1, 0, 0) && pos_is(m, 2, 0, 1, 0) &&
	       pos_is(m, 3, 0, 0, 1) && tri_is(m, 0, 0, 2, 1) && tri_is(m, 1, 0, 1, 3) && tri_is(m, 2, 0, 3, 2) &&
	       tri_is(m, 3, 1, 2, 3) && fabs(mesh_volume(m) - 1.0 / 6) < 1e-15;
}

/* Appends value v as a binary PLY value of the named type to buf. */
static size_t put(unsigned char *buf, size_t at, const char *type, double v, bool big)
{
	unsigned char b[8];
	size_t n;
	if (strcmp(type, "float") == 0) {
		float f = (float)v;
		uint32_t u;
		memcpy(&u, &f, 4);
		for (int i = 0; i < 4; i++)
			b[i] = (unsigned char)(u >> (8 * i));
		n = 4;
	} else if (strcmp(type, "double") == 0) {
		uint64_t u;
		memcpy(&u, &v, 8);
		for (int i = 0; i < 8; i++)
			b[i] = (unsigned char)(u >> (8 * i));
		n = 8;
	} else {
		n = strcmp(type, "uchar") == 0 ? 1 : strcmp(type, "short") == 0 ? 2 : 4;
		int64_t s = (int64_t)v;
		for (size_t i = 0; i < n; i++)
			b[i] = (unsigned char)((uint64_t)s >> (8 * i));
	}
	for (size_t i = 0; i < n; i++)
		buf[at + i] = b[big ? n - 1 - i : i];
	return at + n;
}

/* Writes the tetrahedron as a binary PLY in the given byte order (coordinates
 * as ctype, indices as a list of itype counted by a uint), with a skipped
 * element before the vertices, a skipped list in the vertices and a skipped
 * property after the face list; returns its length. */
static size_t write_binary_tetra(unsigned char *buf, bool big, const char *ctype, const char *itype, float bad)
{
	static const double pos[4][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
	static const int faces[4][3] = { { 0, 2, 1 }, { 0, 1, 3 }, { 0, 3, 2 }, { 1, 2, 3 } };
	int n = snprintf((char *)buf, 2048,
			 "ply\nformat %s 1.0\ncomment written by the test\nelement material 2\nproperty float r\n"
			 "property short g\nelement vertex 4\nproperty %s x\nproperty %s y\nproperty %s z\n"
			 "property uchar red\nproperty list uchar float uv\nelement face 4\n"
			 "property list uint %s vertex_index\nproperty int flags\nend_header\n",
			 big ? "binary_big_endian" : "binary_little_endian", ctype, ctype, ctype, itype);
	size_t at = (size_t)n;
	for (int k = 0; k < 2; k++)
		at = put(buf, put(buf, at, "float", 0.5, big), "short", -7, big);
	for (int k = 0; k < 4; k++) {
		for (int i = 0; i < 3; i++)
			at = put(buf, at, ctype, k == 3 && i == 2 && bad != 0 ? bad : pos[k][i], big);
		at = put(buf, put(buf, at, "uchar", 200, big), "uchar", k % 3, big);
		for (int i = 0; i < k % 3; i++)
			at = put(buf, at, "float", 0.25, big);
	}
	for (int k = 0; k < 4; k++) {
		at = put(buf, at, "int", 3, big);
		for (int i = 0; i < 3; i++)
			at = put(buf, at, itype, faces[k][i], big);
		at = put(buf, at, "int", -1, big);
	}
	return at;
}

/* Writes bytes to a file in the temp dir; returns its path. */
static const char *write_tmp(const char *name, const unsigned char *bytes, size_t len)
{
	static char path[128];
	snprintf(path, sizeof path, "%s/%s", tmp_dir, name);
	FILE *f = fopen(path, "wb");
	if (f) {
		fwrite(bytes, 1, len, f);
		fclose(f);
	}
	return path;
}

/* PLY: ASCII from the data dir, binary in both byte orders written here. */
static void test_ply(void)
{
	mesh_data m;
	char err[512];
	if (tap_ok(load_data("tetra.ply", &m) == PN_EXIT_OK, "ASCII PLY loads")) {
		tap_ok(is_tetra(&m), "ASCII PLY: positions and faces, other properties and elements skipped");
		tap_ok(m.nnrm == 4 && tri_nrm_is(&m, 3, 1, 2, 3) && m.nrm[1].x == 1, "ASCII PLY: vertex normals");
		mesh_data_free(&m);
	}
	static unsigned char buf[4096];
	struct { bool big; const char *ctype, *itype, *name; } cases[] = {
		{ false, "float", "int", "le.ply" }, { true, "float", "int", "be.ply" },
		{ false, "double", "uint", "le64.ply" }, { true, "double", "uchar", "be64.ply" }
	};
	for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
		size_t len = write_binary_tetra(buf, cases[c].big, cases[c].ctype, cases[c].itype, 0);
		int e = mesh_load(write_tmp(cases[c].name, buf, len), &m, err, sizeof err);
		if (e)
			tap_diag("%s", err);
		tap_ok(e == 0 && is_tetra(&m) && m.tri_nrm == NULL, "binary PLY, %s endian, %s coordinates, %s indices",
		       cases[c].big ? "big" : "little", cases[c].ctype, cases[c].itype);
		mesh_data_free(&m);
	}
	/* truncated in the last face (20 bytes: count, 3 indices, flags) and in
	 * the last vertex (14 bytes: x y z, red, an empty list), before 4 faces */
	size_t len = write_binary_tetra(buf, false, "float", "int", 0);
	char want[512];
	int e = mesh_load_buffer("cut.ply", (char *)buf, len - 6, &m, err, sizeof err);
	snprintf(want, sizeof want, "cut.ply: byte %zu: truncated: a list of 3 items does not fit in the rest of the file",
		 len - 16);
	if (strcmp(err, want))
		tap_diag("got \"%s\"", err);
	tap_ok(e == PN_EXIT_INPUT && strcmp(err, want) == 0, "error: %s", want);
	e = mesh_load_buffer("cut.ply", (char *)buf, len - 80 - 4, &m, err, sizeof err);
	snprintf(want, sizeof want, "cut.ply: byte %zu: truncated: the file ends inside a vertex coordinate", len - 80 - 6);
	if (strcmp(err, want))
		tap_diag("got \"%s\"", err);
	tap_ok(e == PN_EXIT_INPUT && strcmp(err, want) == 0, "error: %s", want);
	/* a NaN coordinate in binary */
	len = write_binary_tetra(buf, true, "float", "int", NAN);
	e = mesh_load_buffer("nan.ply", (char *)buf, len, &m, err, sizeof err);
	tap_ok(e == PN_EXIT_INPUT && strstr(err, ": a vertex coordinate is not finite"), "error: %s", err);
}

/* The fast number parser agrees bit for bit with strtod. */
static void test_numbers(void)
{
	enum { N = 3000 };
	static const char *fmt[] = { "%.6f", "%.9g", "%.17g", "%.3e", "%.20e", "%.1f", "%.0f", "%.25f" };
	char *text = malloc(N * 180), *p = text;
	double *want = malloc(N * 3 * sizeof *want);
	uint64_t s = 12345;
	for (int i = 0; i < N * 3; i++) {
		s = s * 6364136223846793005ull + 1442695040888963407ull;
		double mag = pow(10.0, (double)((s >> 33) % 40) - 20.0);
		double v = ((double)(s >> 11) / 9007199254740992.0 - 0.5) * mag;
		char num[80];
		snprintf(num, sizeof num, fmt[(s >> 7) % 8], v);
		want[i] = strtod(num, NULL);
		p += sprintf(p, "%s%s%s", i % 3 == 0 ? "v " : " ", num, i % 3 == 2 ? "\n" : "");
	}
	mesh_data m;
	char err[512];
	int e = load_text("numbers.obj", text, (size_t)(p - text), &m, err, sizeof err);
	size_t bad = 0;
	for (int i = 0; e == 0 && i < N; i++)
		bad += m.pos[i].x != want[3 * i] || m.pos[i].y != want[3 * i + 1] || m.pos[i].z != want[3 * i + 2];
	if (e)
		tap_diag("%s", err);
	tap_ok(e == 0 && m.npos == N && bad == 0, "%d numbers in 8 formats parse exactly as strtod (%zu differ)",
	       3 * N, bad);
	mesh_data_free(&m);
	free(text);
	free(want);
	const char *edge = "v 1e-400 -0 .5\nv 5. +2 1E+2\nv 123456789012345678901234567890 0.1e1 1e22\n";
	e = load_text("edge.obj", edge, strlen(edge), &m, err, sizeof err);
	tap_ok(e == 0 && pos_is(&m, 0, 0, -0.0, 0.5) && pos_is(&m, 1, 5, 2, 100) &&
	       pos_is(&m, 2, 123456789012345678901234567890.0, 1, 1e22), "underflow, signs, bare points, long mantissas");
	mesh_data_free(&m);
}

/* Format by extension, then by content. */
static void test_formats(void)
{
	mesh_data m;
	char err[512];
	const char *off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
	const char *ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
			  "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
			  "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
	const char *obj = "# hi\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
	const char *texts[] = { off, ply, obj };
	for (int i = 0; i < 3; i++) {
		int e = load_text("model.dat", texts[i], strlen(texts[i]), &m, err, sizeof err);
		tap_ok(e == 0 && m.ntri == 1 && pos_is(&m, 1, 1, 0, 0), "format by content: %s", i == 0 ? "OFF" : i == 1 ? "PLY" : "OBJ");
		mesh_data_free(&m);
	}
	int e = load_text("MODEL.OFF", off, strlen(off), &m, err, sizeof err);
	tap_ok(e == 0 && m.ntri == 1, "extensions in any case");
	mesh_data_free(&m);
	const char *cr_obj = "# classic Mac OS line ends\rv 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r";
	const char *cr_off = "OFF\r# a comment\r3 1 0\r0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r";
	const char *cr[] = { cr_obj, cr_off };
	for (int i = 0; i < 2; i++) {
		e = load_text(i ? "cr.off" : "cr.obj", cr[i], strlen(cr[i]), &m, err, sizeof err);
		if (e)
			tap_diag("%s", err);
		tap_ok(e == 0 && m.ntri == 1 && pos_is(&m, 2, 0, 1, 0), "%s: lines ended by CR alone", i ? "OFF" : "OBJ");
		mesh_data_free(&m);
	}
	const char *names[] = { "bom.off", "bom.ply", "bom.obj", "bom.dat" };
	for (int i = 0; i < 4; i++) {
		const char *t = texts[i % 3];
		char bom[512] = "\xef\xbb\xbf";
		strcat(bom, t);
		e = load_text(names[i], bom, strlen(bom), &m, err, sizeof err);
		if (e)
			tap_diag("%s: %s", names[i], err);
		tap_ok(e == 0 && m.ntri == 1 && pos_is(&m, 2, 0, 1, 0), "a UTF-8 byte order mark is skipped: %s", names[i]);
		mesh_data_free(&m);
	}
}

/* Every kind of bad input gives its exact message and exit code. */
static void test_errors(void)
{
	const int IN = PN_EXIT_INPUT;
	expect_error("r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", IN, "r.obj:4: vertex index 4 out of range (3 defined so far)");
	expect_error("r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", IN, "r.obj:4: vertex index -4 out of range (3 defined so far)");
	expect_error("r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", IN, "r.obj:4: vertex index 0 out of range (3 defined so far)");
	expect_error("r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n", IN,
		     "r.obj:5: normal index 2 out of range (1 defined so far)");
	expect_error("r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n", IN,
		     "r.obj:4: texture coordinate index 1 out of range (0 defined so far)");
	expect_error("r.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", IN, "r.obj:3: face with 2 vertices (at least 3 needed)");
	expect_error("r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n", IN,
		     "r.obj:4: expected a face corner (v, v/vt, v//vn or v/vt/vn), found 'x'");
	expect_error("n.obj", "# nan\nv 0 0 nan\n", IN, "n.obj:2: a vertex coordinate is not finite: 'nan'");
	expect_error("n.obj", "v -inf 0 0\n", IN, "n.obj:1: a vertex coordinate is not finite: '-inf'");
	expect_error("n.obj", "v 1e999 0 0\n", IN, "n.obj:1: a vertex coordinate is beyond the range of double: '1e999'");
	expect_error("n.obj", "vn 0 0 \\\n NaN\n", IN, "n.obj:2: a normal coordinate is not finite: 'NaN'");
	expect_error("t.obj", "v 0 0\n", IN, "t.obj:1: expected a vertex coordinate, found the end of the line");
	expect_error("t.obj", "v 0 0 0\nv 1 0", IN, "t.obj:2: expected a vertex coordinate, found the end of the file");
	expect_error("g.obj", "v 0 0 0\n\x7f\x45LF\x02\x01\x01\n", IN, "g.obj:2: unknown OBJ statement '\\x7fELF\\x02\\x01\\x01'");
	expect_error("g.obj", "v 0 0 0 \x01\n", IN, "g.obj:1: expected a vertex weight or colour, found '\\x01'");
	expect_error("g.obj", "v 1 2 3\nvn 0 0 1 extra\n", IN, "g.obj:2: expected the end of the line, found 'extra'");

	expect_error("r.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", IN, "r.off:6: vertex index 3 out of range (3 vertices)");
	expect_error("h.off", "OFF\n1000000000000 1000000000000 0\n0 0 0\n", IN,
		     "h.off:2: vertex count 1000000000000 and face count 1000000000000 need more than the 7 bytes "
		     "that follow (truncated or corrupt file)");
	expect_error("h.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1", IN,
		     "h.off:2: vertex count 3 and face count 1 need more than the 24 bytes that follow (truncated or corrupt file)");
	expect_error("t.off", "OFF\n3 1 0\n0.00 0.00 0.00\n1 0 0\n0 1 0\n3 0 1", IN,
		     "t.off:6: truncated: a face of 3 vertices does not fit in the rest of the file");
	expect_error("t.off", "OFF\n3 2 0\n0.00 0.00 0.00\n1 0 0\n0 1 0\n3 0 1 2\n", IN,
		     "t.off:7: truncated: the file ends where a face's vertex count was expected");
	expect_error("n.off", "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n", IN, "n.off:4: a vertex coordinate is not finite: 'inf'");
	expect_error("g.off", "OFF\n3 1 0\n0 0 0\n1 \xff 0\n0 1 0\n3 0 1 2\n", IN, "g.off:4: expected a vertex coordinate, found '\\xff'");
	expect_error("g.off", "OOF\n", IN, "g.off:1: expected an OFF header ([ST][C][N][4][n]OFF), found 'OOF'");
	expect_error("c.off", "OFF\n3 -1 0\n", IN, "c.off:2: the face count is negative: -1");
	expect_error("c.off", "# no keyword\n3 x\n", IN, "c.off:2: expected the face count, found 'x'");

	expect_error("v.ply", "ply\nformat ascii 2.0\nend_header\n", IN,
		     "v.ply:2: unknown PLY format version '2.0' (penumbra reads version 1.0)");
	expect_error("v.ply", "ply\nformat binary_little_endian 1.1\nend_header\n", IN,
		     "v.ply:2: unknown PLY format version '1.1' (penumbra reads version 1.0)");
	expect_error("v.ply", "ply\nformat ascii\nend_header\n", IN,
		     "v.ply:2: expected the format version 1.0, found the end of the line");
	const char *hdr = "ply\nformat ascii 1.0\n";
	char text[1024];
	snprintf(text, sizeof text, "%selement vertex 1000000000000\nproperty float x\nproperty float y\n"
		 "property float z\nend_header\n0 0 0\n", hdr);
	expect_error("h.ply", text, IN, "h.ply:3: element 'vertex' count 1000000000000 needs more than the "
		     "6 bytes that follow (truncated or corrupt file)");
	snprintf(text, sizeof text, "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
		 "property float y\nproperty float z\nelement face 1000000000000\n"
		 "property list uchar int vertex_indices\nend_header\n\x03");
	expect_error("h.ply", text, IN, "h.ply:7: element 'face' count 1000000000000 needs more than the "
		     "1 bytes that follow (truncated or corrupt file)");
	snprintf(text, sizeof text, "%selement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
		 "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", hdr);
	expect_error("r.ply", text, IN, "r.ply:13: vertex index 7 out of range (3 vertices)");
	snprintf(text, sizeof text, "%selement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
		 "end_header\n0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.0", hdr);
	expect_error("t.ply", text, IN, "t.ply:10: truncated: the file ends where a vertex coordinate was expected");
	snprintf(text, sizeof text, "%selement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
		 "end_header\n0 nan 0\n", hdr);
	expect_error("n.ply", text, IN, "n.ply:8: a vertex coordinate is not finite: 'nan'");
	snprintf(text, sizeof text, "%selement extra 1\nproperty list uchar int things\nend_header\n"
		 "1000000000000 1 2\n", hdr);
	expect_error("h.ply", text, IN, "h.ply:6: truncated: a list of 1000000000000 items does not fit in the rest of the file");
	snprintf(text, sizeof text, "%selement extra 1\nproperty list uchar int things\nend_header\n"
		 "99999999999999999999 1 2\n", hdr);
	expect_error("h.ply", text, IN, "h.ply:6: truncated: a list of 100000000000000000000 items does not fit in the rest of the file");
	expect_error("t.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", IN, "t.ply:4: truncated: the header has no end_header line");
	expect_error("g.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty blob x\n", IN,
		     "g.ply:4: expected a property type (char, uchar, short, ushort, int, uint, float, double), found 'blob'");
	expect_error("g.ply", "\x89PNG\r\n\x1a\n", IN, "g.ply:1: not a PLY file (it does not start with 'ply')");
	expect_error("g.stl", "solid x\n", IN, "g.stl:1: unknown mesh format (name it .obj, .off or .ply)");

	mesh_data m;
	char err[512], want[4400];
	int e = mesh_load(data_path("missing.obj"), &m, err, sizeof err);
	snprintf(want, sizeof want, "%s: cannot open: No such file or directory", data_path("missing.obj"));
	tap_ok(e == IN && strcmp(err, want) == 0, "error: missing file: %s", err);
	e = mesh_load(data_dir, &m, err, sizeof err);
	tap_ok(e == IN && strstr(err, ": cannot read: Is a directory"), "error: a directory: %s", err);
}

/* Mutated and truncated copies of every sample never crash, and every
 * failure names the file. */
static void test_mutations(void)
{
	static const char *files[] = { "forms.obj", "ngon.obj", "cube.off", "colour.off", "normals.off", "tetra.ply" };
	static unsigned char bin[4096];
	size_t binlen = write_binary_tetra(bin, false, "float", "int", 0);
	uint64_t s = 99;
	size_t runs = 0, failed = 0, unnamed = 0;
	for (size_t f = 0; f <= sizeof files / sizeof *files; f++) {
		char *orig;
		size_t len;
		const char *name = f < 6 ? files[f] : "bin.ply";
		if (f < 6) {
			FILE *fp = fopen(data_path(files[f]), "rb");
			if (!fp)
				continue;
			orig = malloc(8192);
			len = fread(orig, 1, 8191, fp);
			fclose(fp);
		} else {
			orig = malloc(binlen + 1);
			memcpy(orig, bin, binlen);
			len = binlen;
		}
		char *buf = malloc(len + 64);
		for (int k = 0; k < 1500; k++, runs++) {
			memcpy(buf, orig, len);
			size_t n = len;
			for (int j = 0; j < 1 + k % 4; j++) {
				s = s * 6364136223846793005ull + 1442695040888963407ull;
				size_t at = (size_t)(s >> 33) % n;
				unsigned char b = (unsigned char)(s >> 20);
				static const char pick[] = "0123456789-.e \n/#\\x";
				buf[at] = (s >> 60) < 8 ? (char)b : pick[(s >> 12) % (sizeof pick - 1)];
			}
			if (k % 5 == 0)
				n = (size_t)(s >> 40) % (n + 1);
			mesh_data m;
			char err[512];
			int e = mesh_load_buffer(name, buf, n, &m, err, sizeof err);
			failed += e != 0;
			unnamed += e != 0 && strncmp(err, name, strlen(name)) != 0;
			mesh_data_free(&m);
		}
		free(buf);
		free(orig);
	}
	tap_ok(unnamed == 0 && failed > 0 && failed < runs, "%zu mutated files: %zu rejected, all with a message naming the file",
	       runs, failed);
}

/* Runs every test. */
int main(void)
{
	const char *src = getenv("top_srcdir");
	snprintf(data_dir, sizeof data_dir, "%s/tests/data/meshes", src ? src : ".");
	snprintf(tmp_dir, sizeof tmp_dir, "meshio-test.XXXXXX");
	if (!mkdtemp(tmp_dir)) {
		perror("mkdtemp");
		return 1;
	}
	test_obj_forms();
	test_obj_ngons();
	test_off();
	test_ply();
	test_numbers();
	test_formats();
	test_errors();
	test_mutations();
	static const char *tmp_files[] = { "le.ply", "be.ply", "le64.ply", "be64.ply" };
	for (size_t i = 0; i < 4; i++) {
		char path[128];
		snprintf(path, sizeof path, "%s/%s", tmp_dir, tmp_files[i]);
		unlink(path);
	}
	rmdir(tmp_dir);
	return tap_done();
}
