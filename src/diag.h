/* diag.h: messages about scene text: "file:line:col: error: ...", the source
 * line with a caret under the fault, the chain of includes, "did you mean"
 * suggestions, and a limit on the number of errors per run [diag_]. */
#ifndef PENUMBRA_DIAG_H
#define PENUMBRA_DIAG_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

/* A text known to the diagnostics: a scene file, an include file, a buffer. */
typedef struct diag_file {
	char *name;  /* as it is printed in messages */
	char *text;  /* the contents, followed by two NUL bytes */
	size_t len;  /* length of the contents */
} diag_file;

/* One inclusion of a file: which file, and where the #include was. */
typedef struct diag_src {
	const diag_file *file;
	const struct diag_src *parent; /* NULL for the main scene file */
	int line, col;                 /* of the #include in the parent */
} diag_src;

/* A range of scene text (the parser's location type; columns count bytes from 1). */
typedef struct diag_loc {
	const diag_src *src;
	int first_line, first_column, last_line, last_column;
} diag_loc;

/* A call of a macro: its name, where it is called, and the text of its body
 * (from its first byte to its '#end'). */
typedef struct diag_call {
	const char *name;
	diag_loc at;
	diag_loc body;
} diag_call;

/* The calls of macros being run, innermost last (kept by the token layer
 * while they run, not per call): v[0 .. live) run, v[live .. n) have just
 * ended and are kept for the messages about the text of their bodies read
 * last, which the parser may report only after their '#end'. */
typedef struct diag_calls {
	diag_call *v;
	size_t n, live, cap;
} diag_calls;

/* Where messages go and how many errors have been seen. */
typedef struct diag {
	FILE *out;
	bool quiet;      /* no warnings and no #debug text */
	int max_errors;  /* stop after this many errors */
	int nerrors, nwarnings;
	bool stop;       /* the limit was reached or a fatal error happened */
	int status;      /* the largest exit code of the errors so far (PN_EXIT_OK when none) */
	diag_loc last_error; /* where the last error with a place was (src NULL: none yet) */
	const diag_calls *calls; /* the macro calls a message may come from (NULL: none) */
} diag;

/* Sets d up to print to out (stderr when NULL). */
void diag_init(diag *d, FILE *out, bool quiet, int max_errors);

/* Messages with a place are followed by a note naming each call of a macro
 * they come from, innermost first ("in the call of macro 'M' here"), the
 * first DIAG_CALL_NOTES of them and how many more. */
#define DIAG_CALL_NOTES 4

/* Reports an error at at (NULL: no location); status is the exit code the
 * error calls for (PN_EXIT_SCENE, PN_EXIT_INPUT, PN_EXIT_RESOURCE). */
void diag_error(diag *d, const diag_loc *at, int status, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));
/* The same with a va_list. */
void diag_verror(diag *d, const diag_loc *at, int status, const char *fmt, va_list ap);
/* True when at is on the line of the last error, after it: a syntax error
 * there most likely follows from that one (a misspelt keyword read as a
 * name, and the text after it read without it). */
bool diag_follows_error(const diag *d, const diag_loc *at);
/* Reports an error and stops the run (the rest of the text is not read). */
void diag_fatal(diag *d, const diag_loc *at, int status, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));
/* Reports a warning (nothing when quiet). */
void diag_warning(diag *d, const diag_loc *at, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
/* Prints text as it is (#debug); nothing when quiet. */
void diag_text(diag *d, const char *text, size_t len);

/* A location covering a single point. */
diag_loc diag_at(const diag_src *src, int line, int col);

/* Edit distance (with transpositions) between a and b, ignoring case
 * differences for half a point; at most cap + 1 is returned. */
int diag_distance(const char *a, const char *b, int cap);
/* The candidate closest to word, or NULL when none is close enough to be a
 * plausible typo. cands may contain NULLs, which are skipped. */
const char *diag_closest(const char *word, const char *const *cands, size_t n);

#endif
