/* sdl_lex.h: the token layer between the scanner (grammar/scn.l) and the
 * parser (grammar/scn.y): files and #include, locations, and the directives
 * (#declare, #if, #while, #for, ...), which it carries out itself, running a
 * nested parser for the argument of each [lex_]. */
#ifndef PENUMBRA_SDL_LEX_H
#define PENUMBRA_SDL_LEX_H

#include <stdbool.h>
#include <stddef.h>
#include <sys/types.h>

#include "diag.h"
#include "scn.h"
#include "sdl_sym.h"
#include "sdl_val.h"

struct sdl_state;
struct sdl_obj;
struct arr_subs;
struct sym;

/* A file being read (a stack: the innermost include on top). */
typedef struct lex_source {
	struct lex_source *parent;
	const diag_src *src;     /* this inclusion, for locations */
	diag_file *file;
	void *buf;               /* the scanner's buffer */
	int line, col;           /* where the scanner is */
	size_t nconds;           /* conditionals open when the file was entered */
	dev_t dev;               /* identity of the file, for include cycles */
	ino_t ino;
	bool has_id;
	char *dir;               /* directory of the file ("" for the cwd) */
	/* a token handed back by a directive parser */
	bool has_unread;
	int unread_tok;
	SCN_STYPE unread_val;
	diag_loc unread_at;
	const char *unread_text;
	size_t unread_len;
	/* a directive read as a lookahead and not yet carried out */
	bool has_pending;
	int pending_dir;
	diag_loc pending_at;
	const char *pending_text;
	size_t pending_len;
	bool macro_body;         /* the body of a macro being called (not a file) */
} lex_source;

/* An open #if, #while, #for or #switch, or a macro being called. */
typedef struct lex_cond {
	int kind;                /* DIR_IF, DIR_WHILE, DIR_FOR, DIR_SWITCH, DIR_MACRO */
	const lex_source *owner; /* the file it is in */
	diag_loc at;             /* of the directive */
	const char *resume;      /* loops: where an iteration starts in the file's text */
	int line, col;
	struct sym *var;         /* #for: the variable, the end and the step; a call: the macro */
	double end, step;
	double value;            /* #switch: the value the clauses are compared with */
	unsigned long iterations;
	unsigned long stamps, drops; /* #while: the symbol table's counters when its condition last held */
} lex_cond;

/* A string literal already decoded: where it is in a file's text, its copy. */
typedef struct lex_literal {
	const char *text;
	const char *copy;
} lex_literal;

/* A parser being run: the scene's, or a nested one for a directive. */
typedef struct lex_frame {
	struct lex_frame *up;
	int start;               /* the START_ token to hand out first, 0 once done */
	int depth;               /* brackets opened since the directive began */
	int kind;                /* the directive (kw_directive), 0 for the scene */
	bool gave_end;           /* END_DIRECTIVE was handed out */
	bool done;               /* the start symbol was reduced: only the end remains */
	int macro_depth;         /* macros being called when it started */
	unsigned long ntok;      /* tokens handed out (after the START_ token) */
	struct sym *declaring;   /* #declare, #local: the name, once read */
} lex_frame;

/* An argument of a macro call: its value, and the identifier it is when it is one. */
typedef struct lex_arg {
	sym_binding b;
	diag_loc at;
} lex_arg;

/* Brackets tracked for suggestions: the keyword before each open '{'. */
#define LEX_BLOCKS 256

/* All state of the token layer. */
typedef struct lex_state {
	void *scanner;
	lex_source *top;
	int include_depth;
	bool include_failed;     /* an #include failed: names it may declare are not reported */
	diag_file **files;       /* every file read, kept for messages */
	size_t nfiles, capfiles;
	diag_src **srcs;         /* every inclusion, kept for locations */
	size_t nsrcs, capsrcs;
	lex_cond *conds;
	size_t nconds, capconds;
	lex_frame *frame;
	int nframes;
	/* results of the directive parsers */
	bool cond_ok, cond_value;
	bool value_ok;           /* #switch, #case: the value in parentheses */
	double value;
	double range_lo, range_hi; /* #range: its bounds (value_ok too) */
	bool string_ok;
	const char *string_value;
	diag_loc string_at;
	/* scanner state */
	int comment_depth;
	diag_loc comment_at;
	bool skipping;           /* inside a branch that is not taken */
	int macro_depth;             /* macros being called */
	diag_calls calls;            /* and their calls, for the notes of messages */
	bool calls_ended;            /* calls ended before the last token handed out */
	bool call_failed;            /* a call's arguments failed, and no token was handed out since */
	lex_arg *args;               /* arguments of the macro calls being read */
	size_t nargs, capargs;
	struct sym **params;         /* the parameters of the #macro being defined */
	size_t nparams, capparams;
	struct sym *macro_name;      /* its name, once its header parsed */
	diag_loc macro_at;
	struct sym *ident_sym;       /* the last identifier handed out, and where */
	diag_loc ident_at;
	unsigned long total_iterations;
	unsigned long loop_tokens;   /* tokens read inside loops */
	int loops_open;              /* #while and #for being run */
	/* the last token handed to a parser, for messages */
	const char *tok_text;    /* text of the token just scanned (in the file's text) */
	size_t tok_len;
	int last_tok;
	SCN_STYPE last_val;
	diag_loc last_at;
	const char *last_text;
	size_t last_len;
	const char *last_word;   /* keyword of an unsupported-keyword token */
	int implicit_next;       /* the token after a comma read where it was left out */
	int last_implicit;       /* last_tok is such a comma: the token after it, else 0 */
	diag_loc dir_at;         /* the directive being carried out */
	const char *dir_text;
	size_t dir_len;
	bool for_skip;           /* #for: the loop does not run at all */
	bool main_closed;        /* the end of the main file was handled */
	diag_loc stray_at;       /* the last stray byte, to report a run of them once */
	bool after_unsupported;  /* the last token was an unsupported keyword: skip its block */
	int prev_tok;
	int prev_raw;            /* the last token the scanner returned */
	int blocks[LEX_BLOCKS];
	diag_loc block_at[LEX_BLOCKS];
	int block_errors[LEX_BLOCKS]; /* the errors reported before each '{' */
	int nblocks;
	int closed_errors;       /* those before the '{' of the block closed last */
	lex_literal *literals;   /* string literals decoded, by place (hash table) */
	size_t nliterals, literal_cap;
	/* include search */
	const char *const *include_dirs;
	size_t ninclude;
	const char *data_dir;    /* the installed include directory, searched last */
} lex_state;

