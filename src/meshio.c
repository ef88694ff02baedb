/* meshio.c: indexed triangle meshes, and their import from OBJ, OFF and PLY
 * files: the whole file is read at once and parsed in place, numbers by a
 * hand-written, correctly rounded decimal parser. */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "meshio.h"
#include "polygon.h"
#include "status.h"

#define MESH_MAX_TRIANGLES ((size_t)UINT32_MAX - 1)
#define PLY_MAX_ELEMENTS 32
#define PLY_MAX_PROPS 128

/* The state of one import: the text, where we are, and where to report. */
typedef struct mesh_reader {
	const char *name;     /* file name for messages */
	const char *buf, *p, *end; /* buf[end - buf] is a NUL sentinel */
	long line;            /* current line (text formats) */
	bool binary;          /* messages give byte offsets instead of lines */
	mesh_data *m;
	char *err;
	size_t errlen;
	size_t nvt;           /* OBJ texture coordinates seen (validated, not kept) */
	uint32_t *fv, *fn;    /* scratch: the current face's position and normal indices */
	size_t cap_face;
	v3 *fpts;             /* scratch for concave faces */
	int (*ftris)[3];
	size_t cap_concave;
} mesh_reader;

/* ---- growing arrays ---- */

/* Grows the array whose pointer is at arrp (elements of size sz, capacity
 * *cap) to hold at least need elements. */
static bool grow(void *arrp, size_t *cap, size_t need, size_t sz)
{
	if (need <= *cap)
		return true;
	size_t n = *cap ? *cap : 16;
	while (n < need)
		n = n > SIZE_MAX / 2 ? need : n * 2;
	if (n > SIZE_MAX / sz)
		return false;
	void *arr;
	memcpy(&arr, arrp, sizeof arr);
	void *q = realloc(arr, n * sz);
	if (!q)
		return false;
	memcpy(arrp, &q, sizeof q);
	*cap = n;
	return true;
}

/* Frees the arrays of m and empties it (not the struct itself). */
void mesh_data_free(mesh_data *m)
{
	if (!m)
		return;
	free(m->pos);
	free(m->nrm);
	free(m->tri);
	free(m->tri_nrm);
	*m = (mesh_data){ 0 };
}

/* Makes room for more positions, normals and triangles (see meshio.h). */
int mesh_reserve(mesh_data *m, size_t npos, size_t nnrm, size_t ntri)
{
	if (npos > SIZE_MAX - m->npos || nnrm > SIZE_MAX - m->nnrm || ntri > SIZE_MAX - m->ntri)
		return -1;
	if (!grow(&m->pos, &m->cap_pos, m->npos + npos, sizeof *m->pos) ||
	    !grow(&m->nrm, &m->cap_nrm, m->nnrm + nnrm, sizeof *m->nrm))
		return -1;
	if (m->ntri + ntri <= m->cap_tri)
		return 0;
	size_t cap = m->cap_tri;
	if (!grow(&m->tri, &cap, m->ntri + ntri, sizeof *m->tri))
		return -1;
	if (m->tri_nrm) {
		void *q = realloc(m->tri_nrm, cap * sizeof *m->tri_nrm);
		if (!q)
			return -1;
		m->tri_nrm = q;
	}
	m->cap_tri = cap;
	return 0;
}

/* Appends a position; returns its index, or SCENE_NONE when out of memory. */
uint32_t mesh_add_pos(mesh_data *m, v3 p)
{
	if (m->npos >= MESH_MAX_VERTICES || !grow(&m->pos, &m->cap_pos, m->npos + 1, sizeof *m->pos))
		return SCENE_NONE;
	m->pos[m->npos] = p;
	return (uint32_t)m->npos++;
}

/* The unit vector along n, safe from overflow and underflow; zero when n is
 * zero or not finite. */
static v3 unit_or_zero(v3 n)
{
	double s = v3_maxabs(n);
	if (!(s > 0) || !isfinite(s))
		return v3_make(0, 0, 0);
	return v3_norm(v3_make(n.x / s, n.y / s, n.z / s));
}

/* Appends a shading normal (normalised here); returns its index, or SCENE_NONE. */
uint32_t mesh_add_nrm(mesh_data *m, v3 n)
{
	if (m->nnrm >= MESH_MAX_VERTICES || !grow(&m->nrm, &m->cap_nrm, m->nnrm + 1, sizeof *m->nrm))
		return SCENE_NONE;
	m->nrm[m->nnrm] = unit_or_zero(n);
	return (uint32_t)m->nnrm++;
}

/* Makes room for one more triangle in tri (and tri_nrm when present). */
static bool mesh_room_tri(mesh_data *m)
{
	if (m->ntri >= MESH_MAX_TRIANGLES)
		return false;
	return m->ntri < m->cap_tri || mesh_reserve(m, 0, 0, 1) == 0;
}

/* Creates tri_nrm for the triangles so far, all corners without normals. */
static bool mesh_start_tri_nrm(mesh_data *m)
{
	size_t cap = m->cap_tri ? m->cap_tri : 16;
	m->tri_nrm = malloc(cap * sizeof *m->tri_nrm);
	if (!m->tri_nrm)
		return false;
	if (!m->cap_tri) {
		void *q = realloc(m->tri, cap * sizeof *m->tri);
		if (!q)
			return false;
		m->tri = q;
		m->cap_tri = cap;
	}
	for (size_t i = 0; i < m->ntri; i++)
		m->tri_nrm[i][0] = m->tri_nrm[i][1] = m->tri_nrm[i][2] = SCENE_NONE;
	return true;
}

/* True when the triangle a, b, c has exactly zero area. */
static bool mesh_tri_degenerate(const mesh_data *m, uint32_t a, uint32_t b, uint32_t c)
{
	if (a == b || b == c || a == c)
		return true;
	v3 n = v3_cross(v3_sub(m->pos[b], m->pos[a]), v3_sub(m->pos[c], m->pos[a]));
	return n.x == 0 && n.y == 0 && n.z == 0;
}

/* Appends a triangle (see meshio.h); 0, or -1 when out of memory. */
int mesh_add_tri(mesh_data *m, uint32_t a, uint32_t b, uint32_t c, const uint32_t *nrm)
{
	if (mesh_tri_degenerate(m, a, b, c)) {
		m->degenerate++;
		return 0;
	}
	bool smooth = nrm && (nrm[0] != SCENE_NONE || nrm[1] != SCENE_NONE || nrm[2] != SCENE_NONE);
	if (smooth && !m->tri_nrm && !mesh_start_tri_nrm(m))
		return -1;
	if (!mesh_room_tri(m))
		return -1;
	m->tri[m->ntri][0] = a;
	m->tri[m->ntri][1] = b;
	m->tri[m->ntri][2] = c;
	if (m->tri_nrm)
		for (int k = 0; k < 3; k++)
			m->tri_nrm[m->ntri][k] = smooth ? nrm[k] : SCENE_NONE;
	m->ntri++;
	return 0;
}

/* ---- messages ---- */

/* Writes a printable, quoted copy of the token at p (at most 24 bytes) into out. */
static const char *token_text(const char *p, const char *end, char out[112])
{
	size_t k = 0;
	out[k++] = '\'';
	for (int i = 0; i < 24 && p < end && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r'; i++, p++) {
		unsigned char c = (unsigned char)*p;
		if (c >= 0x20 && c < 0x7f)
			out[k++] = (char)c;
		else
			k += (size_t)snprintf(out + k, 5, "\\x%02x", c);
	}
	if (p < end && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r') {
		memcpy(out + k, "...", 3);
		k += 3;
	}
	out[k++] = '\'';
	out[k] = 0;
	if (k == 2)
		return p >= end ? "the end of the file" : "the end of the line";
	return out;
}

