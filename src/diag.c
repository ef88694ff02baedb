/* diag.c: messages about scene text with the source line and a caret. */
#include <ctype.h>
#include <stdlib.h>
#include <string.h>

#include "diag.h"
#include "status.h"

/* Longest stretch of a source line that is shown; longer lines are cut. */
#define DIAG_SHOWN 160
/* Warnings printed per run; further ones are only counted. */
#define DIAG_MAX_WARNINGS 100

/* Sets d up to print to out (stderr when NULL). */
void diag_init(diag *d, FILE *out, bool quiet, int max_errors)
{
	*d = (diag){ .out = out ? out : stderr, .quiet = quiet,
		     .max_errors = max_errors > 0 ? max_errors : 20, .status = PN_EXIT_OK };
}

/* A location covering a single point. */
diag_loc diag_at(const diag_src *src, int line, int col)
{
	diag_loc l = { src, line, col, line, col };
	return l;
}

/* Start of line number line (from 1) in f, or NULL when there is no such line. */
static const char *line_start(const diag_file *f, int line)
{
	const char *p = f->text, *end = f->text + f->len;
	for (int n = 1; n < line; n++) {
		p = memchr(p, '\n', (size_t)(end - p));
		if (!p)
			return NULL;
		p++;
	}
	return p;
}

/* Length of the UTF-8 sequence starting at p (at most n bytes), or 0 when invalid. */
static int utf8_len(const unsigned char *p, size_t n)
{
	int len = p[0] >= 0xf0 && p[0] <= 0xf4 ? 4 : p[0] >= 0xe0 ? 3 : p[0] >= 0xc2 ? 2 : 0;
	if (p[0] >= 0xf8 || len == 0 || (size_t)len > n)
		return 0;
	for (int i = 1; i < len; i++)
		if ((p[i] & 0xc0) != 0x80)
			return 0;
	return len;
}

/* Prints bytes [p, p+n) of a source line, with unprintable bytes as '?'; when
 * caret is set prints instead the blank padding that lines up under them. */
static void put_shown(FILE *out, const char *s, size_t n, bool caret)
{
	const unsigned char *p = (const unsigned char *)s;
	for (size_t i = 0; i < n;) {
		int len = p[i] >= 0x80 ? utf8_len(p + i, n - i) : 1;
		if (p[i] == '\t')
			fputc('\t', out);
		else if (len > 1)
			caret ? (void)fputc(' ', out) : (void)fwrite(p + i, 1, (size_t)len, out);
		else
			fputc(caret ? ' ' : (p[i] < 0x20 || p[i] >= 0x7f ? '?' : p[i]), out);
		i += len > 1 ? (size_t)len : 1;
	}
}

/* Prints the source line of at with a caret under its first column (and
 * tildes under the rest of the range on that line). */
static void show_source(FILE *out, const diag_loc *at)
{
	const diag_file *f = at->src->file;
	const char *ls = line_start(f, at->first_line);
	if (!ls)
		return;
	const char *le = memchr(ls, '\n', (size_t)(f->text + f->len - ls));
	size_t len = le ? (size_t)(le - ls) : (size_t)(f->text + f->len - ls);
	if (len && ls[len - 1] == '\r')
		len--;
	size_t col = at->first_column > 0 ? (size_t)at->first_column - 1 : 0;
	if (col > len)
		col = len;
	size_t width = at->last_line == at->first_line && at->last_column >= at->first_column
		? (size_t)(at->last_column - at->first_column) + 1 : 1;
	size_t from = 0, to = len;
	if (len > DIAG_SHOWN) {
		from = col > DIAG_SHOWN / 2 ? col - DIAG_SHOWN / 2 : 0;
		to = from + DIAG_SHOWN < len ? from + DIAG_SHOWN : len;
	}
	if (col + width > to)
		width = to > col ? to - col : 1;
	const char *pre = from > 0 ? "..." : "";
	fprintf(out, "%5d | %s", at->first_line, pre);
	put_shown(out, ls + from, to - from, false);
	fprintf(out, "%s\n      | %s", to < len ? "..." : "", from > 0 ? "   " : "");
	put_shown(out, ls + from, col - from, true);
	fputc('^', out);
	for (size_t i = 1; i < width; i++)
		fputc('~', out);
	fputc('\n', out);
}

/* Prints "in file included from" lines for the includers of src. */
static void show_includes(FILE *out, const diag_src *src)
{
	for (const diag_src *s = src; s && s->parent; s = s->parent)
		fprintf(out, "in file included from %s:%d:%d\n", s->parent->file->name, s->line, s->col);
}

/* True when line:col is before line2:col2, or the same place. */
static bool place_le(int line, int col, int line2, int col2)
{
	return line < line2 || (line == line2 && col <= col2);
}

/* True when at starts inside the text of r, in the same inclusion. */
static bool starts_inside(const diag_loc *at, const diag_loc *r)
{
	return at->src == r->src && place_le(r->first_line, r->first_column, at->first_line, at->first_column)
	       && place_le(at->first_line, at->first_column, r->last_line, r->last_column);
}

/* How many of the calls c a message at at comes from: those running, and
 * the ended ones up to the innermost whose body holds at. */
static size_t calls_of(const diag_calls *c, const diag_loc *at)
{
	for (size_t i = c->n; i > c->live; i--)
		if (starts_inside(at, &c->v[i - 1].body))
			return i;
	return c->live;
}

/* Prints a note for each call of a macro a message at at comes from,
 * innermost first: DIAG_CALL_NOTES of them, then how many more. */
