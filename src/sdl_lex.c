/* sdl_lex.c: the token layer: files, includes, locations and directives. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scn.h"
#include "sdl_arr.h"
#include "sdl_kw.h"
#include "sdl_lex.h"
#include "sdl_obj.h"
#include "sdl_state.h"
#include "sdl_sym.h"
#include "status.h"

#if defined(__has_include)
#if __has_include("scn-dirs.h")
#include "scn-dirs.h"
#endif
#endif
#ifndef SCN_DATA_DIR
#define SCN_DATA_DIR ""
#endif

#define L_OF(P) (&(P)->lex)

/* The frame kind of a macro call's arguments. */
#define LEX_ARGS (-1)

static void run_directive(sdl_state *P, int dir, const diag_loc *at);
static void pop_cond(sdl_state *P);
static void call_macro(sdl_state *P, sym *s, const diag_loc *at);
static bool calls_macro(sdl_state *P, sym *s);
static int ident_or_call(sdl_state *P, SCN_STYPE *val);
static void call_ended(sdl_state *P);

/* Sets up the token layer. */
int lex_init(sdl_state *P)
{
	lex_state *L = L_OF(P);
	*L = (lex_state){ 0 };
	L->data_dir = SCN_DATA_DIR;
	L->scanner = scn_scanner_new(P);
	P->diag.calls = &L->calls;
	return L->scanner ? 0 : -1;
}

/* Frees the token layer (the files stay valid until here). */
void lex_free(sdl_state *P)
{
	lex_state *L = L_OF(P);
	while (L->top) {
		lex_source *s = L->top;
		L->top = s->parent;
		scn_buffer_free(L->scanner, s->buf);
		free(s->dir);
		free(s);
	}
	scn_scanner_free(L->scanner);
	for (size_t i = 0; i < L->nfiles; i++) {
		free(L->files[i]->name);
		free(L->files[i]->text);
		free(L->files[i]);
	}
	for (size_t i = 0; i < L->nsrcs; i++)
		free(L->srcs[i]);
	for (size_t i = 0; i < L->nargs; i++)
		sym_binding_clear(&L->args[i].b);
	free(L->args);
	free(L->calls.v);
	P->diag.calls = NULL;
	free(L->params);
	free(L->files);
	free(L->srcs);
	free(L->conds);
	free(L->literals);
	*L = (lex_state){ 0 };
}

/* Scanner panic (out of memory inside flex): ends the program. */
_Noreturn void lex_scanner_panic(const char *msg)
{
	fprintf(stderr, "penumbra: error: scanner: %s\n", msg);
	exit(PN_EXIT_RESOURCE);
}

/* Grows *p (holding n elements of size elem, capacity *cap) by one; false when out of memory. */
static bool grow1(void **p, size_t n, size_t *cap, size_t elem)
{
	if (n < *cap)
		return true;
	size_t c = *cap ? *cap * 2 : 16;
	void *q = realloc(*p, c * elem);
	if (!q)
		return false;
	*p = q;
	*cap = c;
	return true;
}

/* Length of the directory part of path (up to and including the last '/'). */
static size_t dir_len(const char *path)
{
	const char *slash = strrchr(path, '/');
	return slash ? (size_t)(slash - path) + 1 : 0;
}

/* A registered file called name, or NULL. */
static diag_file *known_file(sdl_state *P, const char *name)
{
	lex_state *L = L_OF(P);
	for (size_t i = 0; i < L->nfiles; i++)
		if (strcmp(L->files[i]->name, name) == 0)
			return L->files[i];
	return NULL;
}

/* Drops a UTF-8 byte order mark at the start of text (len bytes and two NULs),
 * as editors on Windows write one; returns the new length. */
static size_t drop_bom(char *text, size_t len)
{
	if (len < 3 || memcmp(text, "\xef\xbb\xbf", 3) != 0)
		return len;
	memmove(text, text + 3, len - 1);
	return len - 3;
}

/* Makes each line end of a classic Mac OS file (a '\r' not before a '\n') a
 * '\n', as POV-Ray reads them, so comments and line numbers end there. */
static void lone_cr_to_lf(char *text, size_t len)
{
	const char *end = text + len;
	for (char *p = memchr(text, '\r', len); p; p = memchr(p + 1, '\r', (size_t)(end - p - 1)))
		if (p + 1 == end || p[1] != '\n')
			*p = '\n';
}

/* Registers a file with its text (taking both); NULL when out of memory. */
static diag_file *add_file(sdl_state *P, const char *name, char *text, size_t len)
{
	lex_state *L = L_OF(P);
	len = drop_bom(text, len);
	lone_cr_to_lf(text, len);
	diag_file *f = malloc(sizeof *f);
	char *n = strdup(name);
	if (!f || !n || !grow1((void **)&L->files, L->nfiles, &L->capfiles, sizeof *L->files)) {
		free(f), free(n), free(text);
		return NULL;
	}
	*f = (diag_file){ n, text, len };
	L->files[L->nfiles++] = f;
	return f;
}

/* Reads the regular file at path (below SDL_MAX_FILE_BYTES) into a new
 * buffer with two NULs after it; 0, or an errno-like code (EFBIG too large,
 * EISDIR not a regular file). */
static int read_whole(const char *path, char **text, size_t *len, struct stat *st)
{
	int fd = open(path, O_RDONLY);
	if (fd < 0)
		return errno;
	int err = 0;
	char *buf = NULL;
	if (fstat(fd, st) != 0)
		err = errno;
	else if (!S_ISREG(st->st_mode))
		err = EISDIR;
	else if ((uintmax_t)st->st_size > SDL_MAX_FILE_BYTES)
		err = EFBIG;
	else if (!(buf = malloc((size_t)st->st_size + 2)))
		err = ENOMEM;
	size_t got = 0;
	while (!err && got < (size_t)st->st_size) {
		ssize_t r = read(fd, buf + got, (size_t)st->st_size - got);
		if (r < 0 && errno == EINTR)
			continue;
		if (r <= 0) {
			err = r < 0 ? errno : EIO;
			break;
		}
		got += (size_t)r;
	}
	close(fd);
	if (err) {
		free(buf);
		return err;
	}
	buf[got] = buf[got + 1] = '\0';
	*text = buf;
	*len = got;
	return 0;
}

/* Why a file could not be read, in words. */
static const char *read_error(int err)
{
	if (err == EISDIR)
		return "not a regular file";
	if (err == EFBIG)
		return "larger than the limit of 2 GiB";
	return strerror(err);
}

/* The inclusion of file f from parent at (line, col); reused when the same
 * #include runs again (in a loop); NULL when out of memory. */
static const diag_src *add_src(sdl_state *P, const diag_file *f, const diag_src *parent, int line, int col)
{
	lex_state *L = L_OF(P);
	for (size_t i = L->nsrcs; i-- > 0;) {
		const diag_src *s = L->srcs[i];
		if (s->file == f && s->parent == parent && s->line == line && s->col == col)
			return s;
	}
	diag_src *s = malloc(sizeof *s);
	if (!s || !grow1((void **)&L->srcs, L->nsrcs, &L->capsrcs, sizeof *L->srcs)) {
		free(s);
		return NULL;
	}
	*s = (diag_src){ f, parent, line, col };
	L->srcs[L->nsrcs++] = s;
	return s;
}

/* Starts reading file f as a new innermost source; false when out of memory. */
static bool push_source(sdl_state *P, diag_file *f, const diag_src *src, const struct stat *st)
{
	lex_state *L = L_OF(P);
	lex_source *s = calloc(1, sizeof *s);
	if (!s)
		return false;
	s->buf = scn_scan_from(L->scanner, f->text, f->len);
	if (!s->buf) {
		free(s);
		return false;
	}
	s->parent = L->top;
	s->src = src;
	s->file = f;
	s->line = s->col = 1;
	s->nconds = L->nconds;
	if (st) {
		s->dev = st->st_dev;
		s->ino = st->st_ino;
		s->has_id = true;
	}
	if (s->parent) {
		sym_push_scope(&P->syms);
		L->include_depth++;
	}
	L->top = s;
	return true;
}

/* Name of a conditional's directive. */
static const char *cond_name(int kind)
{
	return kind == DIR_WHILE ? "#while" : kind == DIR_FOR ? "#for" : kind == DIR_MACRO ? "#macro"
		: kind == DIR_SWITCH ? "#switch" : "#if";
}

/* Reports the conditionals the innermost file leaves open, and closes them. */
static void close_open_conds(sdl_state *P)
{
	lex_state *L = L_OF(P);
	while (L->nconds > L->top->nconds) {
		lex_cond *c = &L->conds[L->nconds - 1];
		pop_cond(P);
		diag_error(&P->diag, &c->at, PN_EXIT_SCENE, "'%s' without '#end' before the end of the file",
			   cond_name(c->kind));
	}
}

/* Ends the innermost (included) file and goes back to its includer. */
static void pop_source(sdl_state *P)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	close_open_conds(P);
	L->top = s->parent;
	scn_switch_to(L->scanner, L->top->buf);
	scn_buffer_free(L->scanner, s->buf);
	sym_pop_scope(&P->syms);
	if (s->macro_body)
		call_ended(P);
	else
		L->include_depth--;
	free(s->dir);
	free(s);
}

/* Opens the main scene file. */
int lex_open_file(sdl_state *P, const char *path)
{
	char *text;
	size_t len;
	struct stat st;
	int err = read_whole(path, &text, &len, &st);
	if (err) {
		diag_error(&P->diag, NULL, err == EFBIG ? PN_EXIT_RESOURCE : PN_EXIT_INPUT,
			   "cannot read scene file '%s': %s", path, read_error(err));
		return -1;
	}
	diag_file *f = add_file(P, path, text, len);
	const diag_src *src = f ? add_src(P, f, NULL, 0, 0) : NULL;
	if (!src || !push_source(P, f, src, &st)) {
		sdl_out_of_memory(P, NULL);
		return -1;
	}
	return 0;
}

/* Opens a buffer of scene text named name. */
int lex_open_buffer(sdl_state *P, const char *name, const char *text, size_t len)
{
	if (len > SDL_MAX_FILE_BYTES) {
		diag_error(&P->diag, NULL, PN_EXIT_RESOURCE, "scene text '%s' is larger than the limit of 2 GiB", name);
		return -1;
	}
	char *copy = malloc(len + 2);
	if (!copy) {
		sdl_out_of_memory(P, NULL);
		return -1;
	}
	if (len)
		memcpy(copy, text, len);
	copy[len] = copy[len + 1] = '\0';
	diag_file *f = add_file(P, name, copy, len);
	const diag_src *src = f ? add_src(P, f, NULL, 0, 0) : NULL;
	if (!src || !push_source(P, f, src, NULL)) {
		sdl_out_of_memory(P, NULL);
		return -1;
	}
	return 0;
}

/* Where the scanner is, as a one-column location. */
static diag_loc here(sdl_state *P)
{
	lex_source *s = L_OF(P)->top;
	return diag_at(s->src, s->line, s->col);
}