/* Records the message "name:line: ..." (or "name: byte N: ...") and returns code. */
static int rd_fail(mesh_reader *r, int code, const char *fmt, ...)
{
	if (!r->err || !r->errlen)
		return code;
	int k;
	if (r->binary)
		k = snprintf(r->err, r->errlen, "%s: byte %zu: ", r->name, (size_t)(r->p - r->buf));
	else
		k = snprintf(r->err, r->errlen, "%s:%ld: ", r->name, r->line);
	if (k < 0 || (size_t)k >= r->errlen)
		return code;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(r->err + k, r->errlen - (size_t)k, fmt, ap);
	va_end(ap);
	return code;
}

/* How much of the number just read, from tok to the cursor, a message shows
 * (at most 40 bytes, "..." following when cut). */
static int shown_len(const mesh_reader *r, const char *tok)
{
	return r->p - tok < 40 ? (int)(r->p - tok) : 40;
}

/* Reports that the token at the cursor is not what was expected. */
static int rd_expected(mesh_reader *r, const char *what)
{
	char t[112];
	return rd_fail(r, PN_EXIT_INPUT, "expected %s, found %s", what, token_text(r->p, r->end, t));
}

/* Reports that memory ran out. */
static int rd_oom(mesh_reader *r)
{
	return rd_fail(r, PN_EXIT_RESOURCE, "out of memory");
}

/* ---- numbers ---- */

/* Powers of ten that are exact in double precision. */
static const double exact_pow10[] = {
	1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
	1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22
};

/* True for an ASCII decimal digit. */
static inline bool is_digit(char c) { return (unsigned)(c - '0') < 10; }

/* A decimal number split up: value = (neg ? -1 : 1) * mant * 10^exp10,
 * exactly unless inexact (nonzero digits beyond the 19th were dropped). */
typedef struct decimal {
	uint64_t mant;
	long exp10;
	bool neg, inexact;
} decimal;

/* Reads the digits of [+-]digits[.digits] at p into d; returns the end, or
 * NULL when there is no digit. */
static const char *decimal_mantissa(const char *p, decimal *d)
{
	bool any = false;
	int ndig = 0;
	if (*p == '+' || *p == '-')
		d->neg = *p++ == '-';
	for (; *p == '0'; p++)
		any = true;
	for (; is_digit(*p); p++, any = true) {
		if (ndig < 19)
			d->mant = d->mant * 10 + (uint64_t)(*p - '0'), ndig++;
		else
			d->exp10++, d->inexact |= *p != '0';
	}
	if (*p == '.')
		for (p++; is_digit(*p); p++, any = true) {
			if (ndig < 19 && (ndig > 0 || *p != '0'))
				d->mant = d->mant * 10 + (uint64_t)(*p - '0'), ndig++, d->exp10--;
			else if (ndig == 0)
				d->exp10--;
			else
				d->inexact |= *p != '0';
		}
	return any ? p : NULL;
}

/* Reads an exponent (e|E)[+-]digits at p into d (clamped far beyond the
 * range of double); returns the end, p itself when there is none. */
static const char *decimal_exponent(const char *p, decimal *d)
{
	const char *q = p + 1;
	bool neg = false;
	long e = 0;
	if (*p != 'e' && *p != 'E')
		return p;
	if (*q == '+' || *q == '-')
		neg = *q++ == '-';
	if (!is_digit(*q))
		return p;
	for (; is_digit(*q); q++)
		if (e < 100000)
			e = e * 10 + (*q - '0');
	d->exp10 += neg ? -e : e;
	return q;
}

/* Parses a decimal number [+-]digits[.digits][(e|E)[+-]digits] at *pp and
 * advances *pp past it; false (and *pp unchanged) when there is none. The
 * result is correctly rounded: exactly when the digits and the power of ten
 * fit in a double (nearly every coordinate; Clinger's fast path), else by
 * strtod. Overflow gives an infinity, which callers reject. */
static bool num_parse(const char **pp, double *out)
{
	decimal d = { 0 };
	const char *p = decimal_mantissa(*pp, &d);
	if (!p)
		return false;
	p = decimal_exponent(p, &d);
	if (d.inexact || d.mant > (1ull << 53) || d.exp10 < -22 || d.exp10 > 22) {
		char *e;
		if (d.mant == 0 && !d.inexact)
			*out = d.neg ? -0.0 : 0.0;
		else if ((*out = strtod(*pp, &e)), e != p)
			return false;
		*pp = p;
		return true;
	}
	double v = d.exp10 < 0 ? (double)d.mant / exact_pow10[-d.exp10] : (double)d.mant * exact_pow10[d.exp10];
	*out = d.neg ? -v : v;
	*pp = p;
	return true;
}

/* Parses an optionally signed decimal integer at *pp (saturating at +-2^62). */
static bool int_parse(const char **pp, long long *out)
{
	const char *p = *pp;
	bool neg = false;
	if (*p == '+' || *p == '-')
		neg = *p++ == '-';
	if (!is_digit(*p))
		return false;
	long long v = 0;
	for (; is_digit(*p); p++)
		if (v < (1ll << 62) / 10)
			v = v * 10 + (*p - '0');
		else
			v = 1ll << 62;
	*out = neg ? -v : v;
	*pp = p;
	return true;
}

/* True when the word at p (ended by NUL, blank or newline) is one of
 * nan, inf, infinity in any case, with an optional sign. */
static bool is_nonfinite_word(const char *p)
{
	static const char *words[] = { "nan", "inf", "infinity" };
	if (*p == '+' || *p == '-')
		p++;
	for (size_t w = 0; w < sizeof words / sizeof *words; w++) {
		size_t n = strlen(words[w]), i = 0;
		while (i < n && (p[i] | 0x20) == words[w][i])
			i++;
		if (i == n && (p[n] == 0 || p[n] == ' ' || p[n] == '\t' || p[n] == '\r' || p[n] == '\n' || p[n] == '('))
			return true;
	}
	return false;
}

/* ---- text scanning ---- */

/* True at the end of the data. */
static inline bool at_end(const mesh_reader *r) { return r->p >= r->end; }

/* Skips blanks within a line, and backslash-newline continuations (OBJ). */
static inline void skip_blanks(mesh_reader *r)
{
	for (;;) {
		char c = *r->p;
		if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v')
			r->p++;
		else if (c == '\\' && r->p[1] == '\n')
			r->p += 2, r->line++;
		else if (c == '\\' && r->p[1] == '\r' && r->p[2] == '\n')
			r->p += 3, r->line++;
		else
			return;
	}
}

/* Skips to the start of the next line (not across continuations). */
static void skip_line(mesh_reader *r)
{
	const char *q = memchr(r->p, '\n', (size_t)(r->end - r->p));
	r->p = q ? q + 1 : r->end;
	if (q)
		r->line++;
}

/* Skips to the start of the next line, following backslash continuations. */
static void skip_statement(mesh_reader *r)
{
	for (;;) {
		const char *q = memchr(r->p, '\n', (size_t)(r->end - r->p));
		if (!q) {
			r->p = r->end;
			return;
		}
		r->p = q + 1;
		r->line++;
		bool cont = q > r->buf && (q[-1] == '\\' || (q[-1] == '\r' && q - 1 > r->buf && q[-2] == '\\'));
		if (!cont)
			return;
	}
}

/* Skips whitespace including newlines and '#' comments (OFF, ASCII PLY). */
static void skip_space(mesh_reader *r)
{
	while (r->p < r->end) {
		char c = *r->p;
		if (c == '\n')
			r->p++, r->line++;
		else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v')
			r->p++;
		else if (c == '#')
			skip_line(r);
		else
			return;
	}
}

/* True when the cursor is at a token boundary: blank, newline, comment or end. */
static inline bool at_boundary(const mesh_reader *r)
{
	char c = *r->p;
	return r->p >= r->end || c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '#' ||
	       c == '\f' || c == '\v' || (c == '\\' && (r->p[1] == '\n' || r->p[1] == '\r'));
}