static void show_calls(FILE *out, const diag_calls *c, const diag_loc *at)
{
	size_t n = c ? calls_of(c, at) : 0;
	size_t shown = n > DIAG_CALL_NOTES + 1 ? DIAG_CALL_NOTES : n;
	for (size_t i = n; i > n - shown; i--) {
		const diag_call *k = &c->v[i - 1];
		fprintf(out, "%s:%d:%d: note: in the call of macro '%s' here\n", k->at.src->file->name,
			k->at.first_line, k->at.first_column, k->name);
	}
	if (shown < n) {
		const diag_loc *o = &c->v[0].at;
		fprintf(out, "penumbra: note: ... %zu more calls, the outermost at %s:%d:%d\n", n - shown,
			o->src->file->name, o->first_line, o->first_column);
	}
}

/* Prints one message of the given kind ("error", "warning") at at. */
static void emit(diag *d, const diag_loc *at, const char *kind, const char *fmt, va_list ap)
{
	if (at && at->src) {
		show_includes(d->out, at->src);
		fprintf(d->out, "%s:%d:%d: %s: ", at->src->file->name, at->first_line,
			at->first_column, kind);
	} else {
		fprintf(d->out, "penumbra: %s: ", kind);
	}
	vfprintf(d->out, fmt, ap);
	fputc('\n', d->out);
	if (at && at->src) {
		show_source(d->out, at);
		show_calls(d->out, d->calls, at);
	}
}

/* The same with a va_list. */
void diag_verror(diag *d, const diag_loc *at, int status, const char *fmt, va_list ap)
{
	if (d->stop)
		return;
	if (status > d->status)
		d->status = status;
	emit(d, at, "error", fmt, ap);
	if (at)
		d->last_error = *at;
	if (++d->nerrors >= d->max_errors) {
		fprintf(d->out, "penumbra: too many errors (%d); stopping\n", d->nerrors);
		d->stop = true;
	}
}

/* Reports an error at at (NULL: no location) with its exit code. */
void diag_error(diag *d, const diag_loc *at, int status, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	diag_verror(d, at, status, fmt, ap);
	va_end(ap);
}

/* True when at is on the line of the last error, after it. */
bool diag_follows_error(const diag *d, const diag_loc *at)
{
	const diag_loc *e = &d->last_error;
	return at && e->src && at->src && at->src->file == e->src->file && at->first_line == e->last_line &&
	       at->first_column > e->last_column;
}

/* Reports an error and stops the run. */
void diag_fatal(diag *d, const diag_loc *at, int status, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	diag_verror(d, at, status, fmt, ap);
	va_end(ap);
	if (status > d->status)
		d->status = status;
	d->stop = true;
}

/* Reports a warning (nothing when quiet). */
void diag_warning(diag *d, const diag_loc *at, const char *fmt, ...)
{
	if (d->quiet || d->stop)
		return;
	if (++d->nwarnings > DIAG_MAX_WARNINGS) {
		if (d->nwarnings == DIAG_MAX_WARNINGS + 1)
			fprintf(d->out, "penumbra: note: more than %d warnings; no more are shown\n",
				DIAG_MAX_WARNINGS);
		return;
	}
	va_list ap;
	va_start(ap, fmt);
	emit(d, at, "warning", fmt, ap);
	va_end(ap);
}

/* Prints text as it is (#debug); nothing when quiet. */
void diag_text(diag *d, const char *text, size_t len)
{
	if (!d->quiet)
		fwrite(text, 1, len, d->out);
}

/* Smallest of three ints. */
static int min3(int a, int b, int c)
{
	int m = a < b ? a : b;
	return m < c ? m : c;
}

/* Edit distance with transpositions, in half points: a change of case costs 1,
 * any other edit 2. The result is capped at 2 * cap + 1. */
int diag_distance(const char *a, const char *b, int cap)
{
	size_t na = strlen(a), nb = strlen(b);
	if (na > 64 || nb > 64)
		return 2 * cap + 1;
	int row[3][65];
	for (size_t j = 0; j <= nb; j++)
		row[0][j] = 2 * (int)j;
	for (size_t i = 1; i <= na; i++) {
		int *cur = row[i % 3], *prev = row[(i - 1) % 3], *prev2 = row[(i + 1) % 3];
		cur[0] = 2 * (int)i;
		int best = cur[0];
		for (size_t j = 1; j <= nb; j++) {
			char ca = a[i - 1], cb = b[j - 1];
			int sub = ca == cb ? 0 : tolower((unsigned char)ca) == tolower((unsigned char)cb) ? 1 : 2;
			cur[j] = min3(prev[j] + 2, cur[j - 1] + 2, prev[j - 1] + sub);
			if (i > 1 && j > 1 && ca == b[j - 2] && a[i - 2] == cb && prev2[j - 2] + 2 < cur[j])
				cur[j] = prev2[j - 2] + 2;
			if (cur[j] < best)
				best = cur[j];
		}
		if (best > 2 * cap)
			return 2 * cap + 1;
	}
	int r = row[na % 3][nb];
	return r > 2 * cap ? 2 * cap + 1 : r;
}

/* The candidate closest to word, or NULL when none is a plausible typo. */
const char *diag_closest(const char *word, const char *const *cands, size_t n)
{
	size_t len = strlen(word);
	int cap = len <= 3 ? 1 : len <= 8 ? 2 : 3;
	const char *best = NULL;
	int best_d = 2 * cap + 1;
	for (size_t i = 0; i < n; i++) {
		if (!cands[i] || strcmp(cands[i], word) == 0)
			continue;
		int dist = diag_distance(word, cands[i], cap);
		if (dist < best_d)
			best = cands[i], best_d = dist;
	}
	return best;
}