/* Sets loc to the next len bytes (the token just matched) and moves on. */
void lex_locate(sdl_state *P, diag_loc *loc, const char *text, size_t len)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	loc->src = s->src;
	loc->first_line = loc->last_line = s->line;
	loc->first_column = s->col;
	loc->last_column = s->col + (int)len - 1;
	s->col += (int)len;
	L->tok_text = text;
	L->tok_len = len;
}

/* Counts a newline. */
void lex_newline(sdl_state *P)
{
	lex_source *s = L_OF(P)->top;
	s->line++;
	s->col = 1;
}

/* A block comment opens (they nest, as in POV-Ray). */
void lex_comment_open(sdl_state *P, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	if (L->comment_depth++ == 0)
		L->comment_at = *at;
}

/* A block comment closes; true when it was the outermost. */
int lex_comment_close(sdl_state *P)
{
	return --L_OF(P)->comment_depth == 0;
}

/* The file ends inside a block comment. */
void lex_comment_eof(sdl_state *P)
{
	lex_state *L = L_OF(P);
	L->comment_at.last_column = L->comment_at.first_column + 1;
	diag_error(&P->diag, &L->comment_at, PN_EXIT_SCENE, "unterminated comment");
	L->comment_depth = 0;
}

/* Powers of ten that doubles hold exactly. */
static const double exact_pow10[] = { 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10,
	1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22 };

/* Converts a number literal: exactly by the fast path when the digits fit in
 * 2^53 and the power of ten is exact, by strtod otherwise (text is NUL-terminated). */
static double convert_number(const char *text, size_t len)
{
	uint64_t m = 0;
	int digits = 0, exp10 = 0;
	size_t i = 0;
	bool frac = false;
	for (; i < len; i++) {
		char c = text[i];
		if (c == '.') {
			frac = true;
			continue;
		}
		if (c < '0' || c > '9')
			break;
		if (m == 0 && c == '0') {
			if (frac)
				exp10--;
			continue;
		}
		if (++digits > 15)
			return strtod(text, NULL);
		m = m * 10 + (uint64_t)(c - '0');
		if (frac)
			exp10--;
	}
	if (i < len) {
		int e = 0, sign = 1;
		i++;
		if (text[i] == '+' || text[i] == '-')
			sign = text[i++] == '-' ? -1 : 1;
		for (; i < len && e < 1000; i++)
			e = e * 10 + (text[i] - '0');
		if (i < len)
			return strtod(text, NULL);
		exp10 += sign * e;
	}
	if (m == 0)
		return 0;
	if (exp10 >= 0 && exp10 <= 22)
		return (double)m * exact_pow10[exp10];
	if (exp10 < 0 && exp10 >= -22)
		return (double)m / exact_pow10[-exp10];
	return strtod(text, NULL);
}

/* A number literal; too large a one is an error. */
int lex_number(sdl_state *P, const char *text, size_t len, SCN_STYPE *val, const diag_loc *at)
{
	if (L_OF(P)->skipping) {
		val->num = 0;
		return TK_NUMBER;
	}
	double x = convert_number(text, len);
	if (!isfinite(x)) {
		scn_unhold(L_OF(P)->scanner);
		diag_error(&P->diag, at, PN_EXIT_SCENE, "number too large: %.*s", (int)(len > 40 ? 40 : len), text);
		x = NAN;
	}
	val->num = x;
	return TK_NUMBER;
}

/* The decoded copy of the string literal at text (a place in a file's
 * text), when it was read before (in an earlier pass of a loop), or NULL. */
static const char *literal_find(const lex_state *L, const char *text)
{
	if (!L->literal_cap)
		return NULL;
	size_t h = ((uintptr_t)text * 0x9E3779B97F4A7C15u) >> 7 & (L->literal_cap - 1);
	for (; L->literals[h].text; h = (h + 1) & (L->literal_cap - 1))
		if (L->literals[h].text == text)
			return L->literals[h].copy;
	return NULL;
}

/* Remembers the decoded copy of the string literal at text. */
static void literal_keep(sdl_state *P, const char *text, const char *copy)
{
	lex_state *L = L_OF(P);
	if (2 * (L->nliterals + 1) > L->literal_cap) {
		size_t cap = L->literal_cap ? L->literal_cap * 2 : 64;
		lex_literal *t = calloc(cap, sizeof *t);
		if (!t)
			return;
		for (size_t i = 0; i < L->literal_cap; i++)
			if (L->literals[i].text) {
				size_t h = ((uintptr_t)L->literals[i].text * 0x9E3779B97F4A7C15u) >> 7 & (cap - 1);
				while (t[h].text)
					h = (h + 1) & (cap - 1);
				t[h] = L->literals[i];
			}
		free(L->literals);
		L->literals = t;
		L->literal_cap = cap;
	}
	size_t h = ((uintptr_t)text * 0x9E3779B97F4A7C15u) >> 7 & (L->literal_cap - 1);
	while (L->literals[h].text)
		h = (h + 1) & (L->literal_cap - 1);
	L->literals[h] = (lex_literal){ text, copy };
	L->nliterals++;
}

/* Reads a number literal with an optional sign and blanks at *p (up to end),
 * moving *p past it; false when there is none or it is not finite. */
static bool signed_number(const char **p, const char *end, double *out)
{
	const char *s = *p;
	while (s < end && (*s == ' ' || *s == '\t'))
		s++;
	double sign = 1;
	if (s < end && (*s == '-' || *s == '+'))
		sign = *s++ == '-' ? -1 : 1;
	while (s < end && (*s == ' ' || *s == '\t'))
		s++;
	const char *n = s;
	while (s < end && ((*s >= '0' && *s <= '9') || *s == '.'))
		s++;
	if (s < end && (*s == 'e' || *s == 'E')) {
		s++;
		if (s < end && (*s == '-' || *s == '+'))
			s++;
		while (s < end && *s >= '0' && *s <= '9')
			s++;
	}
	char buf[64];
	if (s == n || (size_t)(s - n) >= sizeof buf)
		return false;
	memcpy(buf, n, (size_t)(s - n));
	buf[s - n] = '\0';
	double x = convert_number(buf, (size_t)(s - n));
	if (!isfinite(x))
		return false;
	*out = sign * x;
	*p = s;
	return true;
}

/* True when a '<' after the raw token prev cannot be a comparison: after ',',
 * '{', area_light, or a vector literal (a comma left out, as POV-Ray allows:
 * "area_light <8, 0, 0> <0, 0, 8> 4, 4", "box { <0, 0, 0> <1, 1, 1> }"). */
static bool vector_may_start(int prev)
{
	return prev == ',' || prev == '{' || prev == TK_VECTOR3 || prev == TK_AREA_LIGHT;
}

/* "<a, b, c>" of three number literals (or "<a, b>" of two): one VECTOR3
 * token where a '<' cannot be a comparison (see vector_may_start), or '<'
 * (the caller scans the rest again) elsewhere or when a number is too large. */
int lex_vector(sdl_state *P, const char *text, size_t len, SCN_STYPE *val, diag_loc *at)
{
	lex_state *L = L_OF(P);
	const char *p = text + 1, *end = text + len;
	double v[3] = { 0, 0, 0 };
	int n = 0;
	bool ok = !L->skipping && vector_may_start(L->prev_raw), more = true;
	while (ok && more) {
		ok = n < 3 && signed_number(&p, end, &v[n++]);
		while (ok && p < end && (*p == ' ' || *p == '\t'))
			p++;
		ok = ok && p < end && (*p == ',' || *p == '>');
		more = ok && *p++ == ',';
	}
	if (!ok || n < 2) {
		L->top->col = at->first_column + 1;
		at->last_column = at->first_column;
		L->tok_len = 1;
		return '<';
	}
	val->val = val_vec(v[0], v[1], v[2]);
	val->val.n = n;
	return TK_VECTOR3;
}

/* A string literal (closed: it ends with its quote), escapes decoded; a
 * literal read again by a loop is not copied again. */
int lex_string(sdl_state *P, const char *text, size_t len, bool closed, SCN_STYPE *val, const diag_loc *at)
{
	if (!closed && !L_OF(P)->skipping) {
		scn_unhold(L_OF(P)->scanner);
		diag_loc a = *at;
		a.last_column = a.first_column;
		diag_error(&P->diag, &a, PN_EXIT_SCENE, "unterminated string");
	}
	val->str = "";
	if (L_OF(P)->skipping)
		return TK_STRING;
	const char *known = literal_find(L_OF(P), text);
	if (known) {
		val->str = known;
		return TK_STRING;
	}
	size_t body = len - 1 - (closed ? 1 : 0);
	char *s = sdl_strdup(P, text + 1, body, at);
	if (!s)
		return TK_STRING;
	size_t o = 0;
	for (size_t i = 0; i < body; i++) {
		char c = s[i];
		if (c == '\\' && i + 1 < body) {
			char e = s[++i];
			c = e == 'n' ? '\n' : e == 't' ? '\t' : e == 'r' ? '\r' : e;
		}
		s[o++] = c;
	}
	s[o] = '\0';
	val->str = s;
	literal_keep(P, text, s);
	return TK_STRING;
}

/* '#' and a word: a directive token carrying the directive. */
int lex_directive_word(sdl_state *P, const char *text, size_t len, SCN_STYPE *val)
{
	size_t i = 1;
	while (i < len && (text[i] == ' ' || text[i] == '\t'))
		i++;
	val->fn = kw_find_directive(text + i, len - i);
	(void)P;
	return TK_DIRECTIVE;
}

/* A word: a keyword or an identifier. Every word is interned once with
 * what it is, so that the next time costs one hash lookup. */
int lex_word(sdl_state *P, const char *text, size_t len, SCN_STYPE *val, const diag_loc *at)
{
	sym *s = sym_find(&P->syms, text, len);
	if (!s) {
		kw_entry k;
		bool is_kw = kw_find(text, len, &k);
		val->id = (sdl_ident){ 0 };
		if (!is_kw && L_OF(P)->skipping)
			return TK_IDENT;
		s = sym_intern(&P->syms, text, len);
		if (!s) {
			sdl_out_of_memory(P, at);
			return TK_IDENT;
		}
		if (is_kw) {
			s->kw_token = k.token;
			s->kw_arg = k.arg;
			s->kw_name = k.name;
		}
	}
	if (s->kw_token == TK_CONST)
		val->num = s->kw_arg == 2 ? SDL_PI : s->kw_arg == 3 ? P->image_height
			 : s->kw_arg == 4 ? P->image_width : s->kw_arg == 5 ? P->version : s->kw_arg;
	else if (s->kw_token == TK_UNSUPPORTED)
		val->str = s->kw_name;
	else if (s->kw_token)
		val->fn = s->kw_arg;
	else
		val->id = (sdl_ident){ .sym = s };
	return s->kw_token ? s->kw_token : TK_IDENT;
}

/* A byte that starts no token (reported once for a run of them). */
void lex_stray(sdl_state *P, unsigned char c, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	if (L->skipping)
		return;
	bool run = at->src == L->stray_at.src && at->first_line == L->stray_at.first_line
		&& at->first_column == L->stray_at.last_column + 1;
	L->stray_at = *at;
	if (run)
		return;
	scn_unhold(L->scanner);
	if (c >= 0x21 && c < 0x7f)
		diag_error(&P->diag, at, PN_EXIT_SCENE, "stray character '%c'", c);
	else
		diag_error(&P->diag, at, PN_EXIT_SCENE, "stray byte 0x%02x (is this a text file?)", c);
}