/* Reads one finite number token (what names it for messages); 0 or an exit code. */
static int read_number(mesh_reader *r, const char *what, double *out)
{
	const char *start = r->p;
	char t[112];
	if (!num_parse(&r->p, out) || !at_boundary(r)) {
		r->p = start;
		if (is_nonfinite_word(r->p))
			return rd_fail(r, PN_EXIT_INPUT, "%s is not finite: %s", what, token_text(start, r->end, t));
		return rd_expected(r, what);
	}
	if (!isfinite(*out))
		return rd_fail(r, PN_EXIT_INPUT, "%s is beyond the range of double: %s", what,
			       token_text(start, r->end, t));
	return 0;
}

/* Reads three finite numbers separated by blanks (OBJ). */
static int read_v3_blanks(mesh_reader *r, const char *what, v3 *out)
{
	double c[3];
	for (int k = 0; k < 3; k++) {
		skip_blanks(r);
		int e = read_number(r, what, &c[k]);
		if (e)
			return e;
	}
	*out = v3_make(c[0], c[1], c[2]);
	return 0;
}

/* ---- faces ---- */

/* Makes room for n corners in the face scratch arrays. */
static bool face_room(mesh_reader *r, size_t n)
{
	if (n <= r->cap_face)
		return true;
	size_t c1 = r->cap_face, c2 = r->cap_face;
	if (!grow(&r->fv, &c1, n, sizeof *r->fv) || !grow(&r->fn, &c2, n, sizeof *r->fn))
		return false;
	r->cap_face = c1 < c2 ? c1 : c2;
	return true;
}

/* Newell's normal of the face of corners fv[0..n) (unnormalised). */
static v3 face_newell(const mesh_reader *r, size_t n)
{
	v3 s = { 0, 0, 0 };
	const v3 *pos = r->m->pos;
	for (size_t i = 0; i < n; i++) {
		v3 a = pos[r->fv[i]], b = pos[r->fv[(i + 1) % n]];
		s.x += (a.y - b.y) * (a.z + b.z);
		s.y += (a.z - b.z) * (a.x + b.x);
		s.z += (a.x - b.x) * (a.y + b.y);
	}
	return s;
}

/* True when every corner of the face turns the same way about nrm. */
static bool face_convex(const mesh_reader *r, size_t n, v3 nrm)
{
	const v3 *pos = r->m->pos;
	for (size_t i = 0; i < n; i++) {
		v3 a = pos[r->fv[i]], b = pos[r->fv[(i + 1) % n]], c = pos[r->fv[(i + 2) % n]];
		if (v3_dot(v3_cross(v3_sub(b, a), v3_sub(c, b)), nrm) < 0)
			return false;
	}
	return true;
}

/* Appends the triangle of face corners i, j, k. */
static int face_tri(mesh_reader *r, size_t i, size_t j, size_t k, bool smooth)
{
	uint32_t n[3] = { r->fn[i], r->fn[j], r->fn[k] };
	if (mesh_add_tri(r->m, r->fv[i], r->fv[j], r->fv[k], smooth ? n : NULL))
		return rd_oom(r);
	return 0;
}

/* Triangulates a concave face by ear clipping (a fan if it is not simple). */
static int face_concave(mesh_reader *r, size_t n, v3 nrm, bool smooth)
{
	if (n > MESH_MAX_CONCAVE)
		return rd_fail(r, PN_EXIT_RESOURCE, "concave face with %zu vertices (at most %d supported)",
			       n, MESH_MAX_CONCAVE);
	if (n > r->cap_concave) {
		v3 *p = realloc(r->fpts, n * sizeof *p);
		if (p)
			r->fpts = p;
		int (*t)[3] = realloc(r->ftris, n * sizeof *t);
		if (t)
			r->ftris = t;
		if (!p || !t)
			return rd_oom(r);
		r->cap_concave = n;
	}
	for (size_t i = 0; i < n; i++)
		r->fpts[i] = r->m->pos[r->fv[i]];
	int nt = poly_triangulate(r->fpts, (int)n, v3_norm(nrm), r->ftris);
	if (nt < 0) {
		for (size_t i = 1; i + 1 < n; i++)
			if (face_tri(r, 0, i, i + 1, smooth))
				return PN_EXIT_RESOURCE;
		return 0;
	}
	for (int t = 0; t < nt; t++)
		if (face_tri(r, (size_t)r->ftris[t][0], (size_t)r->ftris[t][1], (size_t)r->ftris[t][2], smooth))
			return PN_EXIT_RESOURCE;
	return 0;
}

/* Appends the face of n validated corners fv (normals fn when smooth):
 * directly, as a fan when convex, by ear clipping otherwise. */
static int face_emit(mesh_reader *r, size_t n, bool smooth)
{
	if (n == 3)
		return face_tri(r, 0, 1, 2, smooth);
	v3 nrm = face_newell(r, n);
	if (n > 3 && !face_convex(r, n, nrm))
		return face_concave(r, n, nrm, smooth);
	for (size_t i = 1; i + 1 < n; i++)
		if (face_tri(r, 0, i, i + 1, smooth))
			return PN_EXIT_RESOURCE;
	return 0;
}

/* ---- OBJ ---- */

/* Resolves a 1-based or negative (relative) OBJ index i, written at tok up
 * to r->p (named as written: a huge one saturates in i), against count items. */
static int obj_index(mesh_reader *r, long long i, const char *tok, size_t count, const char *what, uint32_t *out)
{
	long long k = i > 0 ? i - 1 : (long long)count + i;
	int len = shown_len(r, tok);
	if (i == 0 || k < 0 || (unsigned long long)k >= count)
		return rd_fail(r, PN_EXIT_INPUT, "%s index %.*s%s out of range (%zu defined so far)", what, len, tok,
			       r->p - tok > len ? "..." : "", count);
	*out = (uint32_t)k;
	return 0;
}

/* Reads one corner "v", "v/vt", "v//vn" or "v/vt/vn" into fv[n], fn[n]. */
static int obj_corner(mesh_reader *r, size_t n, bool *has_nrm)
{
	long long i;
	uint32_t vt;
	const char *tok = r->p;
	if (!int_parse(&r->p, &i))
		return rd_expected(r, "a vertex index");
	int e = obj_index(r, i, tok, r->m->npos, "vertex", &r->fv[n]);
	r->fn[n] = SCENE_NONE;
	if (e || *r->p != '/')
		return e;
	r->p++;
	if (*r->p != '/') {
		tok = r->p;
		if (!int_parse(&r->p, &i))
			return rd_expected(r, "a texture coordinate index");
		if ((e = obj_index(r, i, tok, r->nvt, "texture coordinate", &vt)))
			return e;
		if (*r->p != '/')
			return 0;
	}
	r->p++;
	tok = r->p;
	if (!int_parse(&r->p, &i))
		return rd_expected(r, "a normal index");
	uint32_t k = 0;
	if ((e = obj_index(r, i, tok, r->m->nnrm, "normal", &k)))
		return e;
	const v3 *nv = &r->m->nrm[k];
	if (nv->x != 0 || nv->y != 0 || nv->z != 0)
		r->fn[n] = k, *has_nrm = true;
	return 0;
}

/* Reads the rest of an "f" statement and appends its triangles. */
static int obj_face(mesh_reader *r)
{
	size_t n = 0;
	bool has_nrm = false;
	for (;;) {
		skip_blanks(r);
		if (at_end(r) || *r->p == '\n' || *r->p == '#')
			break;
		if (!face_room(r, n + 1))
			return rd_oom(r);
		int e = obj_corner(r, n, &has_nrm);
		if (e)
			return e;
		if (!at_boundary(r))
			return rd_expected(r, "a face corner (v, v/vt, v//vn or v/vt/vn)");
		n++;
	}
	if (n < 3)
		return rd_fail(r, PN_EXIT_INPUT, "face with %zu vertices (at least 3 needed)", n);
	return face_emit(r, n, has_nrm);
}