/* Sets up and frees the token layer. */
int lex_init(struct sdl_state *P);
void lex_free(struct sdl_state *P);
/* Opens the main scene: a file, or a buffer of text named name. */
int lex_open_file(struct sdl_state *P, const char *path);
int lex_open_buffer(struct sdl_state *P, const char *name, const char *text, size_t len);
/* Parses the whole scene (after lex_open_*). */
void lex_parse_scene(struct sdl_state *P);

/* For the parser: its scanner (scn_lex, in scn.h) and actions of directive parsers. */
void lex_unread(struct sdl_state *P, int tok, const SCN_STYPE *val, const diag_loc *at);
void lex_done(struct sdl_state *P);
struct sym *lex_declaring(struct sdl_state *P, struct sym *name);
void lex_condition(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
/* The value of #switch (v) or #case (v), and the bounds of #range (lo, hi). */
void lex_value(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
void lex_range(struct sdl_state *P, const sdl_value *lo, const diag_loc *lo_at, const sdl_value *hi,
	       const diag_loc *hi_at);
void lex_ifdef(struct sdl_state *P, struct sym *s);
void lex_ifdef_element(struct sdl_state *P, struct sym *s, struct arr_subs *subs, const diag_loc *at);
void lex_for(struct sdl_state *P, struct sym *var, const diag_loc *var_at, const sdl_value *start,
	     const diag_loc *start_at, const sdl_value *end, const diag_loc *end_at,
	     const sdl_value *step, const diag_loc *step_at);
void lex_string_arg(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
sdl_value lex_string_name(struct sdl_state *P, const sdl_ident *id, const diag_loc *at);
void lex_version(struct sdl_state *P, const sdl_value *v, const diag_loc *at, bool semi);
/* True when the include file lib, as #include finds it, declares name. */
bool lex_include_declares(struct sdl_state *P, const char *lib, const char *name);
/* The end of #declare Name = v (semi: a ';' followed it). */
void lex_declare_end(struct sdl_state *P, const sdl_value *v, const diag_loc *at, bool semi);
/* #macro Name(P1, ...): a parameter, then the name once the header is read. */
void lex_macro_param(struct sdl_state *P, struct sym *s, const diag_loc *at);
void lex_macro_param2(struct sdl_state *P, struct sym *a, const diag_loc *at_a, struct sym *b, const diag_loc *at_b);
void lex_macro_header(struct sdl_state *P, struct sym *name, const diag_loc *at);
/* One argument of a macro call: a value, an object, a texture (kind VAL_PIGMENT, ...). */
void lex_arg_value(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
void lex_arg_object(struct sdl_state *P, struct sdl_obj *o, const diag_loc *at);
void lex_arg_texture(struct sdl_state *P, const sdl_tex *t, int kind, const diag_loc *at);
/* How many errors had been reported when the block the parser closed last
 * was opened (at its '{'). */
int lex_closed_block_errors(const struct sdl_state *P);
/* An item of the scene or of a union is complete: the temporaries it used go. */
void lex_item_done(struct sdl_state *P);

/* For the scanner (grammar/scn.l). */
void lex_locate(struct sdl_state *P, diag_loc *loc, const char *text, size_t len);
void lex_newline(struct sdl_state *P);
void lex_comment_open(struct sdl_state *P, const diag_loc *at);
int lex_comment_close(struct sdl_state *P);
void lex_comment_eof(struct sdl_state *P);
int lex_number(struct sdl_state *P, const char *text, size_t len, SCN_STYPE *val, const diag_loc *at);
int lex_vector(struct sdl_state *P, const char *text, size_t len, SCN_STYPE *val, diag_loc *at);
int lex_string(struct sdl_state *P, const char *text, size_t len, bool closed, SCN_STYPE *val, const diag_loc *at);
int lex_directive_word(struct sdl_state *P, const char *text, size_t len, SCN_STYPE *val);
int lex_word(struct sdl_state *P, const char *text, size_t len, SCN_STYPE *val, const diag_loc *at);
void lex_stray(struct sdl_state *P, unsigned char c, const diag_loc *at);
_Noreturn void lex_scanner_panic(const char *msg);

/* The scanner's own functions (grammar/scn.l). */
void *scn_scanner_new(struct sdl_state *P);
void scn_scanner_free(void *scanner);
void *scn_scan_from(void *scanner, char *text, size_t len);
void scn_switch_to(void *scanner, void *buf);
void scn_buffer_free(void *scanner, void *buf);
void scn_unhold(void *scanner);
const char *scn_position(void *scanner);
int scn_raw_lex(SCN_STYPE *val, SCN_LTYPE *loc, void *scanner);

#endif