/* Where the innermost open loop's directive, or macro call, is (at when
 * none is open). */
static const diag_loc *innermost_loop(const lex_state *L, const diag_loc *at)
{
	for (size_t i = L->nconds; i > 0; i--)
		if (L->conds[i - 1].kind != DIR_IF)
			return &L->conds[i - 1].at;
	return at;
}

/* The next raw token of the innermost file (the scanner's byte held back is restored). */
static int raw_token(sdl_state *P, SCN_STYPE *val, diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->tok_text = NULL;
	L->tok_len = 0;
	int tok = scn_raw_lex(val, at, L->scanner);
	scn_unhold(L->scanner);
	L->prev_raw = tok;
	if (tok == 0)
		*at = here(P);
	if ((L->loops_open > 0 || L->macro_depth > 0) && ++L->loop_tokens > SDL_MAX_LOOP_TOKENS && !P->diag.stop)
		diag_fatal(&P->diag, innermost_loop(L, at), PN_EXIT_RESOURCE,
			   "the %s of the scene read more than %d tokens in all (the limit)",
			   L->loops_open > 0 ? "loops" : "macros", SDL_MAX_LOOP_TOKENS);
	return tok;
}

/* Keeps the directive token just read (dir, at) to carry out later. */
static void set_pending(sdl_state *P, int dir, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	s->has_pending = true;
	s->pending_dir = dir;
	s->pending_at = *at;
	s->pending_text = L->tok_text;
	s->pending_len = L->tok_len;
}

/* True when the innermost parser is a directive's with no bracket open, and
 * no macro was called since it started (a macro's body is read whole). */
static bool directive_at_top(sdl_state *P)
{
	lex_state *L = L_OF(P);
	lex_frame *f = L->frame;
	return f && f->kind != 0 && f->depth == 0 && L->macro_depth <= f->macro_depth;
}

/* The end-of-directive token, handed out once; then the end of input. */
static int end_directive(sdl_state *P, diag_loc *at, const diag_loc *where)
{
	lex_frame *f = L_OF(P)->frame;
	*at = *where;
	if (f->gave_end)
		return 0;
	f->gave_end = true;
	return TK_END_DIRECTIVE;
}

/* The comma POV-Ray reads after a vector literal before another one or a
 * number written without it: the token just read (tok, val, at) is kept to
 * be read next. */
static int implicit_comma(sdl_state *P, int tok, const SCN_STYPE *val, diag_loc *at)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	s->has_unread = true;
	s->unread_tok = tok;
	s->unread_val = *val;
	s->unread_at = *at;
	s->unread_text = L->tok_text;
	s->unread_len = L->tok_len;
	L->implicit_next = tok; /* messages name it, not a comma that is not there */
	at->last_line = at->first_line;
	at->last_column = at->first_column;
	return ',';
}

/* The next token for a parser: given back tokens first, directives carried
 * out, included files entered and left. */
static int fetch(sdl_state *P, SCN_STYPE *val, diag_loc *at)
{
	lex_state *L = L_OF(P);
	for (;;) {
		lex_source *s = L->top;
		if (P->diag.stop) {
			*at = here(P);
			return 0;
		}
		if (s->has_unread) {
			s->has_unread = false;
			*val = s->unread_val;
			*at = s->unread_at;
			L->tok_text = s->unread_text;
			L->tok_len = s->unread_len;
			if (s->unread_tok == TK_IDENT && calls_macro(P, val->id.sym)) {
				call_macro(P, val->id.sym, at);
				continue;
			}
			return s->unread_tok == TK_IDENT ? ident_or_call(P, val) : s->unread_tok;
		}
		if (s->has_pending) {
			if (directive_at_top(P))
				return end_directive(P, at, &s->pending_at);
			s->has_pending = false;
			L->dir_text = s->pending_text;
			L->dir_len = s->pending_len;
			run_directive(P, s->pending_dir, &s->pending_at);
			continue;
		}
		int before = L->prev_raw;
		int tok = raw_token(P, val, at);
		if ((tok == TK_VECTOR3 || tok == TK_NUMBER) && before == TK_VECTOR3)
			return implicit_comma(P, tok, val, at);
		if (tok == TK_IDENT && calls_macro(P, val->id.sym)) {
			call_macro(P, val->id.sym, at);
			continue;
		}
		if (tok == TK_IDENT)
			return ident_or_call(P, val);
		if (tok == TK_DIRECTIVE) {
			if (directive_at_top(P)) {
				set_pending(P, val->fn, at);
				return end_directive(P, at, at);
			}
			L->dir_text = L->tok_text;
			L->dir_len = L->tok_len;
			run_directive(P, val->fn, at);
			continue;
		}
		if (tok == 0 && s->parent) {
			pop_source(P);
			continue;
		}
		if (tok == 0 && !L->main_closed) {
			L->main_closed = true;
			close_open_conds(P);
		}
		return tok;
	}
}

/* Drops tokens up to the close that balances an open just read (or the end of input). */
static void skip_balanced(sdl_state *P, int open, int close)
{
	int depth = 1;
	while (depth > 0 && !P->diag.stop) {
		SCN_STYPE v;
		diag_loc at;
		int tok = fetch(P, &v, &at);
		if (tok == 0)
			return;
		depth += (tok == open) - (tok == close);
	}
}

/* Drops the rest of a block whose '{' was just read (after an unsupported keyword). */
static void skip_block(sdl_state *P)
{
	skip_balanced(P, '{', '}');
}

/* What identifier id means as it is read: a plain value copied, a binding
 * that holds an object, transform or camera copied into a temporary, so
 * that it is what the parser finds even after the scope it was read in is
 * gone (the end of a macro, read as the next token). */
static void resolve_ident(sdl_state *P, sdl_ident *id, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	id->ref = NULL;
	id->val = val_error();
	if (!id->sym)
		return;
	L->ident_sym = id->sym;
	L->ident_at = *at;
	const sym_binding *b = sym_lookup(&P->syms, id->sym);
	if (!b || b->mac)
		return;
	if (b->obj || b->xfm || b->cam || b->arr)
		id->ref = sym_temp(P, id->sym, b, L->nframes, at);
	else
		id->val = b->val;
}

/* True when the innermost open block is a triangle or smooth_triangle of a mesh. */
static bool in_mesh_triangle(const lex_state *L)
{
	if (L->nblocks < 2 || L->nblocks > LEX_BLOCKS)
		return false;
	int tri = L->blocks[L->nblocks - 1];
	return (tri == TK_TRIANGLE || tri == TK_SMOOTH_TRIANGLE) && L->blocks[L->nblocks - 2] == TK_MESH;
}

/* A texture of a mesh's triangle, just read at at, which penumbra does not
 * support: reported, and its block dropped, so that the mesh is read on;
 * the token after it. */
static int drop_triangle_texture(sdl_state *P, SCN_STYPE *val, diag_loc *at)
{
	diag_error(&P->diag, at, PN_EXIT_SCENE, "a texture per mesh triangle is not supported by penumbra "
		   "(the mesh's own texture, after its triangles, is)");
	int tok = fetch(P, val, at);
	if (tok != '{')
		return tok;
	skip_block(P);
	return fetch(P, val, at);
}

/* 'inverse' is a keyword of transform { } only: elsewhere it is POV-Ray's
 * object modifier (inside out, for CSG), an unsupported keyword like the
 * others; tok itself otherwise. */
static int inverse_outside_transform(const lex_state *L, int tok, SCN_STYPE *val)
{
	if (tok != TK_INVERSE || L->nblocks > LEX_BLOCKS) /* too deep to tell: as written */
		return tok;
	if (L->nblocks > 0 && L->blocks[L->nblocks - 1] == TK_TRANSFORM)
		return tok;
	val->str = "inverse";
	return TK_UNSUPPORTED;
}

/* The parser's scanner: the next token, with the bookkeeping for messages. */
int scn_lex(SCN_STYPE *val, SCN_LTYPE *at, sdl_state *P)
{
	lex_state *L = L_OF(P);
	lex_frame *f = L->frame;
	int tok;
	if (f->start || f->done) {
		tok = f->start;
		f->start = 0;
		*at = here(P);
		return tok;
	}
	if (L->calls_ended)
		L->calls.n = L->calls.live; /* the token after their '#end' was read by the parser */
	tok = fetch(P, val, at);
	L->calls_ended = L->calls.n > L->calls.live;
	if (tok == TK_TEXTURE && in_mesh_triangle(L))
		tok = drop_triangle_texture(P, val, at);
	tok = inverse_outside_transform(L, tok, val);
	if (L->after_unsupported && tok == '{') {
		skip_block(P);
		tok = fetch(P, val, at);
	}
	L->after_unsupported = tok == TK_UNSUPPORTED;
	if (tok == TK_IDENT)
		resolve_ident(P, &val->id, at);
	f->ntok++;
	if (tok == '{' || tok == '(' || tok == '[')
		f->depth++;
	else if ((tok == '}' || tok == ')' || tok == ']') && f->depth > 0)
		f->depth--;
	if (tok == '{') {
		if (L->nblocks < LEX_BLOCKS) {
			L->blocks[L->nblocks] = L->prev_tok;
			L->block_at[L->nblocks] = *at;
			L->block_errors[L->nblocks] = P->diag.nerrors;
		}
		L->nblocks++;
	} else if (tok == '}' && L->nblocks > 0) {
		L->nblocks--;
		L->closed_errors = L->nblocks < LEX_BLOCKS ? L->block_errors[L->nblocks] : P->diag.nerrors;
	}
	L->prev_tok = tok;
	L->call_failed = L->call_failed && tok == 0;
	L->last_tok = tok;
	L->last_val = *val;
	L->last_at = *at;
	L->last_text = L->tok_text;
	L->last_len = L->tok_len;
	L->last_word = tok == TK_UNSUPPORTED ? val->str : NULL;
	L->last_implicit = tok == ',' ? L->implicit_next : 0;
	L->implicit_next = 0;
	return tok;
}

/* Hands a directive parser's unused lookahead back, to be read again. */
void lex_unread(sdl_state *P, int tok, const SCN_STYPE *val, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	if (tok <= 0 || tok == TK_END_DIRECTIVE || s->has_unread)
		return;
	s->has_unread = true;
	s->unread_tok = tok;
	s->unread_val = *val;
	s->unread_at = *at;
	s->unread_text = L->last_text;
	s->unread_len = L->last_len;
	if (tok == '{' || tok == '(' || tok == '[')
		L->frame->depth--;
}

/* The name of the #declare or #local being parsed (bound to an error value
 * when the rest fails to parse); returns it. */
struct sym *lex_declaring(sdl_state *P, struct sym *name)
{
	L_OF(P)->frame->declaring = name;
	return name;
}

/* The parser reduced its start symbol: its next token is the end of input. */
void lex_done(sdl_state *P)
{
	L_OF(P)->frame->done = true;
}