/* Reads the rest of a "v" statement (extra numbers, w or a colour, ignored). */
static int obj_vertex(mesh_reader *r)
{
	v3 p;
	int e = read_v3_blanks(r, "a vertex coordinate", &p);
	if (e)
		return e;
	for (;;) {
		skip_blanks(r);
		if (at_end(r) || *r->p == '\n' || *r->p == '#')
			break;
		double extra;
		if ((e = read_number(r, "a vertex weight or colour", &extra)))
			return e;
	}
	if (r->m->npos >= MESH_MAX_VERTICES)
		return rd_fail(r, PN_EXIT_RESOURCE, "more than %zu vertices", MESH_MAX_VERTICES);
	return mesh_add_pos(r->m, p) == SCENE_NONE ? rd_oom(r) : 0;
}

/* Reads the rest of a "vn" statement. */
static int obj_normal(mesh_reader *r)
{
	v3 n;
	int e = read_v3_blanks(r, "a normal coordinate", &n);
	if (e)
		return e;
	if (r->m->nnrm >= MESH_MAX_VERTICES)
		return rd_fail(r, PN_EXIT_RESOURCE, "more than %zu normals", MESH_MAX_VERTICES);
	return mesh_add_nrm(r->m, n) == SCENE_NONE ? rd_oom(r) : 0;
}

/* True when the keyword of length n at w is an OBJ statement that carries
 * nothing penumbra imports (texture, grouping, materials, curves, ...). */
static bool obj_ignored(const char *w, size_t n)
{
	static const char *names[] = { "vt", "vp", "o", "g", "s", "mg", "usemtl", "mtllib", "l", "p",
		"lod", "bevel", "c_interp", "d_interp", "shadow_obj", "trace_obj", "maplib", "usemap",
		"cstype", "deg", "bmat", "step", "curv", "curv2", "surf", "parm", "trim", "hole", "scrv",
		"sp", "end", "con", "ctech", "stech", "call", "csh" };
	for (size_t i = 0; i < sizeof names / sizeof *names; i++)
		if (strlen(names[i]) == n && memcmp(names[i], w, n) == 0)
			return true;
	return false;
}

/* Parses one OBJ statement whose keyword is w[0..n). */
static int obj_statement(mesh_reader *r, const char *w, size_t n)
{
	if (n == 1 && w[0] == 'v')
		return obj_vertex(r);
	if (n == 1 && w[0] == 'f')
		return obj_face(r);
	if (n == 2 && w[0] == 'v' && w[1] == 'n')
		return obj_normal(r);
	if (n == 2 && w[0] == 'v' && w[1] == 't')
		r->nvt++;
	if (obj_ignored(w, n)) {
		skip_statement(r);
		return -1;
	}
	r->p = w;
	char t[112];
	return rd_fail(r, PN_EXIT_INPUT, "unknown OBJ statement %s", token_text(w, r->end, t));
}

/* Parses a whole OBJ file. */
static int obj_parse(mesh_reader *r)
{
	while (!at_end(r)) {
		skip_blanks(r);
		if (at_end(r))
			break;
		if (*r->p == '\n' || *r->p == '#') {
			skip_line(r);
			continue;
		}
		const char *w = r->p;
		while (!at_boundary(r))
			r->p++;
		int e = obj_statement(r, w, (size_t)(r->p - w));
		if (e == -1)
			continue;
		if (e)
			return e;
		skip_blanks(r);
		if (!at_end(r) && *r->p != '\n' && *r->p != '#')
			return rd_expected(r, "the end of the line");
		skip_line(r);
	}
	return 0;
}

/* ---- OFF ---- */

/* What an OFF header announces about each vertex line. */
typedef struct off_header {
	bool normals, homogeneous, trailing; /* N, 4, and C or ST (rest of line skipped) */
} off_header;

/* Parses the OFF keyword [ST][C][N][4][n]OFF at the cursor. */
static int off_keyword(mesh_reader *r, off_header *h)
{
	const char *p = r->p;
	bool ndim = false;
	if (p[0] == 'S' && p[1] == 'T')
		p += 2, h->trailing = true;
	if (*p == 'C')
		p++, h->trailing = true;
	if (*p == 'N')
		p++, h->normals = true;
	if (*p == '4')
		p++, h->homogeneous = true;
	if (*p == 'n')
		p++, ndim = true;
	if (strncmp(p, "OFF", 3) != 0)
		return rd_expected(r, "an OFF header ([ST][C][N][4][n]OFF)");
	r->p = p + 3;
	if (!at_boundary(r))
		return rd_expected(r, "an OFF header ([ST][C][N][4][n]OFF)");
	skip_blanks(r);
	if (strncmp(r->p, "BINARY", 6) == 0)
		return rd_fail(r, PN_EXIT_INPUT, "binary OFF is not supported (convert it to ASCII OFF or PLY)");
	if (ndim) {
		long long d;
		skip_space(r);
		if (!int_parse(&r->p, &d))
			return rd_expected(r, "the dimension of an nOFF file");
		if (d != 3)
			return rd_fail(r, PN_EXIT_INPUT, "nOFF dimension %lld (only 3 is supported)", d);
	}
	return 0;
}

/* Reads a non-negative integer token after whitespace (OFF, ASCII PLY). */
static int read_count(mesh_reader *r, const char *what, long long *out)
{
	skip_space(r);
	if (at_end(r))
		return rd_fail(r, PN_EXIT_INPUT, "truncated: the file ends where %s was expected", what);
	const char *tok = r->p;
	if (!int_parse(&r->p, out) || !at_boundary(r))
		return rd_expected(r, what);
	if (*out < 0)
		return rd_fail(r, PN_EXIT_INPUT, "%s is negative: %lld", what, *out);
	if (*out >= 1ll << 62) { /* int_parse saturated: name it as written */
		int len = shown_len(r, tok);
		return rd_fail(r, PN_EXIT_INPUT, "%s is too large: %.*s%s", what, len, tok, r->p - tok > len ? "..." : "");
	}
	return 0;
}

/* Reads a finite number token after whitespace; what names it for messages. */
static int read_spaced_number(mesh_reader *r, const char *what, double *out)
{
	skip_space(r);
	if (at_end(r))
		return rd_fail(r, PN_EXIT_INPUT, "truncated: the file ends where %s was expected", what);
	return read_number(r, what, out);
}

/* Checks that k numbers fit in what is left of the file (at least two bytes
 * each but the last), so that announced counts never allocate hugely. */
static bool fits_numbers(const mesh_reader *r, unsigned long long k)
{
	size_t left = (size_t)(r->end - r->p);
	return k == 0 || k <= (left + 1) / 2;
}

/* Reads one OFF vertex line. */
static int off_vertex(mesh_reader *r, const off_header *h, bool *smooth)
{
	double c[4] = { 0, 0, 0, 1 }, n[3];
	int e;
	for (int k = 0; k < (h->homogeneous ? 4 : 3); k++)
		if ((e = read_spaced_number(r, "a vertex coordinate", &c[k])))
			return e;
	if (h->homogeneous && c[3] == 0)
		return rd_fail(r, PN_EXIT_INPUT, "homogeneous vertex coordinate w = 0");
	for (int k = 0; h->normals && k < 3; k++)
		if ((e = read_spaced_number(r, "a normal coordinate", &n[k])))
			return e;
	if (h->trailing) {
		skip_blanks(r);
		skip_line(r);
	}
	v3 p = v3_scale(v3_make(c[0], c[1], c[2]), 1.0 / c[3]);
	if (!v3_finite(p))
		return rd_fail(r, PN_EXIT_INPUT, "a vertex coordinate is not finite");
	if (mesh_add_pos(r->m, p) == SCENE_NONE)
		return rd_oom(r);
	if (h->normals) {
		if (mesh_add_nrm(r->m, v3_make(n[0], n[1], n[2])) == SCENE_NONE)
			return rd_oom(r);
		*smooth |= n[0] != 0 || n[1] != 0 || n[2] != 0;
	}
	return 0;
}

/* Reads one OFF face line (colour fields after the indices are ignored). */
static int off_face(mesh_reader *r, size_t nv, bool smooth)
{
	long long n, i;
	int e = read_count(r, "a face's vertex count", &n);
	if (e)
		return e;
	if (n < 3)
		return rd_fail(r, PN_EXIT_INPUT, "face with %lld vertices (at least 3 needed)", n);
	if (!fits_numbers(r, (unsigned long long)n))
		return rd_fail(r, PN_EXIT_INPUT, "truncated: a face of %lld vertices does not fit in the rest of the file", n);
	if (!face_room(r, (size_t)n))
		return rd_oom(r);
	for (long long k = 0; k < n; k++) {
		if ((e = read_count(r, "a vertex index", &i)))
			return e;
		if ((unsigned long long)i >= nv)
			return rd_fail(r, PN_EXIT_INPUT, "vertex index %lld out of range (%zu vertices)", i, nv);
		r->fv[k] = (uint32_t)i;
		r->fn[k] = smooth && v3_maxabs(r->m->nrm[i]) > 0 ? (uint32_t)i : SCENE_NONE;
	}
	skip_blanks(r);
	skip_line(r);
	return face_emit(r, (size_t)n, smooth);
}

/* True when only blanks or a comment are left on the cursor's line. */
static bool at_line_end(mesh_reader *r)
{
	skip_blanks(r);
	return at_end(r) || *r->p == '\n' || *r->p == '#';
}

/* Reads the edge count, which many writers leave out: the number after the
 * face count on its line, or a whole number alone on the next line (a line
 * of vertex coordinates holds three); when neither, there is none. */
static int off_edge_count(mesh_reader *r)
{
	long long ne;
	if (!at_line_end(r))
		return read_count(r, "the edge count", &ne);
	const char *line_end = r->p;
	int line = r->line;
	skip_space(r);
	const char *start = r->p;
	if (int_parse(&r->p, &ne) && at_boundary(r) && at_line_end(r)) {
		r->p = start;
		return read_count(r, "the edge count", &ne);
	}
	r->p = line_end, r->line = line;
	return 0;
}

/* Parses the OFF header: the keyword, which may be left out (Geomview's
 * files: "recommended but optional"), and the counts. */
static int off_header_counts(mesh_reader *r, off_header *h, long long *nv, long long *nf)
{
	int e;
	skip_space(r);
	if (!is_digit(*r->p) && (e = off_keyword(r, h)))
		return e;
	if ((e = read_count(r, "the vertex count", nv)) || (e = read_count(r, "the face count", nf)))
		return e;
	return off_edge_count(r);
}

/* Checks for text after the faces the header announces: the format ends the
 * file there, so it is ignored, with a warning, as it most likely means a
 * face count that is wrong. Always 0. */
static int off_trailing(mesh_reader *r, long long nf)
{
	skip_space(r);
	if (at_end(r))
		return 0;
	return rd_fail(r, PN_EXIT_OK, "more lines after the %lld face%s that the header announces, "
		       "ignored (is the face count right?)", nf, nf == 1 ? "" : "s");
}

/* Parses a whole OFF file. */
static int off_parse(mesh_reader *r)
{
	off_header h = { 0 };
	long long nv, nf;
	bool smooth = false;
	int e = off_header_counts(r, &h, &nv, &nf);
	if (e)
		return e;
	int per_vertex = (h.homogeneous ? 4 : 3) + (h.normals ? 3 : 0);
	if ((unsigned long long)nv > MESH_MAX_VERTICES || (unsigned long long)nf > MESH_MAX_TRIANGLES ||
	    !fits_numbers(r, (unsigned long long)nv * per_vertex + (unsigned long long)nf * 4))
		return rd_fail(r, PN_EXIT_INPUT, "vertex count %lld and face count %lld need more than the %zu "
			       "bytes that follow (truncated or corrupt file)",
			       nv, nf, (size_t)(r->end - r->p));
	mesh_data *m = r->m;
	if (mesh_reserve(m, (size_t)nv, h.normals ? (size_t)nv : 0, (size_t)nf))
		return rd_oom(r);
	for (long long i = 0; i < nv; i++)
		if ((e = off_vertex(r, &h, &smooth)))
			return e;
	for (long long i = 0; i < nf; i++)
		if ((e = off_face(r, (size_t)nv, smooth)))
			return e;
	return off_trailing(r, nf);
}

/* ---- PLY ---- */

/* Scalar types of PLY properties. */
enum ply_type { PLY_NONE, PLY_I8, PLY_U8, PLY_I16, PLY_U16, PLY_I32, PLY_U32, PLY_F32, PLY_F64 };

/* Size in bytes of each ply_type in binary files. */
static const size_t ply_size[] = { 0, 1, 1, 2, 2, 4, 4, 4, 8 };

/* One property of an element: a scalar, or a list (count_type set). */
typedef struct ply_prop {
	const char *name;
	size_t nlen;
	enum ply_type type, count_type;
} ply_prop;

/* One element of the header with its properties. */
typedef struct ply_elem {
	const char *name;
	size_t nlen;
	unsigned long long count;
	long line;
	int nprops;
	ply_prop props[PLY_MAX_PROPS];
} ply_elem;

/* The parsed header. */
typedef struct ply_header {
	int format; /* 0 ascii, 1 binary little endian, 2 binary big endian */
	int nelems;
	ply_elem elems[PLY_MAX_ELEMENTS];
} ply_header;

/* True when the n bytes at w spell the NUL-terminated s. */
static bool word_is(const char *w, size_t n, const char *s)
{
	return strlen(s) == n && memcmp(w, s, n) == 0;
}

/* Reads the next blank-separated word of the current header line. */
static size_t header_word(mesh_reader *r, const char **w)
{
	while (*r->p == ' ' || *r->p == '\t' || *r->p == '\r')
		r->p++;
	*w = r->p;
	while (r->p < r->end && *r->p != ' ' && *r->p != '\t' && *r->p != '\r' && *r->p != '\n')
		r->p++;
	return (size_t)(r->p - *w);
}

/* Maps a PLY type name to its type. */
static enum ply_type ply_type_named(const char *w, size_t n)
{
	static const char *names[] = { "", "char", "uchar", "short", "ushort", "int", "uint", "float", "double" };
	static const char *sized[] = { "", "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64" };
	for (int t = PLY_I8; t <= PLY_F64; t++)
		if (word_is(w, n, names[t]) || word_is(w, n, sized[t]))
			return (enum ply_type)t;
	return PLY_NONE;
}

/* Parses "property TYPE NAME" or "property list CTYPE TYPE NAME". */
static int ply_property(mesh_reader *r, ply_header *h)
{
	const char *w;
	size_t n = header_word(r, &w);
	if (h->nelems == 0)
		return rd_fail(r, PN_EXIT_INPUT, "property before any element");
	ply_elem *el = &h->elems[h->nelems - 1];
	if (el->nprops >= PLY_MAX_PROPS)
		return rd_fail(r, PN_EXIT_RESOURCE, "more than %d properties in one element", PLY_MAX_PROPS);
	ply_prop *pr = &el->props[el->nprops];
	pr->count_type = PLY_NONE;
	if (word_is(w, n, "list")) {
		n = header_word(r, &w);
		pr->count_type = ply_type_named(w, n);
		if (pr->count_type == PLY_NONE || pr->count_type >= PLY_F32) {
			r->p = w;
			return rd_expected(r, "an integer type for the list count");
		}
		n = header_word(r, &w);
	}
	if ((pr->type = ply_type_named(w, n)) == PLY_NONE) {
		r->p = w;
		return rd_expected(r, "a property type (char, uchar, short, ushort, int, uint, float, double)");
	}
	pr->nlen = header_word(r, &pr->name);
	if (pr->nlen == 0)
		return rd_expected(r, "a property name");
	el->nprops++;
	return 0;
}