/* After a failed directive: drops its remaining tokens up to where its brackets close. */
static void skip_rest(sdl_state *P, int depth)
{
	lex_state *L = L_OF(P);
	while (depth > 0 && !P->diag.stop) {
		SCN_STYPE v;
		diag_loc at;
		lex_source *s = L->top;
		if (s->has_unread) {
			s->has_unread = false;
			continue;
		}
		if (s->has_pending)
			return;
		int tok = raw_token(P, &v, &at);
		if (tok == 0 || tok == TK_DIRECTIVE) {
			if (tok == TK_DIRECTIVE)
				set_pending(P, v.fn, &at);
			return;
		}
		depth += (tok == '{' || tok == '(' || tok == '[') - (tok == '}' || tok == ')' || tok == ']');
	}
}

/* Drops the rest of line line of the current file, up to a ';' (dropped too);
 * a directive or a token on a later line stays to be read. */
static void drop_line(sdl_state *P, int line)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	while (!s->has_unread && !s->has_pending && !P->diag.stop) {
		SCN_STYPE v;
		diag_loc at;
		int tok = raw_token(P, &v, &at);
		if (tok == TK_DIRECTIVE) {
			set_pending(P, v.fn, &at);
		} else if (tok > 0 && at.first_line > line) {
			s->has_unread = true;
			s->unread_tok = tok;
			s->unread_val = v;
			s->unread_at = at;
			s->unread_text = L->tok_text;
			s->unread_len = L->tok_len;
		}
		if (tok <= 0 || tok == ';')
			return;
	}
}

/* After a failed directive with no bracket open: the token it failed at is
 * given back when it is on a later line than the directive (the directive
 * was cut short); else the rest of the directive's line is dropped. */
static void skip_line(sdl_state *P)
{
	lex_state *L = L_OF(P);
	int line = L->dir_at.first_line;
	if (P->diag.stop || L->last_at.src != L->top->src)
		return;
	if (L->last_at.first_line > line && L->last_tok > 0 && L->last_tok != TK_END_DIRECTIVE) {
		lex_unread(P, L->last_tok, &L->last_val, &L->last_at);
		return;
	}
	if (L->last_tok != ';' && L->last_tok > 0 && L->last_tok != TK_END_DIRECTIVE)
		drop_line(P, line);
}

/* Runs a nested parser for a directive's argument; 0 when it parsed. */
static int nested(sdl_state *P, int start, int kind)
{
	lex_state *L = L_OF(P);
	if (L->nframes >= SDL_MAX_DIRECTIVE_NESTING) {
		diag_fatal(&P->diag, &L->dir_at, PN_EXIT_RESOURCE, "%s nested more than %d deep",
			   kind == LEX_ARGS ? "macro calls inside the arguments of macro calls" : "directives",
			   SDL_MAX_DIRECTIVE_NESTING);
		return -1;
	}
	lex_frame f = { .up = L->frame, .start = start, .kind = kind, .macro_depth = L->macro_depth };
	L->frame = &f;
	L->nframes++;
	int r = scn_parse(P);
	if (r != 0 && f.declaring) {
		sdl_value failed = val_error(); /* its uses say nothing more about it */
		sym_declare_value(P, f.declaring, NULL, &failed, NULL);
	}
	L->frame = f.up;
	L->nframes--;
	sym_temps_release(&P->syms, L->nframes + 1, NULL);
	if (r != 0 && f.depth > 0)
		skip_rest(P, f.depth);
	else if (r != 0)
		skip_line(P);
	return r;
}

/* Swallows one ';' after a declaration when there is one. */
static void swallow_semicolon(sdl_state *P)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	if (s->has_unread) {
		if (s->unread_tok == ';')
			s->has_unread = false;
		return;
	}
	if (s->has_pending || P->diag.stop)
		return;
	SCN_STYPE v;
	diag_loc at;
	int tok = raw_token(P, &v, &at);
	if (tok == ';' || tok == 0)
		return;
	if (tok == TK_DIRECTIVE) {
		set_pending(P, v.fn, &at);
		return;
	}
	s->has_unread = true;
	s->unread_tok = tok;
	s->unread_val = v;
	s->unread_at = at;
	s->unread_text = L->tok_text;
	s->unread_len = L->tok_len;
}

/* The word of a directive token's text ("#  macro" gives "macro"). */
static const char *directive_word(const char *text, size_t len, size_t *n)
{
	size_t i = 1;
	while (i < len && (text[i] == ' ' || text[i] == '\t'))
		i++;
	*n = len - i;
	return text + i;
}

/* True when directive d opens a block that its own '#end' closes. */
static bool opens_block(int d)
{
	return d == DIR_IF || d == DIR_IFDEF || d == DIR_IFNDEF || d == DIR_WHILE || d == DIR_FOR || d == DIR_MACRO
		|| d == DIR_SWITCH;
}

/* The next token of text being skipped: a directive read ahead first (it
 * follows the directive whose text is skipped: a failed '#if X' before its
 * '#end'), then raw tokens, not interned. */
static int skipped_token(sdl_state *P, SCN_STYPE *v, diag_loc *at)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	if (s->has_pending) {
		s->has_pending = false;
		v->fn = s->pending_dir;
		*at = s->pending_at;
		L->tok_text = s->pending_text;
		L->tok_len = s->pending_len;
		return TK_DIRECTIVE;
	}
	L->skipping = true;
	int tok = raw_token(P, v, at);
	L->skipping = false;
	return tok;
}

/* How skip_to ended. */
enum { SKIP_EOF, SKIP_END, SKIP_ELSE };

/* Skips the text of a branch not taken, up to the matching '#end' (consumed)
 * or, when else_ok, up to a '#else' or a true '#elseif' at the same level
 * (which open the taken branch); the end of the file first is an error at
 * open_at, the directive what. Returns SKIP_ELSE when a branch was opened. */
static int skip_to(sdl_state *P, bool else_ok, const diag_loc *open_at, const char *what)
{
	lex_state *L = L_OF(P);
	int depth = 0;
	lex_source *s = L->top;
	s->has_unread = false;
	while (!P->diag.stop) {
		SCN_STYPE v;
		diag_loc at;
		int tok = skipped_token(P, &v, &at);
		if (tok == 0) {
			diag_error(&P->diag, open_at, PN_EXIT_SCENE, "'%s' without '#end' before the end of the file",
				   what);
			return SKIP_EOF;
		}
		if (tok != TK_DIRECTIVE)
			continue;
		int d = v.fn;
		if (opens_block(d)) {
			depth++;
		} else if (d == DIR_END) {
			if (depth-- == 0)
				return SKIP_END;
		} else if (depth == 0 && else_ok && d == DIR_ELSE) {
			return SKIP_ELSE;
		} else if (depth == 0 && else_ok && d == DIR_ELSEIF) {
			L->dir_at = at;
			L->cond_ok = false;
			if (nested(P, TK_START_COND, DIR_ELSEIF) == 0 && L->cond_ok && L->cond_value)
				return SKIP_ELSE;
		}
	}
	return SKIP_EOF;
}

/* skip_to: true when a branch was opened. */
static bool skip_branch(sdl_state *P, bool else_ok, const diag_loc *open_at, const char *what)
{
	return skip_to(P, else_ok, open_at, what) == SKIP_ELSE;
}

/* True for the conditionals that are loops. */
static bool is_loop(int kind)
{
	return kind == DIR_WHILE || kind == DIR_FOR;
}

/* Opens an #if whose branch is taken. */
static void push_cond(sdl_state *P, int kind, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	if (!grow1((void **)&L->conds, L->nconds, &L->capconds, sizeof *L->conds)) {
		sdl_out_of_memory(P, at);
		return;
	}
	L->conds[L->nconds++] = (lex_cond){ .kind = kind, .owner = L->top, .at = *at };
	if (is_loop(kind))
		L->loops_open++;
}

/* Closes the innermost conditional. */
static void pop_cond(sdl_state *P)
{
	lex_state *L = L_OF(P);
	if (L->nconds == 0)
		return;
	if (is_loop(L->conds[--L->nconds].kind))
		L->loops_open--;
}

/* The innermost conditional when it belongs to the current file, or NULL. */
static lex_cond *open_cond(sdl_state *P)
{
	lex_state *L = L_OF(P);
	if (L->nconds == 0 || L->nconds <= L->top->nconds)
		return NULL;
	return &L->conds[L->nconds - 1];
}

/* Makes the scanner read the current file again from pos, at line:col. */
static void rewind_to(sdl_state *P, const char *pos, int line, int col)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	size_t off = (size_t)(pos - s->file->text);
	void *old = s->buf;
	s->buf = scn_scan_from(L->scanner, s->file->text + off, s->file->len - off);
	if (!s->buf) {
		s->buf = old;
		sdl_out_of_memory(P, NULL);
		return;
	}
	scn_buffer_free(L->scanner, old);
	s->line = line;
	s->col = col;
	s->has_unread = false;
	s->has_pending = false;
}

/* Reports that loop c ran past the limit of iterations; a #for says how
 * many more times its range would have run it. */
static void loop_limit_error(sdl_state *P, const lex_cond *c)
{
	const sym_binding *b = c->kind == DIR_FOR ? sym_lookup(&P->syms, c->var) : NULL;
	if (b && b->val.type == VAL_FLOAT)
		diag_fatal(&P->diag, &c->at, PN_EXIT_RESOURCE, "the #for loop ran more than %d times (the limit), "
			   "with about %.3g more to go from %s = %g to %g in steps of %g", SDL_MAX_LOOP_ITERATIONS,
			   floor((c->end - b->val.u.v[0]) / c->step) + 1, c->var->name, b->val.u.v[0], c->end, c->step);
	else
		diag_fatal(&P->diag, &c->at, PN_EXIT_RESOURCE, "the %s loop ran more than %d times (the limit)",
			   cond_name(c->kind), SDL_MAX_LOOP_ITERATIONS);
}

/* Counts one more iteration of loop c; false (after a fatal error) past the caps. */
static bool count_iteration(sdl_state *P, lex_cond *c)
{
	lex_state *L = L_OF(P);
	if (++c->iterations > SDL_MAX_LOOP_ITERATIONS) {
		loop_limit_error(P, c);
		return false;
	}
	if (++L->total_iterations > SDL_MAX_TOTAL_ITERATIONS) {
		diag_fatal(&P->diag, &c->at, PN_EXIT_RESOURCE,
			   "the loops of the scene ran more than %d times in all (the limit)", SDL_MAX_TOTAL_ITERATIONS);
		return false;
	}
	return true;
}

/* True when the text of the loop that starts here holds a #break of its own
 * (not one of a loop, #switch or macro inside it); the scanner is put back. */
static bool loop_has_break(sdl_state *P)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	const char *pos = scn_position(L->scanner);
	int line = s->line, col = s->col, depth = 0, shield = 0;
	bool found = false;
	while (!found && !P->diag.stop) {
		SCN_STYPE v;
		diag_loc at;
		L->skipping = true;
		int tok = raw_token(P, &v, &at);
		L->skipping = false;
		int d = tok == TK_DIRECTIVE ? v.fn : DIR_UNKNOWN;
		if (tok == 0 || (d == DIR_END && depth == 0))
			break;
		if (opens_block(d)) {
			depth++;
			if (!shield && d != DIR_IF && d != DIR_IFDEF && d != DIR_IFNDEF)
				shield = depth;
		} else if (d == DIR_END && depth-- == shield) {
			shield = 0;
		}
		found = d == DIR_BREAK && !shield;
	}
	rewind_to(P, pos, line, col);
	return found;
}