/* Parses "element NAME COUNT". */
static int ply_element(mesh_reader *r, ply_header *h)
{
	if (h->nelems >= PLY_MAX_ELEMENTS)
		return rd_fail(r, PN_EXIT_RESOURCE, "more than %d elements", PLY_MAX_ELEMENTS);
	ply_elem *el = &h->elems[h->nelems];
	el->nlen = header_word(r, &el->name);
	el->line = r->line;
	el->nprops = 0;
	const char *w;
	header_word(r, &w);
	r->p = w;
	long long c;
	if (el->nlen == 0 || !int_parse(&r->p, &c) || c < 0 || !at_boundary(r))
		return rd_expected(r, "an element count");
	el->count = (unsigned long long)c;
	h->nelems++;
	return 0;
}

/* Parses "format ascii|binary_little_endian|binary_big_endian 1.0". */
static int ply_format(mesh_reader *r, ply_header *h)
{
	const char *w;
	size_t n = header_word(r, &w);
	if (word_is(w, n, "ascii"))
		h->format = 0;
	else if (word_is(w, n, "binary_little_endian"))
		h->format = 1;
	else if (word_is(w, n, "binary_big_endian"))
		h->format = 2;
	else {
		r->p = w;
		return rd_expected(r, "ascii, binary_little_endian or binary_big_endian");
	}
	n = header_word(r, &w);
	if (word_is(w, n, "1.0"))
		return 0;
	r->p = w;
	if (n == 0)
		return rd_expected(r, "the format version 1.0");
	char t[112];
	return rd_fail(r, PN_EXIT_INPUT, "unknown PLY format version %s (penumbra reads version 1.0)",
		       token_text(w, r->end, t));
}

/* Parses one header line; 1 after end_header, 0 otherwise, or an exit code. */
static int ply_header_line(mesh_reader *r, ply_header *h, bool *have_format)
{
	const char *w;
	size_t n = header_word(r, &w);
	int e = 0;
	if (word_is(w, n, "comment") || word_is(w, n, "obj_info") || n == 0) {
		r->p = memchr(r->p, '\n', (size_t)(r->end - r->p));
		if (!r->p)
			r->p = r->end;
		return 0;
	}
	if (word_is(w, n, "end_header")) {
		if (!*have_format)
			return rd_fail(r, PN_EXIT_INPUT, "no format line in the header");
		return 1;
	}
	if (word_is(w, n, "format"))
		e = ply_format(r, h), *have_format = true;
	else if (word_is(w, n, "element"))
		e = ply_element(r, h);
	else if (word_is(w, n, "property"))
		e = ply_property(r, h);
	else {
		r->p = w;
		char t[112];
		return rd_fail(r, PN_EXIT_INPUT, "unknown PLY header line %s", token_text(w, r->end, t));
	}
	if (e)
		return e;
	const char *extra;
	if (header_word(r, &extra)) {
		r->p = extra;
		return rd_expected(r, "the end of the header line");
	}
	return 0;
}

/* Parses the header up to and including the end_header line. */
static int ply_parse_header(mesh_reader *r, ply_header *h)
{
	bool have_format = false;
	if (strncmp(r->p, "ply", 3) != 0)
		return rd_fail(r, PN_EXIT_INPUT, "not a PLY file (it does not start with 'ply')");
	r->p += 3;
	if (*r->p == '\r')
		r->p++;
	if (*r->p != '\n')
		return rd_expected(r, "a newline after 'ply'");
	for (;;) {
		if (at_end(r))
			return rd_fail(r, PN_EXIT_INPUT, "truncated: the header has no end_header line");
		r->p++;
		r->line++;
		int e = ply_header_line(r, h, &have_format);
		if (e == 1)
			break;
		if (e)
			return e;
		if (!at_end(r) && *r->p != '\n')
			return rd_expected(r, "the end of the header line");
	}
	while (*r->p == ' ' || *r->p == '\t' || *r->p == '\r')
		r->p++;
	if (!at_end(r) && *r->p != '\n')
		return rd_expected(r, "a newline after end_header");
	if (!at_end(r))
		r->p++, r->line++;
	return 0;
}

/* Decodes an unsigned integer of n bytes in the file's byte order. */
static uint64_t ply_bytes(const unsigned char *b, size_t n, bool big)
{
	uint64_t v = 0;
	for (size_t i = 0; i < n; i++)
		v |= (uint64_t)b[big ? n - 1 - i : i] << (8 * i);
	return v;
}

/* Decodes one binary value of type t at b. */
static double ply_decode(const unsigned char *b, enum ply_type t, bool big)
{
	uint64_t u = ply_bytes(b, ply_size[t], big);
	switch (t) {
	case PLY_I8: return (int8_t)u;
	case PLY_U8: return (uint8_t)u;
	case PLY_I16: return (int16_t)u;
	case PLY_U16: return (uint16_t)u;
	case PLY_I32: return (int32_t)u;
	case PLY_U32: return (uint32_t)u;
	case PLY_F32: { uint32_t w = (uint32_t)u; float f; memcpy(&f, &w, 4); return f; }
	case PLY_F64: { double d; memcpy(&d, &u, 8); return d; }
	default: return 0;
	}
}

/* Reads one value of type t (ASCII or binary); what names it for messages. */
static int ply_value(mesh_reader *r, const ply_header *h, enum ply_type t, const char *what, double *out)
{
	if (h->format == 0) {
		int e = read_spaced_number(r, what, out);
		if (e)
			return e;
		if (t < PLY_F32 && *out != floor(*out))
			return rd_fail(r, PN_EXIT_INPUT, "%s is not an integer: %.17g", what, *out);
		return 0;
	}
	if ((size_t)(r->end - r->p) < ply_size[t])
		return rd_fail(r, PN_EXIT_INPUT, "truncated: the file ends inside %s", what);
	*out = ply_decode((const unsigned char *)r->p, t, h->format == 2);
	r->p += ply_size[t];
	if (!isfinite(*out))
		return rd_fail(r, PN_EXIT_INPUT, "%s is not finite", what);
	return 0;
}

/* Reads a list count and checks that the items can fit in the rest of the file. */
static int ply_list_count(mesh_reader *r, const ply_header *h, const ply_prop *pr, size_t *out)
{
	double c;
	int e = ply_value(r, h, pr->count_type, "a list count", &c);
	if (e)
		return e;
	if (c < 0)
		return rd_fail(r, PN_EXIT_INPUT, "negative list count %.0f", c);
	size_t left = (size_t)(r->end - r->p);
	size_t most = h->format == 0 ? (left + 1) / 2 : left / ply_size[pr->type];
	if (c > (double)most)
		return rd_fail(r, PN_EXIT_INPUT, "truncated: a list of %.0f items does not fit in the rest of the file", c);
	*out = (size_t)c;
	return 0;
}

/* Reads past a property we do not use. */
static int ply_skip_prop(mesh_reader *r, const ply_header *h, const ply_prop *pr)
{
	double v;
	size_t n = 1;
	int e;
	if (pr->count_type != PLY_NONE && (e = ply_list_count(r, h, pr, &n)))
		return e;
	if (h->format != 0) {
		if ((size_t)(r->end - r->p) / ply_size[pr->type] < n)
			return rd_fail(r, PN_EXIT_INPUT, "truncated: the file ends inside a property");
		r->p += n * ply_size[pr->type];
		return 0;
	}
	for (size_t i = 0; i < n; i++)
		if ((e = ply_value(r, h, pr->type, "a property value", &v)))
			return e;
	return 0;
}