/* Evaluates the condition of the #while at L->dir_at; true when it holds. A
 * condition that holds and reads no identifier holds for ever unless the
 * loop has a #break: without one, a fatal error at once. */
static bool while_holds(sdl_state *P)
{
	lex_state *L = L_OF(P);
	L->cond_ok = false;
	P->syms.read_stamp = 0;
	if (nested(P, TK_START_COND, DIR_WHILE) != 0 || !L->cond_ok || !L->cond_value)
		return false;
	if (P->syms.read_stamp == 0 && !loop_has_break(P)) {
		diag_fatal(&P->diag, &L->dir_at, PN_EXIT_SCENE,
			   "the #while loop never ends: its condition is true and reads no identifier");
		return false;
	}
	return true;
}

/* Remembers the symbol table's counters when the condition of #while c held. */
static void while_note(sdl_state *P, lex_cond *c)
{
	c->stamps = P->syms.stamps;
	c->drops = P->syms.drops;
}

/* True when the last iteration of #while c made, changed and dropped no
 * binding: the next ones would repeat it for ever (nothing else has state). */
static bool while_endless(const sdl_state *P, const lex_cond *c)
{
	return P->syms.stamps == c->stamps && P->syms.drops == c->drops;
}

/* True when the #for variable is within the loop's range, to POV-Ray's
 * tolerance of 1e-10 (#for (I, 0, 0.3, 0.1) runs for 0.30000000000000004). */
static bool for_continues(double x, double end, double step)
{
	return step > 0 ? x < end + 1e-10 : x > end - 1e-10;
}

/* #end of a loop: the next iteration, or the end of the loop. */
static void loop_end(sdl_state *P, lex_cond *c)
{
	lex_state *L = L_OF(P);
	if (!count_iteration(P, c))
		return;
	if (c->kind == DIR_FOR) {
		const sym_binding *b = sym_lookup(&P->syms, c->var);
		if (!b || b->val.type != VAL_FLOAT) {
			diag_error(&P->diag, &c->at, PN_EXIT_SCENE, "the #for variable '%s' is no longer a float",
				   c->var->name);
			pop_cond(P);
			return;
		}
		double x = b->val.u.v[0] + c->step;
		if (x == b->val.u.v[0]) {
			diag_fatal(&P->diag, &c->at, PN_EXIT_SCENE, "the #for loop never ends: its step %g added to "
				   "%s = %g leaves it unchanged (beyond the precision of numbers)", c->step, c->var->name, x);
			return;
		}
		sym_set_float(P, c->var, x);
		if (!for_continues(x, c->end, c->step)) {
			pop_cond(P);
			return;
		}
		rewind_to(P, c->resume, c->line, c->col);
		return;
	}
	if (while_endless(P, c)) {
		diag_fatal(&P->diag, &c->at, PN_EXIT_SCENE,
			   "the #while loop never ends: an iteration changed no identifier");
		return;
	}
	rewind_to(P, c->resume, c->line, c->col);
	L->dir_at = c->at;
	diag_loc open_at = c->at;
	size_t idx = (size_t)(c - L->conds);
	bool again = while_holds(P); /* may call macros, which move the conditionals */
	if (idx >= L->nconds)
		return;
	if (again) {
		while_note(P, &L->conds[idx]);
		return;
	}
	pop_cond(P);
	skip_branch(P, false, &open_at, "#while");
}

/* Macros. */

/* True when an identifier just read may call a macro: it is not the name a
 * directive declares, tests or undefines, nor a #macro's own. */
static bool may_call(const sdl_state *P)
{
	const lex_frame *f = P->lex.frame;
	switch (f ? f->kind : 0) {
	case DIR_DECLARE: case DIR_LOCAL: case DIR_UNDEF: return f->ntok != 0;
	case DIR_IFDEF: case DIR_IFNDEF: case DIR_FOR: return f->ntok != 1;
	case DIR_MACRO: return false;
	default: return true;
	}
}

/* True when identifier s, just read, calls a macro: it is bound to one, and
 * may call it. */
static bool calls_macro(sdl_state *P, sym *s)
{
	const sym_binding *b = s ? sym_lookup(&P->syms, s) : NULL;
	return b && b->mac && may_call(P);
}

/* Drops the arguments of a call whose '(' was just read, up to its ')'. */
static void skip_call_args(sdl_state *P)
{
	lex_frame *f = L_OF(P)->frame;
	f->depth++; /* a directive among them does not end the one being parsed */
	skip_balanced(P, '(', ')');
	f->depth--;
}

/* An identifier just read that is no macro: a call Name(...) of what is not
 * one when a '(' follows in the text, its arguments dropped (the parser
 * reports the call); else the identifier. */
static int ident_or_call(sdl_state *P, SCN_STYPE *val)
{
	lex_state *L = L_OF(P);
	const char *p = val->id.sym && may_call(P) ? scn_position(L->scanner) : "";
	while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
		p++;
	if (*p != '(')
		return TK_IDENT;
	const char *text = L->tok_text;
	size_t len = L->tok_len;
	SCN_STYPE paren;
	diag_loc paren_at;
	raw_token(P, &paren, &paren_at);
	skip_call_args(P);
	L->tok_text = text;
	L->tok_len = len;
	return TK_CALL;
}

/* Keeps the token just read (tok, v, at) to be read next. */
static void keep_token(sdl_state *P, int tok, const SCN_STYPE *v, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	if (tok == TK_DIRECTIVE) {
		set_pending(P, v->fn, at);
		return;
	}
	if (tok <= 0)
		return;
	s->has_unread = true;
	s->unread_tok = tok;
	s->unread_val = *v;
	s->unread_at = *at;
	s->unread_text = L->tok_text;
	s->unread_len = L->tok_len;
}

/* Reads the '(' after the name of macro s (at at), kept to be read again;
 * false after reporting that it is missing. */
static bool paren_follows(sdl_state *P, const sym *s, const diag_loc *at)
{
	SCN_STYPE v;
	diag_loc a;
	int tok = raw_token(P, &v, &a);
	keep_token(P, tok, &v, &a);
	if (tok == '(')
		return true;
	diag_error(&P->diag, at, PN_EXIT_SCENE, "the macro '%s' is called without its arguments: '(' must follow its name",
		   s->name);
	return false;
}

/* Drops the arguments read from base on. */
static void drop_args(sdl_state *P, size_t base)
{
	lex_state *L = L_OF(P);
	while (L->nargs > base)
		sym_binding_clear(&L->args[--L->nargs].b);
}

/* Puts the call of macro s (m) at at on the stack of calls, for the notes of
 * the messages from its body, after dropping the calls that ended; false
 * when out of memory. */
static bool call_started(sdl_state *P, const sym *s, const sym_macro *m, const diag_loc *at)
{
	diag_calls *c = &L_OF(P)->calls;
	c->n = c->live;
	if (!grow1((void **)&c->v, c->n, &c->cap, sizeof *c->v))
		return false;
	diag_loc body = { m->src, m->line, m->col, m->end_line, m->end_col };
	c->v[c->n++] = (diag_call){ s->name, *at, body };
	c->live = c->n;
	return true;
}

/* The innermost macro call ended: it stays on the stack of calls until the
 * parser has read the token after it (it may report its body's last text then). */
static void call_ended(sdl_state *P)
{
	lex_state *L = L_OF(P);
	L->macro_depth--;
	if (L->calls.live > 0)
		L->calls.live--;
}

/* Starts reading the body of macro m as the innermost source; false when out of memory. */
static bool push_body(sdl_state *P, const sym_macro *m)
{
	lex_state *L = L_OF(P);
	lex_source *s = calloc(1, sizeof *s);
	size_t off = (size_t)(m->body - m->file->text);
	if (s)
		s->buf = scn_scan_from(L->scanner, m->file->text + off, m->file->len - off);
	if (!s || !s->buf) {
		free(s);
		return false;
	}
	s->parent = L->top;
	s->src = m->src;
	s->file = m->file;
	s->line = m->line;
	s->col = m->col;
	s->nconds = L->nconds;
	s->macro_body = true;
	L->top = s;
	return true;
}

/* Binds the n arguments from base on to the parameters of m, in a new scope. */
static void bind_params(sdl_state *P, const sym_macro *m, size_t base)
{
	lex_state *L = L_OF(P);
	sym_push_scope(&P->syms);
	for (unsigned i = 0; i < m->nparams; i++)
		sym_bind_param(P, m->params[i], &L->args[base + i].b);
	L->nargs = base;
}

/* Calls macro s, whose name was just read at at: reads its arguments, then
 * its body, in a new scope holding its parameters, up to its '#end'. */
static void call_macro(sdl_state *P, sym *s, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	diag_loc call_at = *at;
	if (!paren_follows(P, s, &call_at))
		return;
	size_t base = L->nargs;
	diag_loc dir_at = L->dir_at;
	L->dir_at = call_at;
	int r = nested(P, TK_START_ARGS, LEX_ARGS);
	L->dir_at = dir_at;
	const sym_binding *b = sym_lookup(&P->syms, s);
	const sym_macro *m = b ? b->mac : NULL;
	size_t n = L->nargs - base;
	if (r != 0 || P->diag.stop || !m) {
		L->call_failed = r != 0;
		drop_args(P, base);
		return;
	}
	if (n != m->nparams) {
		diag_error(&P->diag, &call_at, PN_EXIT_SCENE, "the macro '%s' takes %u argument%s, not %zu", s->name,
			   m->nparams, m->nparams == 1 ? "" : "s", n);
		drop_args(P, base);
		return;
	}
	if (L->macro_depth >= SDL_MAX_MACRO_DEPTH) {
		diag_fatal(&P->diag, &call_at, PN_EXIT_RESOURCE, "macro calls nested more than %d deep "
			   "(the limit), at this call of '%s'", SDL_MAX_MACRO_DEPTH, s->name);
		drop_args(P, base);
		return;
	}
	bool noted = call_started(P, s, m, &call_at);
	if (!noted || !push_body(P, m)) {
		if (noted)
			L->calls.n = --L->calls.live;
		drop_args(P, base);
		sdl_out_of_memory(P, &call_at);
		return;
	}
	bind_params(P, m, base);
	L->macro_depth++;
	push_cond(P, DIR_MACRO, &call_at);
	lex_cond *c = open_cond(P);
	if (c)
		c->var = s;
}

/* The '#end' of a macro's body: back to the text after the call, out of its scope. */
static void macro_return(sdl_state *P)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	pop_cond(P);
	if (!s->macro_body || !s->parent)
		return;
	L->top = s->parent;
	scn_switch_to(L->scanner, L->top->buf);
	scn_buffer_free(L->scanner, s->buf);
	free(s);
	sym_pop_scope(&P->syms);
	call_ended(P);
}

/* #macro Name(P1, ...) body #end: the body is skipped here, and read by each call. */
static void do_macro(sdl_state *P, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->nparams = 0;
	L->macro_name = NULL;
	bool ok = nested(P, TK_START_MACRO, DIR_MACRO) == 0 && L->macro_name;
	lex_source *s = L->top;
	sym_macro def = { .file = s->file, .src = s->src, .body = scn_position(L->scanner), .line = s->line,
		.col = s->col, .at = L->macro_at };
	ok = ok && !s->has_unread && !s->has_pending;
	if (skip_to(P, false, at, "#macro") != SKIP_END || !ok)
		return;
	def.end_line = s->line;
	def.end_col = s->col;
	sym_macro *m = malloc(sizeof *m + L->nparams * sizeof *m->params);
	if (!m) {
		sdl_out_of_memory(P, at);
		return;
	}
	*m = def;
	m->nparams = (unsigned)L->nparams;
	if (L->nparams)
		memcpy(m->params, L->params, L->nparams * sizeof *m->params);
	sym_define_macro(P, L->macro_name, m);
}

/* #switch, #case, #range, #break. */

/* True when the clause directive d (DIR_CASE, DIR_RANGE) at at, whose
 * arguments are read now, holds for value v. */
static bool clause_holds(sdl_state *P, int d, double v, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->dir_at = *at;
	L->value_ok = false;
	if (nested(P, d == DIR_CASE ? TK_START_VALUE : TK_START_RANGE, d) != 0 || !L->value_ok)
		return false;
	if (d == DIR_CASE)
		return fabs(L->value - v) < 1e-10;
	return L->range_lo <= v && v <= L->range_hi;
}

/* Skips the clauses of the innermost #switch that do not hold, up to one
 * that does, its #else (both then read) or its #end (consumed, the switch
 * closed); the end of the file first is an error at the #switch. */
static void next_clause(sdl_state *P)
{
	lex_state *L = L_OF(P);
	size_t idx = L->nconds - 1;
	double v = L->conds[idx].value;
	diag_loc open_at = L->conds[idx].at;
	int depth = 0;
	lex_source *s = L->top;
	s->has_unread = false;
	s->has_pending = false;
	while (!P->diag.stop) {
		SCN_STYPE tv;
		diag_loc at;
		L->skipping = true;
		int tok = raw_token(P, &tv, &at);
		L->skipping = false;
		if (tok == 0) {
			diag_error(&P->diag, &open_at, PN_EXIT_SCENE, "'#switch' without '#end' before the end of the file");
			break;
		}
		int d = tok == TK_DIRECTIVE ? tv.fn : DIR_UNKNOWN;
		if (opens_block(d))
			depth++;
		else if (d == DIR_END && depth-- == 0)
			break;
		else if (depth == 0 && (d == DIR_ELSE
			 || ((d == DIR_CASE || d == DIR_RANGE) && clause_holds(P, d, v, &at))))
			return;
	}
	/* the switch ends here, unless a directive in a clause's parentheses closed it */
	while (L->nconds > idx && L->conds[idx].kind == DIR_SWITCH)
		pop_cond(P);
}

/* Skips to the #end of the innermost #switch (consumed) and closes it. */
static void do_skip_switch(sdl_state *P)
{
	lex_cond *c = open_cond(P);
	diag_loc open_at = c->at;
	pop_cond(P);
	skip_branch(P, false, &open_at, "#switch");
}

/* #switch (value): reads the first clause that holds. */
static void do_switch(sdl_state *P, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->value_ok = false;
	bool ok = nested(P, TK_START_VALUE, DIR_SWITCH) == 0 && L->value_ok;
	double v = L->value;
	push_cond(P, DIR_SWITCH, at);
	lex_cond *c = open_cond(P);
	if (!c)
		return;
	c->value = v;
	if (ok)
		next_clause(P);
	else
		do_skip_switch(P);
}

/* The innermost conditional when it is a #switch of the current file, else
 * NULL after reporting directive what without one. */
static lex_cond *open_switch(sdl_state *P, const char *what, const diag_loc *at)
{
	lex_cond *c = open_cond(P);
	if (c && c->kind == DIR_SWITCH)
		return c;
	diag_error(&P->diag, at, PN_EXIT_SCENE, "'%s' without '#switch'", what);
	return NULL;
}

/* #case or #range met in a clause being read: as in POV-Ray, the text goes
 * on into the next clause whether it holds or not (up to a #break or the
 * #end); its arguments are read and left unused. */
static void do_case(sdl_state *P, int dir, const diag_loc *at)
{
	open_switch(P, dir == DIR_CASE ? "#case" : "#range", at);
	nested(P, dir == DIR_CASE ? TK_START_VALUE : TK_START_RANGE, dir);
}

/* Skips the text of n open blocks, up to their n '#end's (consumed); the end
 * of the file first is an error at open_at, the directive what. */
static void skip_blocks(sdl_state *P, int n, const diag_loc *open_at, const char *what)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	s->has_unread = false;
	s->has_pending = false;
	while (n > 0 && !P->diag.stop) {
		SCN_STYPE v;
		diag_loc at;
		L->skipping = true;
		int tok = raw_token(P, &v, &at);
		L->skipping = false;
		if (tok == 0) {
			diag_error(&P->diag, open_at, PN_EXIT_SCENE, "'%s' without '#end' before the end of the file", what);
			return;
		}
		if (tok == TK_DIRECTIVE)
			n += opens_block(v.fn) - (v.fn == DIR_END);
	}
}

/* #break: leaves the innermost #switch, #while or #for (skipping to its
 * #end), or the macro being called; the #if blocks it is in close too. */
static void do_break(sdl_state *P, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	size_t i = L->nconds;
	while (i > L->top->nconds && L->conds[i - 1].kind == DIR_IF)
		i--;
	if (i == L->top->nconds) {
		diag_error(&P->diag, at, PN_EXIT_SCENE, "'#break' outside '#switch', '#while', '#for' and '#macro'");
		return;
	}
	lex_cond *c = &L->conds[i - 1];
	int kind = c->kind, n = (int)(L->nconds - i) + 1;
	diag_loc open_at = c->at;
	while (L->nconds > i)
		pop_cond(P);
	if (kind == DIR_MACRO) {
		macro_return(P);
		return;
	}
	pop_cond(P);
	skip_blocks(P, n, &open_at, cond_name(kind));
}

/* #end. */
static void do_end(sdl_state *P, const diag_loc *at)
{
	lex_cond *c = open_cond(P);
	if (!c) {
		diag_error(&P->diag, at, PN_EXIT_SCENE, "'#end' without '#if', '#while' or '#for'");
		return;
	}
	if (c->kind == DIR_IF || c->kind == DIR_SWITCH)
		pop_cond(P);
	else if (c->kind == DIR_MACRO)
		macro_return(P);
	else
		loop_end(P, c);
}

/* #else / #elseif after a taken branch: skips to the matching #end. */
static void do_else(sdl_state *P, int dir, const diag_loc *at)
{
	lex_cond *c = open_cond(P);
	if (c && c->kind == DIR_SWITCH && dir == DIR_ELSE)
		return; /* a clause of a #switch goes on into its #else, as in POV-Ray */
	if (!c || c->kind != DIR_IF) {
		diag_error(&P->diag, at, PN_EXIT_SCENE, "'%s' without '#if'", dir == DIR_ELSE ? "#else" : "#elseif");
		if (dir == DIR_ELSEIF)
			nested(P, TK_START_COND, dir);
		return;
	}
	diag_loc open_at = c->at;
	pop_cond(P);
	skip_branch(P, false, &open_at, "#if");
}

/* #if, #ifdef, #ifndef. */
static void do_if(sdl_state *P, int dir, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->cond_ok = false;
	if (nested(P, dir == DIR_IF ? TK_START_COND : TK_START_IFDEF, dir) != 0 || !L->cond_ok)
		L->cond_value = false;
	bool taken = dir == DIR_IFNDEF ? !L->cond_value : L->cond_value;
	const char *what = dir == DIR_IFDEF ? "#ifdef" : dir == DIR_IFNDEF ? "#ifndef" : "#if";
	if (taken || skip_branch(P, true, at, what))
		push_cond(P, DIR_IF, at);
}

/* #while. */
static void do_while(sdl_state *P, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	lex_source *s = L->top;
	const char *resume = scn_position(L->scanner);
	int line = s->line, col = s->col;
	if (while_holds(P)) {
		push_cond(P, DIR_WHILE, at);
		lex_cond *c = open_cond(P);
		if (c) {
			c->resume = resume;
			c->line = line;
			c->col = col;
			while_note(P, c);
		}
		return;
	}
	skip_branch(P, false, at, "#while");
}

/* #for (set up by lex_for from the parser). */
static void do_for(sdl_state *P, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->for_skip = false;
	if (nested(P, TK_START_FOR, DIR_FOR) != 0 || L->for_skip)
		skip_branch(P, false, at, "#for");
}

/* The file name[...] joined to the directory dir[0 .. dl), in a new string. */
static char *join_path(const char *dir, size_t dl, const char *name)
{
	char *p = malloc(dl + strlen(name) + 2);
	if (!p)
		return NULL;
	memcpy(p, dir, dl);
	if (dl && p[dl - 1] != '/')
		p[dl++] = '/';
	strcpy(p + dl, name);
	return p;
}

/* Candidate k of the include search for name: the including file's
 * directory, each -I directory, the installed directory; NULL past the end. */
static char *include_candidate(sdl_state *P, const char *name, size_t k, bool *done)
{
	lex_state *L = L_OF(P);
	*done = false;
	if (name[0] == '/') {
		*done = k > 0;
		return k == 0 ? strdup(name) : NULL;
	}
	if (k == 0) {
		const char *here_name = L->top->file->name;
		return join_path(here_name, dir_len(here_name), name);
	}
	if (k <= L->ninclude)
		return join_path(L->include_dirs[k - 1], strlen(L->include_dirs[k - 1]), name);
	if (k == L->ninclude + 1 && L->data_dir[0])
		return join_path(L->data_dir, strlen(L->data_dir), name);
	*done = true;
	return NULL;
}

/* True when the include file lib, as #include would find it, declares name
 * (a line "#declare name ="): for the message about an undeclared name. */
bool lex_include_declares(sdl_state *P, const char *lib, const char *name)
{
	char *path = NULL, *text = NULL;
	size_t len = 0, n = strlen(name);
	struct stat st;
	int err = ENOENT;
	bool done = !L_OF(P)->top;
	for (size_t k = 0; err == ENOENT && !done; k++) {
		free(path);
		path = include_candidate(P, lib, k, &done);
		if (path)
			err = read_whole(path, &text, &len, &st);
	}
	free(path);
	bool found = false;
	for (const char *p = text; !err && p && !found; ) {
		const char *end = memchr(p, '\n', len - (size_t)(p - text));
		const char *q = p;
		while (q < text + len && (*q == ' ' || *q == '\t'))
			q++;
		if ((size_t)(text + len - q) > 9 + n && memcmp(q, "#declare ", 9) == 0 && memcmp(q + 9, name, n) == 0) {
			q += 9 + n;
			while (q < text + len && (*q == ' ' || *q == '\t'))
				q++;
			found = q < text + len && *q == '=';
		}
		p = end ? end + 1 : NULL;
	}
	free(text);
	return found;
}