/* Smallest number of bytes one instance of el can take. */
static unsigned long long ply_min_bytes(const ply_header *h, const ply_elem *el)
{
	unsigned long long s = 0;
	for (int i = 0; i < el->nprops; i++)
		s += h->format == 0 ? 2 : ply_size[el->props[i].count_type != PLY_NONE ? el->props[i].count_type
										: el->props[i].type];
	return s;
}

/* Checks an element's announced count against the bytes left in the file. */
static int ply_check_count(mesh_reader *r, const ply_header *h, const ply_elem *el)
{
	unsigned long long min = ply_min_bytes(h, el);
	size_t left = (size_t)(r->end - r->p) + (h->format == 0);
	if (min && el->count > left / min) {
		long line = r->line;
		r->line = el->line;
		bool bin = r->binary;
		r->binary = false;
		rd_fail(r, PN_EXIT_INPUT, "element '%.*s' count %llu needs more than the %zu bytes that "
			"follow (truncated or corrupt file)", (int)el->nlen, el->name, el->count,
			(size_t)(r->end - r->p));
		r->line = line, r->binary = bin;
		return PN_EXIT_INPUT;
	}
	return 0;
}

/* Index of the property named s in el, or -1. */
static int ply_find(const ply_elem *el, const char *s)
{
	for (int i = 0; i < el->nprops; i++)
		if (word_is(el->props[i].name, el->props[i].nlen, s))
			return i;
	return -1;
}

/* Reads the vertex element: x y z, and nx ny nz when all three are present. */
static int ply_vertices(mesh_reader *r, const ply_header *h, const ply_elem *el, bool *smooth)
{
	int ix = ply_find(el, "x"), iy = ply_find(el, "y"), iz = ply_find(el, "z");
	int inx = ply_find(el, "nx"), iny = ply_find(el, "ny"), inz = ply_find(el, "nz");
	int want[PLY_MAX_PROPS];
	if (ix < 0 || iy < 0 || iz < 0 || el->props[ix].count_type || el->props[iy].count_type ||
	    el->props[iz].count_type)
		return rd_fail(r, PN_EXIT_INPUT, "the vertex element has no scalar x, y and z properties");
	bool normals = inx >= 0 && iny >= 0 && inz >= 0;
	for (int i = 0; i < el->nprops; i++)
		want[i] = el->props[i].count_type != PLY_NONE ? -1 : i == ix ? 0 : i == iy ? 1 : i == iz ? 2 :
			  !normals ? -1 : i == inx ? 3 : i == iny ? 4 : i == inz ? 5 : -1;
	if (el->count > MESH_MAX_VERTICES)
		return rd_fail(r, PN_EXIT_RESOURCE, "more than %zu vertices", MESH_MAX_VERTICES);
	mesh_data *m = r->m;
	if (mesh_reserve(m, (size_t)el->count, normals ? (size_t)el->count : 0, 0))
		return rd_oom(r);
	for (unsigned long long k = 0; k < el->count; k++) {
		double c[6] = { 0 };
		for (int i = 0; i < el->nprops; i++) {
			int e = want[i] < 0 ? ply_skip_prop(r, h, &el->props[i])
					    : ply_value(r, h, el->props[i].type, want[i] < 3 ? "a vertex coordinate" : "a normal coordinate", &c[want[i]]);
			if (e)
				return e;
		}
		m->pos[m->npos++] = v3_make(c[0], c[1], c[2]);
		if (normals)
			m->nrm[m->nnrm++] = unit_or_zero(v3_make(c[3], c[4], c[5]));
		*smooth |= normals && (c[3] != 0 || c[4] != 0 || c[5] != 0);
	}
	return 0;
}

/* Reads one face's index list into fv/fn and appends its triangles. */
static int ply_face_list(mesh_reader *r, const ply_header *h, const ply_prop *pr, bool smooth)
{
	size_t n;
	int e = ply_list_count(r, h, pr, &n);
	if (e)
		return e;
	if (!face_room(r, n))
		return rd_oom(r);
	for (size_t k = 0; k < n; k++) {
		double v;
		if ((e = ply_value(r, h, pr->type, "a vertex index", &v)))
			return e;
		if (v < 0 || v >= (double)r->m->npos)
			return rd_fail(r, PN_EXIT_INPUT, "vertex index %.0f out of range (%zu vertices)", v, r->m->npos);
		r->fv[k] = (uint32_t)v;
		r->fn[k] = smooth && v3_maxabs(r->m->nrm[r->fv[k]]) > 0 ? r->fv[k] : SCENE_NONE;
	}
	if (n < 3)
		return rd_fail(r, PN_EXIT_INPUT, "face with %zu vertices (at least 3 needed)", n);
	return face_emit(r, n, smooth);
}

/* Reads the face element: the vertex_indices (or vertex_index) list. */
static int ply_faces(mesh_reader *r, const ply_header *h, const ply_elem *el, bool have_vertices, bool smooth)
{
	int il = ply_find(el, "vertex_indices");
	if (il < 0)
		il = ply_find(el, "vertex_index");
	if (il < 0 || el->props[il].count_type == PLY_NONE)
		return rd_fail(r, PN_EXIT_INPUT, "the face element has no vertex_indices list");
	if (!have_vertices && el->count > 0)
		return rd_fail(r, PN_EXIT_INPUT, "faces before the vertex element are not supported");
	if (el->count > MESH_MAX_TRIANGLES)
		return rd_fail(r, PN_EXIT_RESOURCE, "more than %zu faces", MESH_MAX_TRIANGLES);
	const ply_prop *pl = &el->props[il];
	size_t left = (size_t)(r->end - r->p);
	size_t min_face = h->format == 0 ? 8 : ply_size[pl->count_type] + 3 * ply_size[pl->type];
	size_t expect = el->count < left / min_face ? (size_t)el->count : left / min_face;
	if (mesh_reserve(r->m, 0, 0, expect))
		return rd_oom(r);
	for (unsigned long long k = 0; k < el->count; k++)
		for (int i = 0; i < el->nprops; i++) {
			int e = i == il ? ply_face_list(r, h, &el->props[i], smooth) : ply_skip_prop(r, h, &el->props[i]);
			if (e)
				return e;
		}
	return 0;
}

/* Reads past an element we do not use (in O(1) when its size is fixed). */
static int ply_skip_elem(mesh_reader *r, const ply_header *h, const ply_elem *el)
{
	bool fixed = h->format != 0;
	unsigned long long size = 0;
	for (int i = 0; i < el->nprops; i++) {
		fixed &= el->props[i].count_type == PLY_NONE;
		size += ply_size[el->props[i].type];
	}
	if (fixed) {
		r->p += (size_t)(el->count * size); /* fits: checked by ply_check_count */
		return 0;
	}
	for (unsigned long long k = 0; k < el->count && el->nprops; k++)
		for (int i = 0; i < el->nprops; i++) {
			int e = ply_skip_prop(r, h, &el->props[i]);
			if (e)
				return e;
		}
	return 0;
}

/* Parses the body, element by element. */
static int ply_parse_body(mesh_reader *r, const ply_header *h)
{
	bool have_vertices = false, have_faces = false, smooth = false;
	r->binary = h->format != 0;
	for (int i = 0; i < h->nelems; i++) {
		const ply_elem *el = &h->elems[i];
		int e = ply_check_count(r, h, el);
		bool is_vertex = word_is(el->name, el->nlen, "vertex") && !have_vertices;
		bool is_face = word_is(el->name, el->nlen, "face") && !have_faces;
		if (!e && is_vertex)
			e = ply_vertices(r, h, el, &smooth), have_vertices = true;
		else if (!e && is_face)
			e = ply_faces(r, h, el, have_vertices, smooth), have_faces = true;
		else if (!e)
			e = ply_skip_elem(r, h, el);
		if (e)
			return e;
	}
	return 0;
}