/* True when the file with identity st is already being read (an include cycle). */
static bool being_read(sdl_state *P, const struct stat *st)
{
	for (lex_source *s = L_OF(P)->top; s; s = s->parent)
		if (s->has_id && s->dev == st->st_dev && s->ino == st->st_ino)
			return true;
	return false;
}

/* Resolves and enters an #include file. */
static void do_include(sdl_state *P, const char *name, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	if (!*name) {
		L->include_failed = true;
		diag_error(&P->diag, at, PN_EXIT_SCENE, "#include of an empty file name");
		return;
	}
	if (L->include_depth >= SDL_MAX_INCLUDE_DEPTH) {
		diag_fatal(&P->diag, at, PN_EXIT_RESOURCE, "#include nested more than %d deep", SDL_MAX_INCLUDE_DEPTH);
		return;
	}
	char *path = NULL, *text = NULL;
	size_t len = 0;
	struct stat st;
	int err = ENOENT;
	diag_file *f = NULL;
	bool done = false;
	for (size_t k = 0; err == ENOENT && !done; k++) {
		free(path);
		path = include_candidate(P, name, k, &done);
		if (!path)
			continue;
		f = known_file(P, path);
		err = f ? (stat(path, &st) == 0 ? 0 : errno) : read_whole(path, &text, &len, &st);
	}
	L->include_failed |= err != 0;
	if (err) {
		if (err == ENOENT)
			diag_error(&P->diag, at, PN_EXIT_INPUT, "cannot find include file '%s'", name);
		else
			diag_error(&P->diag, at, err == EFBIG ? PN_EXIT_RESOURCE : PN_EXIT_INPUT,
				   "cannot read include file '%s': %s", path, read_error(err));
		free(path);
		return;
	}
	if (being_read(P, &st)) {
		L->include_failed = true;
		diag_error(&P->diag, at, PN_EXIT_SCENE, "include cycle: '%s' is already being read", path);
		free(text);
		free(path);
		return;
	}
	if (!f)
		f = add_file(P, path, text, len);
	free(path);
	const diag_src *src = f ? add_src(P, f, L->top->src, at->first_line, at->first_column) : NULL;
	if (!src || !push_source(P, f, src, &st))
		sdl_out_of_memory(P, at);
}

/* #debug, #warning, #error, #include: their string argument. */
static void do_string_directive(sdl_state *P, int dir, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->string_ok = false;
	int errors = P->diag.nerrors; /* an unterminated string is still a string: not carried out */
	if (nested(P, TK_START_STRING, dir) != 0 || !L->string_ok || P->diag.nerrors > errors) {
		L->include_failed |= dir == DIR_INCLUDE;
		return;
	}
	const char *s = L->string_value;
	if (dir == DIR_DEBUG)
		diag_text(&P->diag, s, strlen(s));
	else if (dir == DIR_WARNING)
		diag_warning(&P->diag, at, "#warning: %s", s);
	else if (dir == DIR_ERROR)
		diag_fatal(&P->diag, at, PN_EXIT_SCENE, "#error: %s", s);
	else
		do_include(P, s, &L->string_at);
}

/* A directive penumbra does not support: reported, and the rest of its line dropped. */
static void do_unsupported(sdl_state *P, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	size_t n = 1;
	const char *w = L->dir_text ? directive_word(L->dir_text, L->dir_len, &n) : "?";
	diag_error(&P->diag, at, PN_EXIT_SCENE, "'#%.*s' is not supported by penumbra", (int)n, w);
	drop_line(P, at->first_line);
}

/* An unknown directive. */
static void do_unknown(sdl_state *P, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	char word[64] = "?";
	if (L->dir_text) {
		size_t n;
		const char *w = directive_word(L->dir_text, L->dir_len, &n);
		snprintf(word, sizeof word, "%.*s", (int)n, w);
	}
	size_t nd;
	const char *const *names = kw_directives(&nd);
	const char *best = diag_closest(word, names, nd);
	if (best)
		diag_error(&P->diag, at, PN_EXIT_SCENE, "unknown directive '#%s'; did you mean '#%s'?", word, best);
	else
		diag_error(&P->diag, at, PN_EXIT_SCENE, "unknown directive '#%s'", word);
	drop_line(P, at->first_line);
}

/* Carries out one directive. */
static void run_directive(sdl_state *P, int dir, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->dir_at = *at;
	switch (dir) {
	case DIR_DECLARE:
	case DIR_LOCAL:
		if (nested(P, TK_START_DECLARE, dir) == 0)
			swallow_semicolon(P);
		break;
	case DIR_IF: case DIR_IFDEF: case DIR_IFNDEF: do_if(P, dir, at); break;
	case DIR_ELSE: case DIR_ELSEIF: do_else(P, dir, at); break;
	case DIR_END: do_end(P, at); break;
	case DIR_WHILE: do_while(P, at); break;
	case DIR_FOR: do_for(P, at); break;
	case DIR_INCLUDE: case DIR_DEBUG: case DIR_WARNING: case DIR_ERROR:
		do_string_directive(P, dir, at);
		break;
	case DIR_VERSION: nested(P, TK_START_VERSION, dir); break;
	case DIR_UNDEF: nested(P, TK_START_UNDEF, dir); break;
	case DIR_MACRO: do_macro(P, at); break;
	case DIR_SWITCH: do_switch(P, at); break;
	case DIR_CASE: case DIR_RANGE: do_case(P, dir, at); break;
	case DIR_BREAK: do_break(P, at); break;
	case DIR_UNSUPPORTED: do_unsupported(P, at); break;
	default: do_unknown(P, at); break;
	}
}

/* Parses the whole scene. */
void lex_parse_scene(sdl_state *P)
{
	lex_state *L = L_OF(P);
	lex_frame f = { .start = TK_START_SCENE };
	L->frame = &f;
	L->nframes = 1;
	scn_parse(P);
	L->frame = NULL;
	L->nframes = 0;
}

/* #switch (v), #case (v): a float. */
void lex_value(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->value_ok = val_to_float(P, v, at, L->frame->kind == DIR_SWITCH ? "#switch" : "#case", &L->value);
}

/* #range (lo, hi): two floats. */
void lex_range(sdl_state *P, const sdl_value *lo, const diag_loc *lo_at, const sdl_value *hi, const diag_loc *hi_at)
{
	lex_state *L = L_OF(P);
	bool ok = val_to_float(P, lo, lo_at, "#range", &L->range_lo);
	L->value_ok = val_to_float(P, hi, hi_at, "#range", &L->range_hi) && ok;
}

/* #if / #while / #elseif condition. */
void lex_condition(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->cond_ok = val_truth(P, v, at, &L->cond_value);
}

/* #ifdef / #ifndef. */
void lex_ifdef(sdl_state *P, sym *s)
{
	lex_state *L = L_OF(P);
	L->cond_ok = true;
	L->cond_value = sym_lookup(&P->syms, s) != NULL;
}

/* #ifdef (A[i]) / #ifndef (A[i]): whether the element is set. */
void lex_ifdef_element(sdl_state *P, sym *s, struct arr_subs *subs, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->cond_ok = arr_is_set(P, s, subs, at, &L->cond_value);
}

/* #for (I, start, end [, step]): sets I and opens the loop when it runs. */
void lex_for(sdl_state *P, sym *var, const diag_loc *var_at, const sdl_value *start, const diag_loc *start_at,
	     const sdl_value *end, const diag_loc *end_at, const sdl_value *step, const diag_loc *step_at)
{
	lex_state *L = L_OF(P);
	double a, b, d = 1;
	(void)var_at;
	L->for_skip = true;
	bool ok = val_to_float(P, start, start_at, "the start of #for", &a);
	ok = val_to_float(P, end, end_at, "the end of #for", &b) && ok;
	if (step)
		ok = val_to_float(P, step, step_at, "the step of #for", &d) && ok;
	if (!ok)
		return;
	if (d == 0) {
		diag_error(&P->diag, step_at, PN_EXIT_SCENE, "the step of #for is 0");
		return;
	}
	sym_set_float(P, var, a);
	if (!for_continues(a, b, d))
		return;
	push_cond(P, DIR_FOR, &L->dir_at);
	lex_cond *c = open_cond(P);
	if (!c)
		return;
	lex_source *s = L->top;
	c->var = var;
	c->end = b;
	c->step = d;
	c->resume = scn_position(L->scanner);
	c->line = s->line;
	c->col = s->col;
	L->for_skip = false;
}

/* The text of a file at a location's first line and column (NULL past it). */
static const char *text_at(const diag_loc *at)
{
	const diag_file *f = at->src ? at->src->file : NULL;
	const char *p = f ? f->text : NULL;
	for (int line = 1; p && line < at->first_line; line++) {
		p = memchr(p, '\n', f->len - (size_t)(p - f->text));
		p = p ? p + 1 : NULL;
	}
	return p && (size_t)(p - f->text) + (size_t)at->first_column - 1 <= f->len ? p + at->first_column - 1 : NULL;
}

/* A name where a string goes (#include, #debug, mesh { file }): its value
 * when declared; else, as most likely the quotes were left out, an error
 * that shows the text quoted. */
sdl_value lex_string_name(sdl_state *P, const sdl_ident *id, const diag_loc *at)
{
	const sym *s = id->sym;
	if (!s || sym_ident_bound(id))
		return val_ident(P, id, at);
	const char *t = text_at(at);
	size_t n = 0;
	while (t && t[n] && !strchr(" \t\r\n;{}", t[n]) && n < 200)
		n++;
	if (n)
		diag_error(&P->diag, at, PN_EXIT_SCENE, "undeclared identifier '%s': a file name or a text goes in "
			   "double quotes (\"%.*s\")", s->name, (int)n, t);
	else
		val_ident(P, id, at);
	return val_error();
}

/* The string argument of #include, #debug, #warning, #error. */
void lex_string_arg(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->string_ok = val_to_string(P, v, at, "the directive", &L->string_value);
	L->string_at = *at;
}

/* #version: sets what the constant version reads (penumbra has one language). */
void lex_version(sdl_state *P, const sdl_value *v, const diag_loc *at, bool semi)
{
	double x;
	if (!val_to_float(P, v, at, "#version", &x))
		return;
	P->version = x;
	if (!semi)
		diag_warning(&P->diag, at, "#version needs a ';' after its number in POV-Ray");
}

/* The end of #declare Name = v: POV-Ray (3.5 and later) needs the ';' after
 * a float, vector or colour, where it would otherwise read on (an error). */
void lex_declare_end(sdl_state *P, const sdl_value *v, const diag_loc *at, bool semi)
{
	static const char *const kinds[] = { [VAL_FLOAT] = "float", [VAL_VECTOR] = "vector",
					     [VAL_COLOUR] = "colour" };
	if (semi || v->type > VAL_COLOUR || !kinds[v->type])
		return;
	const diag_loc *e = &P->diag.last_error; /* once, not again at each pass of a loop */
	if (e->src && at->src && e->src->file == at->src->file && e->first_line == at->first_line &&
	    e->first_column == at->first_column)
		return;
	diag_error(&P->diag, at, PN_EXIT_SCENE, "a ';' must end the declaration of a %s, as in POV-Ray",
		   kinds[v->type]);
}

/* A parameter of the #macro being defined (one given twice is an error). */
void lex_macro_param(sdl_state *P, sym *s, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	for (size_t i = 0; i < L->nparams; i++)
		if (L->params[i] == s)
			diag_error(&P->diag, at, PN_EXIT_SCENE, "the parameter '%s' is given twice", s->name);
	if (!grow1((void **)&L->params, L->nparams, &L->capparams, sizeof *L->params)) {
		sdl_out_of_memory(P, at);
		return;
	}
	L->params[L->nparams++] = s;
}

/* Two words where a #macro parameter goes: POV-Ray 3.8's "optional B" (an
 * error, B kept as a parameter that every call must give) or a missing comma. */
void lex_macro_param2(sdl_state *P, sym *a, const diag_loc *at_a, sym *b, const diag_loc *at_b)
{
	if (strcmp(a->name, "optional") != 0) {
		lex_macro_param(P, a, at_a);
		diag_error(&P->diag, at_b, PN_EXIT_SCENE, "unexpected identifier '%s'; expected ')' or ','", b->name);
		return;
	}
	diag_error(&P->diag, at_a, PN_EXIT_SCENE, "optional parameters (POV-Ray 3.8) are not supported by "
		   "penumbra: each call must give every argument");
	lex_macro_param(P, b, at_b);
}

/* The header of a #macro was read: its name. */
void lex_macro_header(sdl_state *P, sym *name, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	L->macro_name = name;
	L->macro_at = *at;
}

/* A new argument slot of the call being read, or NULL when out of memory. */
static lex_arg *new_arg(sdl_state *P, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	if (!grow1((void **)&L->args, L->nargs, &L->capargs, sizeof *L->args)) {
		sdl_out_of_memory(P, at);
		return NULL;
	}
	lex_arg *a = &L->args[L->nargs++];
	*a = (lex_arg){ .at = *at };
	return a;
}

/* True when a and b are the same range of text. */
static bool same_place(const diag_loc *a, const diag_loc *b)
{
	return a->src == b->src && a->first_line == b->first_line && a->first_column == b->first_column
		&& a->last_line == b->last_line && a->last_column == b->last_column;
}

/* An argument that is a value; one that is an identifier alone is passed by reference. */
void lex_arg_value(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	lex_state *L = L_OF(P);
	lex_arg *a = new_arg(P, at);
	if (!a)
		return;
	if (!sym_arg_value(P, &a->b, v, at)) {
		L->nargs--;
		return;
	}
	const sym_binding *b = L->ident_sym && same_place(&L->ident_at, at) ? sym_lookup(&P->syms, L->ident_sym) : NULL;
	if (b) {
		a->b.ref = L->ident_sym;
		a->b.ref_level = b->level;
	}
}

/* An argument that is an object (taken). */
void lex_arg_object(sdl_state *P, sdl_obj *o, const diag_loc *at)
{
	lex_arg *a = new_arg(P, at);
	if (!a) {
		obj_release(o);
		return;
	}
	a->b.val.type = o ? VAL_OBJECT : VAL_ERROR;
	a->b.obj = o;
}

/* An argument that is a pigment, finish or texture. */
void lex_arg_texture(sdl_state *P, const sdl_tex *t, int kind, const diag_loc *at)
{
	lex_arg *a = new_arg(P, at);
	if (!a)
		return;
	a->b.val.type = (unsigned char)kind;
	a->b.val.u.tex = *t;
}

/* How many errors had been reported at the '{' of the block closed last. */
int lex_closed_block_errors(const sdl_state *P)
{
	return P->lex.closed_errors;
}

/* An item of the scene or of a union is complete: the temporaries made for
 * it are freed (not the one of a lookahead identifier). */
void lex_item_done(sdl_state *P)
{
	lex_state *L = L_OF(P);
	const sym *keep = L->last_tok == TK_IDENT ? L->last_val.id.ref : NULL;
	sym_temps_release(&P->syms, L->nframes, keep);
}

/* Rewords the "expecting A or B" part of bison's message as "; expected 'A' or 'B'". */
static void expected_part(const char *msg, char *out, size_t n)
{
	static const char *const plain[] = { "number", "string", "identifier", "constant", "function",
		"two-argument function", "end of file", "unsupported keyword", "end of directive" };
	const char *p = strstr(msg, ", expecting ");
	out[0] = '\0';
	if (!p || n < 16)
		return;
	p += strlen(", expecting ");
	size_t o = (size_t)snprintf(out, n, "; expected ");
	while (*p && o + 8 < n) {
		const char *e = strstr(p, " or ");
		size_t len = e ? (size_t)(e - p) : strlen(p);
		bool keep = p[0] == '\'';
		for (size_t i = 0; i < sizeof plain / sizeof plain[0] && !keep; i++)
			keep = strlen(plain[i]) == len && strncmp(p, plain[i], len) == 0;
		o += (size_t)snprintf(out + o, n - o, keep ? "%.*s%s" : "'%.*s'%s", (int)len, p, e ? " or " : "");
		if (o >= n) {
			out[n - 1] = '\0';
			return;
		}
		p = e ? e + 4 : p + len;
	}
}

/* How the token a syntax error is at reads in the message. */
static void token_words(lex_state *L, char *out, size_t n)
{
	int len = L->last_len > 40 ? 40 : (int)L->last_len;
	const char *t = L->last_text ? L->last_text : "";
	switch (L->last_implicit ? L->last_implicit : L->last_tok) {
	case 0: snprintf(out, n, "end of file"); break;
	case TK_END_DIRECTIVE: snprintf(out, n, "a directive"); break;
	case TK_IDENT: snprintf(out, n, "identifier '%.*s'", len, t); break;
	case TK_NUMBER: snprintf(out, n, "number %.*s", len, t); break;
	case TK_STRING: snprintf(out, n, "string %.*s", len, t); break;
	default: snprintf(out, n, "'%.*s'", len, t); break;
	}
}

/* A keyword close to the identifier of a syntax error: from the words of the
 * enclosing block first, then from all keywords; NULL when none is close. */
static const char *keyword_suggestion(lex_state *L, const char *word)
{
	size_t n;
	int block = L->nblocks == 0 ? 0 : L->nblocks <= LEX_BLOCKS ? L->blocks[L->nblocks - 1] : -1;
	const char *const *words = kw_block_words(block, &n);
	const char *best = words ? diag_closest(word, words, n) : NULL;
	if (!best) {
		const char *all[KW_COUNT_MAX];
		best = diag_closest(word, all, kw_all(all, KW_COUNT_MAX));
	}
	return best;
}

/* True for a token that starts an object or a light. */
static bool starts_object(int tok)
{
	switch (tok) {
	case TK_LIGHT_SOURCE: case TK_POLYGON_LIGHT: case TK_SPHERE: case TK_BOX: case TK_CYLINDER:
	case TK_CONE: case TK_DISC: case TK_PLANE: case TK_TRIANGLE: case TK_SMOOTH_TRIANGLE:
	case TK_POLYGON: case TK_MESH: case TK_MESH2: case TK_UNION: case TK_OBJECT:
		return true;
	default:
		return false;
	}
}

/* True for a token that starts an item of a scene: an object, a light, the
 * camera, global_settings, background. */
static bool starts_item(int tok)
{
	return starts_object(tok) || tok == TK_CAMERA || tok == TK_GLOBAL_SETTINGS || tok == TK_BACKGROUND;
}

/* The '{' left open before an unexpected item, or NULL: the innermost open
 * block when it is not one that holds objects (a union, a mesh). */
static const diag_loc *unclosed_before_item(const lex_state *L)
{
	if (!starts_item(L->last_tok) || L->nblocks == 0 || L->nblocks > LEX_BLOCKS)
		return NULL;
	int block = L->blocks[L->nblocks - 1];
	return block == TK_UNION || block == TK_MESH ? NULL : &L->block_at[L->nblocks - 1];
}

/* Reports a syntax error (bison's message, reworded with the token's text). */
void scn_error(SCN_LTYPE *at, sdl_state *P, const char *msg)
{
	lex_state *L = L_OF(P);
	if (P->diag.stop)
		return;
	if (strcmp(msg, "memory exhausted") == 0) {
		diag_fatal(&P->diag, at, PN_EXIT_RESOURCE, "nested too deeply (more than %d levels of brackets, "
			   "blocks and operators)", SDL_MAX_NESTING);
		return;
	}
	if (L->last_tok == TK_CALL) {
		val_unknown_call(P, L->last_val.id.sym, at);
		return;
	}
	if (L->last_tok != 0 && diag_follows_error(&P->diag, at))
		return; /* most likely a consequence of that error: one message for one mistake */
	if (L->last_tok == 0 && L->call_failed)
		return; /* the end of the file after a call cut short there: reported with the call */
	if (L->last_tok == TK_UNSUPPORTED && L->last_word) {
		if (kw_is_directive_name(L->last_word))
			diag_error(&P->diag, at, PN_EXIT_SCENE, "'%s' is a directive: write '#%s'", L->last_word,
				   L->last_word);
		else
			diag_error(&P->diag, at, PN_EXIT_SCENE, "'%s' is not supported by penumbra", L->last_word);
		return;
	}
	char exp[320], tok[80];
	expected_part(msg, exp, sizeof exp);
	token_words(L, tok, sizeof tok);
	if (L->last_tok == TK_IDENT && L->last_text) {
		char word[72], quoted[80];
		snprintf(word, sizeof word, "%.*s", L->last_len > 64 ? 64 : (int)L->last_len, L->last_text);
		const char *best = keyword_suggestion(L, word);
		snprintf(quoted, sizeof quoted, "'%s'", best ? best : "");
		bool declared = sym_ident_bound(&L->last_val.id); /* a name, not a misspelt keyword */
		if (best && !declared && (!exp[0] || strstr(exp, quoted))) {
			diag_error(&P->diag, at, PN_EXIT_SCENE, "unexpected %s; did you mean '%s'?", tok, best);
			return;
		}
	}
	if (starts_object(L->last_tok) && L->nblocks > 0 && L->nblocks <= LEX_BLOCKS &&
	    L->blocks[L->nblocks - 1] == TK_UNION) {
		diag_error(&P->diag, at, PN_EXIT_SCENE, "unexpected %s: in a union the objects come before the "
			   "modifiers", tok);
		return;
	}
	const diag_loc *open = unclosed_before_item(L);
	if (open) {
		diag_error(&P->diag, at, PN_EXIT_SCENE, "unexpected %s: the '{' of %s:%d:%d is not closed", tok,
			   open->src->file->name, open->first_line, open->first_column);
		return;
	}
	if (L->last_tok == 0 && L->nblocks > 0 && L->nblocks <= LEX_BLOCKS) {
		const diag_loc *b = &L->block_at[L->nblocks - 1];
		diag_error(&P->diag, at, PN_EXIT_SCENE, "unexpected end of file: the '{' of %s:%d:%d is not closed",
			   b->src->file->name, b->first_line, b->first_column);
		return;
	}
	diag_error(&P->diag, at, PN_EXIT_SCENE, "unexpected %s%s", tok, exp);
}