/* Parses a whole PLY file. */
static int ply_parse(mesh_reader *r)
{
	ply_header *h = calloc(1, sizeof *h);
	if (!h)
		return rd_oom(r);
	int e = ply_parse_header(r, h);
	if (!e)
		e = ply_parse_body(r, h);
	free(h);
	return e;
}

/* ---- loading ---- */

/* Formats a mesh file can have. */
enum mesh_format { MESH_UNKNOWN, MESH_OBJ, MESH_OFF, MESH_PLY };

/* The format named by the file name's extension (any case). */
static enum mesh_format format_by_name(const char *name)
{
	const char *dot = strrchr(name, '.');
	if (!dot || strlen(dot) != 4)
		return MESH_UNKNOWN;
	char ext[4];
	for (int i = 0; i < 3; i++)
		ext[i] = (char)(dot[1 + i] | 0x20);
	ext[3] = 0;
	return strcmp(ext, "obj") == 0 ? MESH_OBJ : strcmp(ext, "off") == 0 ? MESH_OFF :
	       strcmp(ext, "ply") == 0 ? MESH_PLY : MESH_UNKNOWN;
}

/* The format the content looks like. */
static enum mesh_format format_by_content(const char *buf)
{
	if (strncmp(buf, "ply", 3) == 0 && (buf[3] == '\n' || buf[3] == '\r'))
		return MESH_PLY;
	const char *p = buf;
	while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')
		p++;
	size_t pre = strspn(p, "STCN4n");
	if (pre <= 5 && strncmp(p + pre, "OFF", 3) == 0)
		return MESH_OFF;
	if (*p == '#' || ((p[0] == 'v' || p[0] == 'f' || p[0] == 'o' || p[0] == 'g') && (p[1] == ' ' || p[1] == 'n' || p[1] == 't')) ||
	    strncmp(p, "mtllib", 6) == 0)
		return MESH_OBJ;
	return MESH_UNKNOWN;
}

/* Makes each line end of a classic Mac OS text file (a '\r' not before a '\n')
 * a '\n', so that comments and statements end there (OBJ and OFF only: a
 * binary PLY body may hold any byte). */
static void lone_cr_to_lf(char *buf, size_t len)
{
	const char *end = buf + len;
	for (char *p = memchr(buf, '\r', len); p; p = memchr(p + 1, '\r', (size_t)(end - p - 1)))
		if (p + 1 == end || p[1] != '\n')
			*p = '\n';
}

/* Loads a mesh from bytes (see meshio.h). */
int mesh_load_buffer(const char *name, char *buf, size_t len, mesh_data *out, char *err, size_t errlen)
{
	mesh_reader r = { .name = name, .buf = buf, .p = buf, .end = buf + len, .line = 1,
			  .m = out, .err = err, .errlen = errlen };
	buf[len] = 0;
	*out = (mesh_data){ 0 };
	if (err && errlen)
		err[0] = 0;
	if (len >= 3 && memcmp(buf, "\xef\xbb\xbf", 3) == 0)
		r.p += 3; /* a UTF-8 byte order mark, as Windows tools write one */
	enum mesh_format f = format_by_name(name);
	if (f == MESH_UNKNOWN)
		f = format_by_content(r.p);
	if (f == MESH_OBJ || f == MESH_OFF)
		lone_cr_to_lf(buf, len);
	int e = f == MESH_OBJ ? obj_parse(&r) : f == MESH_OFF ? off_parse(&r) : f == MESH_PLY ? ply_parse(&r) :
		rd_fail(&r, PN_EXIT_INPUT, "unknown mesh format (name it .obj, .off or .ply)");
	if (!e && r.m->tri_nrm == NULL && r.m->nnrm) {
		free(r.m->nrm); /* normals that no triangle uses */
		r.m->nrm = NULL;
		r.m->nnrm = r.m->cap_nrm = 0;
	}
	free(r.fv);
	free(r.fn);
	free(r.fpts);
	free(r.ftris);
	if (e)
		mesh_data_free(out);
	return e;
}

/* Records "path: what: strerror" and returns code. */
static int file_fail(const char *path, int code, const char *what, int errnum, char *err, size_t errlen)
{
	if (err && errlen)
		snprintf(err, errlen, "%s: %s: %s", path, what, strerror(errnum));
	return code;
}

/* Reads one byte past the expected end of fd into *c: 1, 0 at the end, or -1. */
static ssize_t read_probe(int fd, char *c)
{
	ssize_t k;
	do
		k = read(fd, c, 1);
	while (k < 0 && errno == EINTR);
	return k;
}

/* Doubles the buffer *b of capacity *cap, within MESH_MAX_FILE_BYTES; 0 or an errno. */
static int read_grow(char **b, size_t *cap)
{
	if (*cap > MESH_MAX_FILE_BYTES)
		return EFBIG;
	char *q = realloc(*b, *cap * 2);
	if (!q)
		return ENOMEM;
	*b = q;
	*cap *= 2;
	return 0;
}

/* Reads fd into b (capacity cap, sized from the file when known, grown when
 * not) until its end; *n gets the length; 0 or an errno. */
static int read_loop(int fd, char **b, size_t cap, size_t *n)
{
	for (;;) {
		if (*n + 1 >= cap) {
			char c;
			ssize_t k = read_probe(fd, &c); /* at the expected end: is there more? */
			if (k <= 0)
				return k < 0 ? errno : 0;
			int e = read_grow(b, &cap);
			if (e)
				return e;
			(*b)[(*n)++] = c;
		}
		ssize_t k = read(fd, *b + *n, cap - 1 - *n);
		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0)
			return k < 0 ? errno : 0;
		*n += (size_t)k;
	}
}

/* Reads the whole of fd into a new buffer with room for a NUL after it. */
static int read_all(int fd, const char *path, char **buf, size_t *len, char *err, size_t errlen)
{
	struct stat st;
	size_t cap = 1 << 16;
	bool have_stat = fstat(fd, &st) == 0;
	if (have_stat && S_ISDIR(st.st_mode))
		return file_fail(path, PN_EXIT_INPUT, "cannot read", EISDIR, err, errlen);
	if (have_stat && !S_ISREG(st.st_mode)) { /* a device or pipe could be endless */
		if (err && errlen)
			snprintf(err, errlen, "%s: cannot read: not a regular file", path);
		return PN_EXIT_INPUT;
	}
	if (have_stat && S_ISREG(st.st_mode) && st.st_size >= 0) {
		if ((unsigned long long)st.st_size > MESH_MAX_FILE_BYTES)
			return file_fail(path, PN_EXIT_RESOURCE, "file larger than the 8 GiB limit", EFBIG, err, errlen);
		cap = (size_t)st.st_size + 1;
	}
	char *b = malloc(cap);
	if (!b)
		return file_fail(path, PN_EXIT_RESOURCE, "cannot read", ENOMEM, err, errlen);
	*len = 0;
	int e = read_loop(fd, &b, cap, len);
	if (e) {
		free(b);
		if (e == EFBIG)
			return file_fail(path, PN_EXIT_RESOURCE, "file larger than the 8 GiB limit", e, err, errlen);
		return file_fail(path, e == ENOMEM ? PN_EXIT_RESOURCE : PN_EXIT_INPUT, "cannot read", e, err, errlen);
	}
	*buf = b;
	return 0;
}

/* Loads an OBJ, OFF or PLY file (see meshio.h). */
int mesh_load(const char *path, mesh_data *out, char *err, size_t errlen)
{
	*out = (mesh_data){ 0 };
	int fd = open(path, O_RDONLY | O_NONBLOCK);
	if (fd < 0)
		return file_fail(path, PN_EXIT_INPUT, "cannot open", errno, err, errlen);
	char *buf;
	size_t len;
	int e = read_all(fd, path, &buf, &len, err, errlen);
	close(fd);
	if (e)
		return e;
	e = mesh_load_buffer(path, buf, len, out, err, errlen);
	free(buf);
	return e;
}
